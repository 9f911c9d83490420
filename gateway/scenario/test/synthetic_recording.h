#pragma once
// A synthetic recording with known answers, shared by scenario_summary_test and
// bench_scenario_summary: 400 steps (2 s) of state / truth / status written with pivot_mcap's
// Writer and the generated types, plus plan result, estimates and goal states. The profiles
// (functions below) are what the test's expected values are derived from.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <nlohmann/json.hpp>

#include "control.h"
#include "controlPubSubTypes.h"
#include "estimator.h"
#include "estimatorPubSubTypes.h"
#include "operator_api.h"
#include "operator_apiPubSubTypes.h"
#include "pivot/mcap/writer.h"
#include "pivot/pivot_geometry/box_geometry.h"
#include "pivot/robot_model/kinematics.h"
#include "pivot/robot_model/model.h"
#include "pivot/scenario/summary.h"
#include "robot.h"
#include "robotPubSubTypes.h"

namespace pivot::scenario::synthetic {

using nlohmann::json;
namespace rm = pivot::robot_model;

constexpr double kDt = 0.005;
constexpr double kStamp0 = 0.5;  // first state stamp: figures count from it
constexpr int kSteps = 400;
constexpr uint64_t kPeriodNs = 5000000;

inline std::string TempPath(const std::string& name) {
  return "/tmp/scenario_summary_" + std::to_string(::getpid()) + "_" + name;
}

// ---- the known profiles -------------------------------------------------------------------------

inline pivot::control::ControlPhase PhaseAt(int k) {
  using namespace pivot::control;
  if (k < 40) return PHASE_IDLE;
  if (k < 120) return PHASE_GRASP;
  if (k < 260) return PHASE_MANIPULATE;
  if (k < 290) return PHASE_STEP;  // run 1
  if (k < 300) return PHASE_MANIPULATE;
  if (k < 320) return PHASE_STEP;  // run 2
  return PHASE_DONE;
}

// Right hand: contact at k = 50, a 25 ms visit to the band at 60 (too short to count), overshoot,
// settled from k = 80; dips to 15 N at 180..229 and is back in the band from 230.
inline double ForceRight(int k) {
  if (k < 50) return 0.0;
  if (k < 60) return 10.0;
  if (k < 65) return 25.0;
  if (k < 80) return 30.0;
  if (k >= 180 && k < 230) return 15.0;
  return 25.0 + 2.0 * std::sin(0.3 * k);
}
// Left hand: contact at 55, in the band at once; leaves it at 215..224.
inline double ForceLeft(int k) {
  if (k < 55) return 0.0;
  if (k >= 215 && k < 225) return 21.0;
  return 24.0;
}
// Planned box x moves during 120..220 and then stands still: the last motion is at k = 220.
inline double PlannedX(int k) { return 0.38 + 0.001 * std::clamp(k - 120, 0, 100); }

// Truth box: a base pose b0 (chosen so the right pad sits at a known grasp offset at k = 120),
// then yaw and x during manipulation, x during the two STEP runs (hands still).
inline double BoxYaw(int k) { return -0.002 * std::clamp(k - 120, 0, 100); }
inline double BoxDx(int k) {
  double dx = 0.0006 * std::clamp(k - 120, 0, 100);              // manipulation
  dx += 0.0005 * std::clamp(k - 260, 0, 29);                     // run 1: 29 x 0.5 mm
  dx += 0.001 * std::clamp(k - 300, 0, 19);                      // run 2: 19 x 1 mm
  return dx;
}
// The box rotates on a vertex at 150..199 (status contact_state 2), touching the floor at one
// point during its first 10 steps.
inline bool Rotating(int k) { return k >= 150 && k < 200; }
inline bool FloorContact(int k) { return k >= 150 && k < 160; }
inline bool BothFeet(int k) { return k < 300; }  // run 2 on the right foot only
inline bool NoFeet(int k) { return k == 318 || k == 319; }

struct Fixture {
  rm::Model model = rm::LoadModel(rm::DefaultUrdfPath());
  rm::ConfigVector q0;
  Eigen::Vector3d pad_r, pad_l, sole_r;
  Eigen::Vector3d offset_r{0.01, -0.002, 0.03};  // right pad minus nominal grasp point at k = 120
  Eigen::Vector3d box0;                           // truth box position at yaw 0
  pivot::pivot_geometry::BoxGeometry geom{0.2, 0.35, 1.2};

  Fixture() {
    q0 = rm::StandingConfiguration(model, rm::Model::HalfSitting());
    rm::Data data(model);
    rm::ForwardKinematics(model, q0, &data);
    pad_r = rm::FramePose(model, data, model.FrameIndex("r_hand_contact")).translation();
    pad_l = rm::FramePose(model, data, model.FrameIndex("l_hand_contact")).translation();
    sole_r = rm::FramePose(model, data, model.FrameIndex("r_sole")).translation();
    box0 = pad_r - geom.GraspPoint(true, 0.62) - offset_r;
  }
  Eigen::Vector3d BoxPos(int k) const { return box0 + Eigen::Vector3d(BoxDx(k), 0.0, 0.0); }
  Eigen::Vector2d Com(int k) const {
    // Double support: at the mid-feet point (margin = half the sole length). Single support:
    // 5 cm to the left of the right sole centre (margin = 0.069 - 0.05).
    if (BothFeet(k)) return Eigen::Vector2d::Zero();
    return sole_r.head<2>() + Eigen::Vector2d(0.0, 0.05);
  }
};

template <class PubSubType, class T>
void Put(pivot::mcap::Writer* w, uint16_t channel, uint64_t log_time, T& msg) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&msg)());
  if (!type.serialize(&msg, &payload)) throw std::runtime_error("serialize failed");
  w->Write(channel, log_time, log_time, payload.data, payload.length);
}

struct Options {
  bool plan_accepted = true;
  bool estimator = true;
  bool goals = true;
  bool fault_at_end = false;
  // Non-finite values: right force NaN at k = 100..104 and 130, p_s NaN at 140, the last truth
  // box position NaN.
  bool nan_values = false;
  // The last truth sample has the box lying on its side (turned pi/2 about its y axis after its
  // yaw), as a toppled box does.
  bool topple_at_end = false;
  bool forearm_on_box = false;  // the right forearm pushes the box 12 N for 20 samples (k 200-219)
  // From k = 330 the statuses belong to a second plan ("plan-2", 2 steps planned) whose
  // steps_done counts from 0 again and reaches 1 at k = 380, as a goal's next cycle does.
  bool second_plan = false;
  // Steps to write; beyond kSteps the profiles repeat (for the benchmark's long recordings).
  int steps = kSteps;
};

inline void WriteRecording(const Fixture& fx, const std::string& path, const Options& opt) {
  pivot::mcap::Writer w(path);
  auto channel = [&](const char* topic, const char* type) {
    return w.AddChannel(w.AddSchema(type, "omgidl", "module pivot {};"), topic, "cdr");
  };
  const uint16_t c_state = channel(kStateTopic, "pivot::robot::RobotState");
  const uint16_t c_truth = channel(kTruthTopic, "pivot::robot::GroundTruth");
  const uint16_t c_status = channel(kStatusTopic, "pivot::control::ControlStatus");
  const uint16_t c_plan = channel(kPlanResultTopic, "pivot::control::PlanResult");
  const uint16_t c_est = channel(kEstimateTopic, "pivot::estimator::ObjectEstimate");
  const uint16_t c_goal_state = channel(kGoalStateTopic, "pivot::api::GoalState");
  const uint16_t c_goal = channel(kGoalTopic, "pivot::api::MoveBoxGoal");
  const uint16_t c_other = channel("pivot/other/thing", "pivot::robot::RobotState");

  pivot::control::PlanResult plan;
  plan.plan_id("plan-1");
  plan.accepted(opt.plan_accepted);
  plan.reason(opt.plan_accepted ? "" : "sequence[0]: angle is not finite");
  plan.predicted_final({0.45, 0.01, -0.19});
  Put<pivot::control::PlanResultPubSubType>(&w, c_plan, 1, plan);
  if (opt.goals) {
    pivot::api::MoveBoxGoal g;
    g.goal_id("g1");
    g.target().x(0.5);
    g.target().y(0.02);
    g.target().yaw(-0.15);
    Put<pivot::api::MoveBoxGoalPubSubType>(&w, c_goal, 2, g);
  }
  auto goal_state = [&](const char* id, pivot::api::GoalStatus st, const char* reason, uint64_t t) {
    pivot::api::GoalState g;
    g.goal_id(id);
    g.status(st);
    g.reason(reason);
    g.steps_done(st == pivot::api::GOAL_SUCCEEDED ? 1 : 0);
    Put<pivot::api::GoalStatePubSubType>(&w, c_goal_state, t, g);
  };
  if (opt.goals) {
    goal_state("g1", pivot::api::GOAL_ACCEPTED, "", 3);
    goal_state("g2", pivot::api::GOAL_REJECTED, "target outside the floor area", 4);
  }

  const auto half = rm::Model::HalfSitting();
  pivot::control::ControlStatus pending;  // status of step k is written after state k + 1
  bool have_pending = false;
  const int n = opt.steps;
  for (int step = 0; step < n; ++step) {
    const int k = step % kSteps;  // profile index
    const uint64_t t = static_cast<uint64_t>(step) * kPeriodNs + 1000000000ull;
    pivot::robot::RobotState s;
    s.step(step);
    s.stamp(kStamp0 + kDt * step);
    for (int j = 0; j < 30; ++j) s.q()[j] = half[j];
    const double fr = NoFeet(k) ? 5.0 : 290.0;
    const double fl = NoFeet(k) ? 5.0 : (BothFeet(k) ? 290.0 : 10.0);
    s.ft()[2].force().z(fr);
    s.ft()[3].force().z(fl);
    Put<pivot::robot::RobotStatePubSubType>(&w, c_state, t, s);
    if (step == n - 1) {  // a lockstep re-send with other content: the first copy is kept
      pivot::robot::RobotState again = s;
      again.stamp(99.0);
      Put<pivot::robot::RobotStatePubSubType>(&w, c_state, t + 10, again);
      Put<pivot::robot::RobotStatePubSubType>(&w, c_other, t + 11, again);
    }
    if (have_pending) Put<pivot::control::ControlStatusPubSubType>(&w, c_status, t + 500, pending);

    pivot::robot::GroundTruth g;
    g.step(step);
    g.stamp(kStamp0 + kDt * step);
    g.base().position().x(fx.q0[0]);
    g.base().position().y(fx.q0[1]);
    g.base().position().z(fx.q0[2]);
    g.base().orientation().w(1.0);
    const Eigen::Vector3d bp = fx.BoxPos(k);
    g.box().position().x(opt.nan_values && step == n - 1 ? std::nan("") : bp.x());
    g.box().position().y(bp.y());
    g.box().position().z(bp.z());
    Eigen::Quaterniond bq(Eigen::AngleAxisd(BoxYaw(k), Eigen::Vector3d::UnitZ()));
    if (opt.topple_at_end && step == n - 1) bq = bq * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());
    g.box().orientation().w(bq.w());
    g.box().orientation().x(bq.x());
    g.box().orientation().y(bq.y());
    g.box().orientation().z(bq.z());
    const Eigen::Vector2d com = fx.Com(k);
    g.com().x(com.x());
    g.com().y(com.y());
    g.com().z(0.7);
    if (FloorContact(k)) g.box_floor_contacts().push_back(g.box().position());
    g.box_mass(3.0);
    g.box_com().z(0.6);
    g.fell(false);
    if (opt.forearm_on_box && k >= 200 && k < 220) {
      g.box_body_contact_force(k == 210 ? 12.0 : 6.0);
      g.box_body_contact_link("r_forearm");
    }
    Put<pivot::robot::GroundTruthPubSubType>(&w, c_truth, t + 1000, g);

    pivot::control::ControlStatus st;
    st.step(step);
    st.stamp(kStamp0 + kDt * step);
    st.phase(opt.fault_at_end && k >= 390 ? pivot::control::PHASE_FAULT : PhaseAt(k));
    st.message(opt.fault_at_end && k >= 390 ? "force lost on the right hand" : "");
    st.normal_force_right(opt.nan_values && ((k >= 100 && k < 105) || k == 130) ? std::nan("")
                                                                                 : ForceRight(k));
    st.normal_force_left(ForceLeft(k));
    const bool manip = PhaseAt(k) == pivot::control::PHASE_MANIPULATE;
    st.p_s_desired({0.02, 0.0});
    if (manip) {
      st.p_s(k == 200 ? std::array<double, 2>{0.023, 0.004} : std::array<double, 2>{0.021, 0.0});
      st.waist_shift({k == 150 ? -0.015 : 0.01, 0.0, 0.0});
      st.hand_rotation_error_right(k == 210 ? 0.12 : 0.01);
      st.hand_rotation_error_left(0.02);
    } else {
      st.p_s({0.3, 0.3});          // ignored outside manipulation
      st.waist_shift({0.5, 0.0, 0.0});
      st.hand_rotation_error_right(0.9);
      st.hand_rotation_error_left(0.9);
    }
    if (opt.nan_values && k == 140) st.p_s({std::nan(""), 0.0});
    st.contact_state(Rotating(k) ? 2 : 0);
    if (opt.second_plan && k >= 330) {
      st.plan_id("plan-2");
      st.steps_done(k >= 380 ? 1 : 0);
      st.steps_planned(2);
    } else {
      st.plan_id("plan-1");
      st.steps_done(k >= 320 ? 1 : 0);
      st.steps_planned(1);
    }
    st.box_planned_position({PlannedX(k), 0.0, 0.0});
    st.box_planned_orientation({1.0, 0.0, 0.0, 0.0});
    st.control_step_us(50.0 + (k % 100));
    double period = k == 0 ? 0.0 : 5000.0;
    if (k == 100) period = 9000.0;
    if (k == 200) period = 8000.0;
    if (k == 300) period = 7000.0;
    if (k == 350) period = 6000.0;
    st.loop_period_us(period);
    pending = st;
    have_pending = true;

    // k = 270 is the first estimate at or after the first PHASE_STEP status (k = 260): the
    // summary's "after the first pivot cycle" one.
    if (opt.estimator && (k == 100 || k == 270 || k == 300)) {
      pivot::estimator::ObjectEstimate e;
      e.step(step);
      e.stamp(kStamp0 + kDt * step);
      e.valid(k != 100);
      e.mass(k == 300 ? 3.1 : k == 270 ? 3.15 : 9.0);
      e.residual_rms(k == 270 ? 4.0 : 1.0);
      e.message(k == 270 ? "all observable" : "not observable yet: grasp_left");
      e.mass_observable(true);
      e.com({0.001, 0.002, 0.61});
      e.com_observable(true);
      e.grasp_right().position({0.011, -0.001, 0.029});
      e.grasp_right().observable(true);
      e.grasp_left().position({5.0, 5.0, 5.0});
      e.grasp_left().observable(false);
      Put<pivot::estimator::ObjectEstimatePubSubType>(&w, c_est, t + 1500, e);
    }
    if (opt.goals && k == 100) goal_state("g1", pivot::api::GOAL_EXECUTING, "", t + 1600);
    if (opt.goals && k == 240) goal_state("g1", pivot::api::GOAL_SUCCEEDED, "", t + 1600);
  }
  const uint64_t end = static_cast<uint64_t>(n) * kPeriodNs + 1000000000ull;
  Put<pivot::control::ControlStatusPubSubType>(&w, c_status, end, pending);
  // A message that is not what its channel says: counted, not fatal.
  const uint8_t junk[3] = {1, 2, 3};
  w.Write(c_est, end + 1, 0, junk, sizeof junk);
  w.Close();
}

}  // namespace pivot::scenario::synthetic
