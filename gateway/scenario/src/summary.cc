#include "pivot/scenario/summary.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "control.h"
#include "controlPubSubTypes.h"
#include "estimator.h"
#include "estimatorPubSubTypes.h"
#include "operator_api.h"
#include "operator_apiPubSubTypes.h"
#include "pivot/control/support_polygon.h"
#include "pivot/mcap/reader.h"
#include "pivot/mcap/typed_decode.h"
#include "pivot/pivot_geometry/box_geometry.h"
#include "pivot/pivot_geometry/pivot_motion.h"
#include "pivot/robot_model/kinematics.h"
#include "pivot/robot_model/model.h"
#include "robot.h"
#include "robotPubSubTypes.h"

namespace pivot::scenario {

namespace {

using nlohmann::json;
namespace pg = pivot::pivot_geometry;

constexpr double kContactThresholdN = 2.0;  // "first contact": averaged normal force above this
constexpr double kForceBandN = 3.0;         // settled: within f_d +- this ...
constexpr double kHoldTimeS = 0.2;          // ... for at least this long
constexpr double kSupportForceN = 30.0;     // a foot carrying more than this is in support
constexpr double kSoleLength = 0.2172;      // DESIGN §4
constexpr double kSoleWidth = 0.138;
constexpr double kMotionEpsilon = 1e-12;    // planned box pose "still changing"

// ---- compact copies of the recorded messages --------------------------------------------------

struct StateSample {
  double stamp = 0.0;
  std::array<double, 30> q{};
  std::array<Eigen::Vector3d, 4> force;  // ft[i].force, sensor axes
};

struct TruthSample {
  double stamp = 0.0;
  uint64_t log_time = 0;
  Eigen::Vector3d base_p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond base_q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d box_p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond box_q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  double box_mass = 0.0;
  Eigen::Vector3d box_com = Eigen::Vector3d::Zero();
  int box_floor_contacts = 0;
  bool fell = false;
  double box_body_contact_force = 0.0;  // unsensed robot links on the box [N]
  std::string box_body_contact_link;
};

// A robot link other than the sensed hands touching the box with more than this counts in
// box.body_contact_s (Bullet's resting contacts leave a few newtons of solver noise at most).
constexpr double kBodyContactN = 1.0;

// ControlStatus.contact_state of a box rotating about its vertex (control_loop ContactState).
constexpr long kContactRotating = 2;

struct StatusSample {
  double stamp = 0.0;
  pivot::control::ControlPhase phase = pivot::control::PHASE_IDLE;
  std::string message;
  double force_right = 0.0, force_left = 0.0;
  Eigen::Vector2d ps_error = Eigen::Vector2d::Zero();
  double waist_shift_x = 0.0;
  long steps_done = 0, steps_planned = 0;
  std::string plan_id;
  long contact_state = 0;  // 0 resting, 1 inclining, 2 rotating
  std::array<double, 7> planned_box{};  // position, orientation
  double control_step_us = 0.0, loop_period_us = 0.0;
  double rotation_error_right = 0.0, rotation_error_left = 0.0;  // pad vs target [rad]
};

struct Joined {
  std::optional<StateSample> state;
  std::optional<TruthSample> truth;
  std::optional<StatusSample> status;
};

struct GoalRecord {
  int order = 0;
  pivot::api::GoalState last;
  uint64_t log_time = 0;
};

Eigen::Quaterniond Quat(const pivot::robot::Quaternion& q) {
  Eigen::Quaterniond r(q.w(), q.x(), q.y(), q.z());
  if (r.norm() > 1e-12) r.normalize();
  return r;
}
Eigen::Vector3d Vec(const pivot::robot::Vector3& v) { return {v.x(), v.y(), v.z()}; }

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json Arr(const double* v, int n) {
  json a = json::array();
  for (int i = 0; i < n; ++i) a.push_back(Num(v[i]));
  return a;
}
json Arr3(const Eigen::Vector3d& v) { return Arr(v.data(), 3); }
json Null3() { return json{nullptr, nullptr, nullptr}; }

// One ObjectEstimate against the truth: {mass, com, grasp_offset_right, grasp_offset_left} each
// {estimate, truth} (an estimate only where valid and observable), the error figures of issue 6's
// bounds (null where either side is missing), the fit and the estimator's message.
json EstimateJson(const pivot::estimator::ObjectEstimate* e,
                  const std::optional<double>& mass_truth,
                  const std::optional<Eigen::Vector3d>& com_truth,
                  const std::optional<Eigen::Vector3d>& grasp_truth_r,
                  const std::optional<Eigen::Vector3d>& grasp_truth_l) {
  const bool valid = e != nullptr && e->valid();
  json j;
  j["t_s"] = e ? Num(e->stamp()) : json(nullptr);
  const bool mass_ok = valid && e->mass_observable();
  j["mass"] = {{"estimate", mass_ok ? Num(e->mass()) : json(nullptr)},
               {"truth", mass_truth ? Num(*mass_truth) : json(nullptr)}};
  j["mass_error_fraction"] = mass_ok && mass_truth && *mass_truth > 0.0
                                 ? Num(e->mass() / *mass_truth - 1.0)
                                 : json(nullptr);
  const bool com_ok = valid && e->com_observable();
  j["com"] = {{"estimate", com_ok ? Arr(e->com().data(), 3) : Null3()},
              {"truth", com_truth ? Arr3(*com_truth) : Null3()}};
  j["com_horizontal_error_m"] =
      com_ok && com_truth
          ? Num(std::hypot(e->com()[0] - com_truth->x(), e->com()[1] - com_truth->y()))
          : json(nullptr);
  auto offset = [&](const char* name, const pivot::estimator::GraspOffset* o,
                    const std::optional<Eigen::Vector3d>& truth) {
    const bool ok = valid && o->observable();
    j[name] = {{"estimate", ok ? Arr(o->position().data(), 3) : Null3()},
               {"truth", truth ? Arr3(*truth) : Null3()}};
    j[std::string(name) + "_error_m"] =
        ok && truth ? Num((Eigen::Map<const Eigen::Vector3d>(o->position().data()) - *truth).norm())
                    : json(nullptr);
  };
  offset("grasp_offset_right", e ? &e->grasp_right() : nullptr, grasp_truth_r);
  offset("grasp_offset_left", e ? &e->grasp_left() : nullptr, grasp_truth_l);
  j["residual_rms_sigma"] = valid ? Num(e->residual_rms()) : json(nullptr);
  j["message"] = e ? e->message().to_string() : std::string();
  return j;
}

// Planar [x, y, yaw] of a box frame pose.
Eigen::Vector3d Floor(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  pg::BoxPose3 pose;
  pose.rotation = q.toRotationMatrix();
  pose.translation = p;
  const pg::FloorPose f = pose.Floor();
  return {f.x, f.y, pg::WrapAngle(f.yaw)};
}

Eigen::Vector3d PoseDiff(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return {a.x() - b.x(), a.y() - b.y(), pg::WrapAngle(a.z() - b.z())};
}


const char* PhaseName(pivot::control::ControlPhase p) {
  switch (p) {
    case pivot::control::PHASE_IDLE: return "IDLE";
    case pivot::control::PHASE_APPROACH: return "APPROACH";
    case pivot::control::PHASE_GRASP: return "GRASP";
    case pivot::control::PHASE_MANIPULATE: return "MANIPULATE";
    case pivot::control::PHASE_STEP: return "STEP";
    case pivot::control::PHASE_RELEASE: return "RELEASE";
    case pivot::control::PHASE_DONE: return "DONE";
    case pivot::control::PHASE_FAULT: return "FAULT";
  }
  return "UNKNOWN";
}

const char* GoalStatusName(pivot::api::GoalStatus s) {
  switch (s) {
    case pivot::api::GOAL_ACCEPTED: return "ACCEPTED";
    case pivot::api::GOAL_REJECTED: return "REJECTED";
    case pivot::api::GOAL_EXECUTING: return "EXECUTING";
    case pivot::api::GOAL_SUCCEEDED: return "SUCCEEDED";
    case pivot::api::GOAL_ABORTED: return "ABORTED";
    case pivot::api::GOAL_CANCELED: return "CANCELED";
  }
  return "UNKNOWN";
}


// First index i >= from at which f stays in [lo, hi] for at least `hold` seconds (every sample
// from i to some j with t[j] - t[i] >= hold in the band). Non-finite values are out of band.
std::optional<size_t> FirstHold(const std::vector<double>& t, const std::vector<double>& f,
                                size_t from, double lo, double hi, double hold) {
  size_t i = from;
  while (i < f.size()) {
    if (!(f[i] >= lo && f[i] <= hi)) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j + 1 < f.size() && f[j + 1] >= lo && f[j + 1] <= hi) {
      ++j;
      if (t[j] - t[i] >= hold - 1e-9) return i;
    }
    if (t[j] - t[i] >= hold - 1e-9) return i;
    i = j + 1;
  }
  return std::nullopt;
}

// Running max / min that start from NaN (nothing seen) and skip non-finite values.
void KeepMax(double v, double* m) {
  if (std::isfinite(v)) *m = std::isfinite(*m) ? std::max(*m, v) : v;
}
void KeepMin(double v, double* m) {
  if (std::isfinite(v)) *m = std::isfinite(*m) ? std::min(*m, v) : v;
}

// Nearest-rank percentile, q in (0, 1]; NaN for no values.
double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::max<size_t>(rank, 1) - 1];
}

// Forward kinematics on the truth base pose and the measured joints.
class Kinematics {
 public:
  explicit Kinematics(const std::string& urdf)
      : model_(pivot::robot_model::Model::FromUrdf(urdf)),
        data_(model_),
        r_pad_(model_.FrameIndex("r_hand_contact")),
        l_pad_(model_.FrameIndex("l_hand_contact")),
        r_sole_(model_.FrameIndex("r_sole")),
        l_sole_(model_.FrameIndex("l_sole")),
        r_ankle_(model_.FrameIndex("r_ankle_ft")),
        l_ankle_(model_.FrameIndex("l_ankle_ft")) {}

  void Update(const TruthSample& truth, const StateSample& state) {
    pivot::robot_model::ConfigVector q;
    q.head<3>() = truth.base_p;
    q[3] = truth.base_q.w();
    q[4] = truth.base_q.x();
    q[5] = truth.base_q.y();
    q[6] = truth.base_q.z();
    for (int j = 0; j < pivot::robot_model::kNumJoints; ++j) q[7 + j] = state.q[j];
    pivot::robot_model::ForwardKinematics(model_, q, &data_);
  }
  const Eigen::Isometry3d& Pose(int frame) const {
    return pivot::robot_model::FramePose(model_, data_, frame);
  }
  int r_pad() const { return r_pad_; }
  int l_pad() const { return l_pad_; }
  int r_sole() const { return r_sole_; }
  int l_sole() const { return l_sole_; }
  int r_ankle() const { return r_ankle_; }
  int l_ankle() const { return l_ankle_; }

 private:
  pivot::robot_model::Model model_;
  pivot::robot_model::Data data_;
  int r_pad_, l_pad_, r_sole_, l_sole_, r_ankle_, l_ankle_;
};

// A world point in the truth box frame.
Eigen::Vector3d InBox(const TruthSample& t, const Eigen::Vector3d& p_world) {
  return t.box_q.conjugate() * (p_world - t.box_p);
}

json ForceFigures(const std::vector<double>& t, const std::vector<double>& f,
                  const std::vector<bool>& manip, std::optional<size_t> motion_end, double fd,
                  double t0) {
  json out = {{"first_contact_s", nullptr}, {"settle_time_s", nullptr},
              {"mean_manip_n", nullptr},    {"min_manip_n", nullptr},
              {"recover_time_s", nullptr},  {"final_manip_n", nullptr}};
  std::optional<size_t> first;
  for (size_t i = 0; i < f.size(); ++i) {
    if (f[i] > kContactThresholdN) {
      first = i;
      break;
    }
  }
  if (first) {
    out["first_contact_s"] = Num(t[*first] - t0);
    if (auto s = FirstHold(t, f, *first, fd - kForceBandN, fd + kForceBandN, kHoldTimeS)) {
      out["settle_time_s"] = Num(t[*s] - t[*first]);
    }
  }
  double sum = 0.0, mn = INFINITY, last = NAN;
  size_t n = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    if (!manip[i] || !std::isfinite(f[i])) continue;
    sum += f[i];
    mn = std::min(mn, f[i]);
    last = f[i];
    ++n;
  }
  if (n > 0) {
    out["mean_manip_n"] = Num(sum / static_cast<double>(n));
    out["min_manip_n"] = Num(mn);
    out["final_manip_n"] = Num(last);
  }
  if (motion_end) {
    if (auto r = FirstHold(t, f, *motion_end, fd - kForceBandN, fd + kForceBandN, kHoldTimeS)) {
      out["recover_time_s"] = Num(t[*r] - t[*motion_end]);
    }
  }
  return out;
}

}  // namespace

// The leaves of the summary, in one place (expect: paths are validated against it).
const std::vector<std::string>& SummaryPaths() {
  static const std::vector<std::string> paths = [] {
    std::vector<std::string> p = {
        "scenario", "ok", "fell", "sim_time_s", "wall_time_s", "out_dir",
        "box.initial[3]", "box.final[3]", "box.planned_final[3]", "box.displacement[3]",
        "box.planned_displacement[3]", "box.planned_final_source", "box.error_vs_plan[3]", "box.error_vs_plan_xy_m",
        "box.final_tilt_rad", "box.max_body_contact_n", "box.body_contact_link", "box.body_contact_s",
        "goals[].goal_id", "goals[].status", "goals[].reason", "goals[].target[3]",
        "goals[].error_m", "goals[].error_yaw_rad", "goals[].steps_done",
        "goals_total", "goals_succeeded",
        "balance.max_ps_error_m", "balance.mean_ps_error_m", "balance.waist_shift_x_m",
        "hands.max_rotation_error_right_rad", "hands.max_rotation_error_left_rad",
        "stepping.steps", "stepping.steps_planned", "stepping.max_hand_error_m",
        "stepping.min_com_margin_m", "stepping.no_support_samples",
        "pivot_contact.rotating_samples", "pivot_contact.floor_contact_fraction",
        "pivot_contact.vertex_clearance_median_m", "pivot_contact.vertex_clearance_max_m",
        "estimator.available",
        "timing.control_step_p99_us", "timing.loop_period_p99_us", "timing.rtf",
        "plan.received", "plan.accepted", "plan.reason", "plan.plan_id",
        "control.final_phase", "control.final_message", "control.fault", "control.fault_message",
        "samples.state", "samples.truth", "samples.status", "samples.estimate",
        "samples.goal_state", "samples.plan_result", "samples.decode_errors",
        "warnings[]"};
    for (const char* hand : {"right", "left"}) {
      for (const char* f : {"first_contact_s", "settle_time_s", "mean_manip_n", "min_manip_n",
                            "recover_time_s", "final_manip_n"}) {
        p.push_back(std::string("contact_force.") + hand + "." + f);
      }
    }
    for (const char* at : {"estimator.", "estimator.after_first_cycle."}) {
      for (const char* e : {"mass", "com", "grasp_offset_left", "grasp_offset_right"}) {
        const std::string suffix = std::string(e) == "mass" ? "" : "[3]";
        p.push_back(std::string(at) + e + ".estimate" + suffix);
        p.push_back(std::string(at) + e + ".truth" + suffix);
      }
      for (const char* f : {"t_s", "mass_error_fraction", "com_horizontal_error_m",
                            "grasp_offset_left_error_m", "grasp_offset_right_error_m",
                            "residual_rms_sigma", "message"}) {
        p.push_back(std::string(at) + f);
      }
    }
    p.push_back("estimator.after_first_cycle.available");
    return p;
  }();
  return paths;
}

bool IsSummaryPath(const std::vector<PathElement>& elements) {
  for (const std::string& pattern : SummaryPaths()) {
    // Tokenise the pattern the same way: keys, "[]" (any index), "[N]" (index < N).
    size_t i = 0, e = 0;
    bool ok = true;
    while (ok && i < pattern.size()) {
      if (pattern[i] == '.') {
        ++i;
        continue;
      }
      if (e >= elements.size()) {
        ok = false;
        break;
      }
      if (pattern[i] == '[') {
        const size_t close = pattern.find(']', i);
        const std::string n = pattern.substr(i + 1, close - i - 1);
        ok = elements[e].index >= 0 && (n.empty() || elements[e].index < std::stoi(n));
        i = close + 1;
      } else {
        size_t j = i;
        while (j < pattern.size() && pattern[j] != '.' && pattern[j] != '[') ++j;
        ok = elements[e].index < 0 && elements[e].key == pattern.substr(i, j - i);
        i = j;
      }
      ++e;
    }
    if (ok && e == elements.size()) return true;
  }
  return false;
}

json ComputeSummary(const ScenarioSpec& spec, const std::string& mcap_path, const RunInfo& run) {
  json warnings = json::array();
  pivot::mcap::ReaderOptions ro;
  ro.allow_truncated = true;
  pivot::mcap::Reader reader(mcap_path, ro);
  if (reader.truncated()) {
    warnings.push_back("recording " + mcap_path + " has no footer (recorder killed?): read up to byte " +
                       std::to_string(reader.truncated_at()));
  }

  std::map<uint64_t, Joined> by_step;
  std::vector<pivot::control::PlanResult> plans;
  std::vector<pivot::estimator::ObjectEstimate> estimates;  // in log order
  std::map<std::string, GoalRecord> goal_states;
  std::map<std::string, std::array<double, 3>> goal_targets;  // from pivot/api/goal
  std::vector<TruthSample> truth_by_log;                      // in log-time order
  uint64_t n_state = 0, n_truth = 0, n_status = 0, n_estimate = 0, n_goal_state = 0, n_plan = 0;
  uint64_t decode_errors = 0;

  pivot::mcap::ReadFilter filter;
  filter.topics = {kStateTopic, kTruthTopic,     kStatusTopic, kPlanResultTopic,
                   kEstimateTopic, kGoalStateTopic, kGoalTopic};
  auto cursor = reader.Messages(filter);
  pivot::mcap::MessageView m;
  while (cursor.Next(&m)) {
    const std::string& topic = m.channel->topic;
    if (topic == kStateTopic) {
      pivot::robot::RobotState s;
      if (!pivot::mcap::DecodeTyped<pivot::robot::RobotStatePubSubType>(m, &s)) {
        ++decode_errors;
        continue;
      }
      ++n_state;
      Joined& j = by_step[s.step()];
      if (j.state) continue;  // a re-sent state: keep the first copy
      StateSample x;
      x.stamp = s.stamp();
      x.q = s.q();
      for (int k = 0; k < 4; ++k) x.force[k] = Vec(s.ft()[k].force());
      j.state = x;
    } else if (topic == kTruthTopic) {
      pivot::robot::GroundTruth g;
      if (!pivot::mcap::DecodeTyped<pivot::robot::GroundTruthPubSubType>(m, &g)) {
        ++decode_errors;
        continue;
      }
      ++n_truth;
      TruthSample x;
      x.stamp = g.stamp();
      x.log_time = m.log_time;
      x.base_p = Vec(g.base().position());
      x.base_q = Quat(g.base().orientation());
      x.box_p = Vec(g.box().position());
      x.box_q = Quat(g.box().orientation());
      x.com = Vec(g.com());
      x.box_mass = g.box_mass();
      x.box_com = Vec(g.box_com());
      x.box_floor_contacts = static_cast<int>(g.box_floor_contacts().size());
      x.fell = g.fell();
      x.box_body_contact_force = g.box_body_contact_force();
      x.box_body_contact_link = g.box_body_contact_link().to_string();
      truth_by_log.push_back(x);
      Joined& j = by_step[g.step()];
      if (!j.truth) j.truth = x;
    } else if (topic == kStatusTopic) {
      pivot::control::ControlStatus s;
      if (!pivot::mcap::DecodeTyped<pivot::control::ControlStatusPubSubType>(m, &s)) {
        ++decode_errors;
        continue;
      }
      ++n_status;
      Joined& j = by_step[s.step()];
      if (j.status) continue;
      StatusSample x;
      x.stamp = s.stamp();
      x.phase = s.phase();
      x.message = s.message().to_string();
      x.force_right = s.normal_force_right();
      x.force_left = s.normal_force_left();
      x.ps_error = Eigen::Vector2d(s.p_s()[0] - s.p_s_desired()[0], s.p_s()[1] - s.p_s_desired()[1]);
      x.waist_shift_x = s.waist_shift()[0];
      x.steps_done = s.steps_done();
      x.steps_planned = s.steps_planned();
      x.plan_id = s.plan_id().to_string();
      x.contact_state = s.contact_state();
      for (int k = 0; k < 3; ++k) x.planned_box[k] = s.box_planned_position()[k];
      for (int k = 0; k < 4; ++k) x.planned_box[3 + k] = s.box_planned_orientation()[k];
      x.control_step_us = s.control_step_us();
      x.loop_period_us = s.loop_period_us();
      x.rotation_error_right = s.hand_rotation_error_right();
      x.rotation_error_left = s.hand_rotation_error_left();
      j.status = x;
    } else if (topic == kPlanResultTopic) {
      pivot::control::PlanResult r;
      if (!pivot::mcap::DecodeTyped<pivot::control::PlanResultPubSubType>(m, &r)) {
        ++decode_errors;
        continue;
      }
      ++n_plan;
      plans.push_back(r);
    } else if (topic == kEstimateTopic) {
      pivot::estimator::ObjectEstimate e;
      if (!pivot::mcap::DecodeTyped<pivot::estimator::ObjectEstimatePubSubType>(m, &e)) {
        ++decode_errors;
        continue;
      }
      ++n_estimate;
      estimates.push_back(std::move(e));
    } else if (topic == kGoalStateTopic) {
      pivot::api::GoalState g;
      if (!pivot::mcap::DecodeTyped<pivot::api::GoalStatePubSubType>(m, &g)) {
        ++decode_errors;
        continue;
      }
      ++n_goal_state;
      auto it = goal_states.find(g.goal_id().to_string());
      if (it == goal_states.end()) {
        GoalRecord rec;
        rec.order = static_cast<int>(goal_states.size());
        it = goal_states.emplace(g.goal_id().to_string(), rec).first;
      }
      it->second.last = g;
      it->second.log_time = m.log_time;
    } else if (topic == kGoalTopic) {
      pivot::api::MoveBoxGoal g;
      if (!pivot::mcap::DecodeTyped<pivot::api::MoveBoxGoalPubSubType>(m, &g)) {
        ++decode_errors;
        continue;
      }
      goal_targets[g.goal_id().to_string()] = {g.target().x(), g.target().y(), g.target().yaw()};
    }
  }
  if (decode_errors > 0) {
    warnings.push_back(std::to_string(decode_errors) + " recorded messages could not be decoded");
  }

  // Ordered views of the joined samples.
  std::vector<const Joined*> rows;
  rows.reserve(by_step.size());
  for (const auto& kv : by_step) rows.push_back(&kv.second);

  json s;
  s["scenario"] = spec.name;
  s["ok"] = false;
  s["out_dir"] = run.out_dir;

  // ---- time, fall ----
  std::optional<double> first_stamp, last_stamp;
  bool fell = false;
  const TruthSample* first_truth = nullptr;
  const TruthSample* last_truth = nullptr;
  const StatusSample* last_status = nullptr;
  // Steps over the run: a goal runs one plan per pivot cycle and each plan counts its own steps
  // from 0, so the last status alone (the last cycle's) undercounts; sum each plan's last count.
  long steps_total = 0, steps_planned_total = 0;
  for (const Joined* j : rows) {
    if (j->state) {
      if (!first_stamp) first_stamp = j->state->stamp;
      last_stamp = j->state->stamp;
    }
    if (j->truth) {
      fell = fell || j->truth->fell;
      if (!first_truth) first_truth = &*j->truth;
      last_truth = &*j->truth;
    }
    if (j->status) {
      if (last_status && j->status->plan_id != last_status->plan_id) {
        steps_total += last_status->steps_done;
        steps_planned_total += last_status->steps_planned;
      }
      last_status = &*j->status;
    }
  }
  if (last_status) {
    steps_total += last_status->steps_done;
    steps_planned_total += last_status->steps_planned;
  }
  s["fell"] = fell;
  const double sim_time = first_stamp ? *last_stamp - *first_stamp : NAN;
  s["sim_time_s"] = Num(sim_time);
  s["wall_time_s"] = run.wall_time_s > 0.0 ? Num(run.wall_time_s) : json(nullptr);

  // ---- box ----
  std::optional<Eigen::Vector3d> initial, final_pose, planned;
  if (first_truth) initial = Floor(first_truth->box_p, first_truth->box_q);
  if (last_truth) final_pose = Floor(last_truth->box_p, last_truth->box_q);
  for (const auto& r : plans) {
    if (r.accepted()) {
      planned = Eigen::Vector3d(r.predicted_final()[0], r.predicted_final()[1],
                                r.predicted_final()[2]);
    }
  }
  std::string planned_source = planned ? "plan_result" : "";
  if (!planned && spec.has_sequence) {
    std::string why;
    const auto steps = ToPivotSteps(spec, &why);
    if (why.empty()) {
      try {
        const pg::BoxGeometry box(spec.box.size[0], spec.box.size[1], spec.box.size[2]);
        pg::FloorPose start;
        start.x = spec.box.pose[0];
        start.y = spec.box.pose[1];
        start.yaw = spec.box.pose[2];
        const auto pred = pg::PredictSequence(box, start, steps);
        if (pred.ok) {
          planned = Eigen::Vector3d(pred.final_pose.x, pred.final_pose.y,
                                    pg::WrapAngle(pred.final_pose.yaw));
          planned_source = "spec_sequence";
        } else {
          warnings.push_back("box.planned_final: the spec's sequence has no prediction: " + pred.error);
        }
      } catch (const std::exception& e) {
        warnings.push_back(std::string("box.planned_final: ") + e.what());
      }
    } else {
      warnings.push_back("box.planned_final: " + why);
    }
  }
  json box;
  box["initial"] = initial ? Arr3(*initial) : Null3();
  box["final"] = final_pose ? Arr3(*final_pose) : Null3();
  // A box that toppled can still end near its planned floor position: its tilt says so.
  box["final_tilt_rad"] =
      last_truth ? Num(std::acos(std::clamp((last_truth->box_q * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)))
                 : json(nullptr);
  // Robot links no force sensor sees pushing on the box (TruthSample::box_body_contact_force):
  // forces the controller and the estimator cannot know about.
  {
    const TruthSample* worst = nullptr;
    double touching_s = 0.0;
    for (size_t i = 0; i < truth_by_log.size(); ++i) {
      const TruthSample& x = truth_by_log[i];
      if (!worst || x.box_body_contact_force > worst->box_body_contact_force) worst = &x;
      if (i > 0 && x.box_body_contact_force > kBodyContactN)
        touching_s += std::max(0.0, x.stamp - truth_by_log[i - 1].stamp);
    }
    box["max_body_contact_n"] = worst ? Num(worst->box_body_contact_force) : json(nullptr);
    box["body_contact_link"] =
        worst && !worst->box_body_contact_link.empty() ? json(worst->box_body_contact_link) : json(nullptr);
    box["body_contact_s"] = worst ? Num(touching_s) : json(nullptr);
  }
  box["planned_final"] = planned ? Arr3(*planned) : Null3();
  box["planned_final_source"] = planned_source.empty() ? json(nullptr) : json(planned_source);
  box["displacement"] = initial && final_pose ? Arr3(PoseDiff(*final_pose, *initial)) : Null3();
  box["planned_displacement"] = initial && planned ? Arr3(PoseDiff(*planned, *initial)) : Null3();
  if (final_pose && planned) {
    const Eigen::Vector3d err = PoseDiff(*final_pose, *planned);
    box["error_vs_plan"] = Arr3(err);
    box["error_vs_plan_xy_m"] = Num(err.head<2>().norm());
  } else {
    box["error_vs_plan"] = Null3();
    box["error_vs_plan_xy_m"] = nullptr;
  }
  s["box"] = box;

  // ---- goals ----
  std::vector<std::pair<std::string, const GoalRecord*>> goals_in_order;
  for (const auto& kv : goal_states) goals_in_order.emplace_back(kv.first, &kv.second);
  std::sort(goals_in_order.begin(), goals_in_order.end(),
            [](const auto& a, const auto& b) { return a.second->order < b.second->order; });
  json goals = json::array();
  int succeeded = 0;
  for (const auto& [id, rec] : goals_in_order) {
    json g;
    g["goal_id"] = id;
    g["status"] = GoalStatusName(rec->last.status());
    g["reason"] = rec->last.reason().to_string();
    g["steps_done"] = rec->last.steps_done();
    if (rec->last.status() == pivot::api::GOAL_SUCCEEDED) ++succeeded;
    std::optional<std::array<double, 3>> target;
    if (auto t = goal_targets.find(id); t != goal_targets.end()) {
      target = t->second;
    } else if (!run.goal_ids.empty()) {
      for (size_t i = 0; i < run.goal_ids.size() && i < spec.goals.size(); ++i) {
        if (run.goal_ids[i] == id) target = spec.goals[i].target;
      }
    } else if (rec->order < static_cast<int>(spec.goals.size())) {
      target = spec.goals[rec->order].target;
    }
    g["target"] = target ? Arr(target->data(), 3) : Null3();
    // Truth at the goal's last state: the last truth sample logged before it.
    const TruthSample* at = nullptr;
    for (const auto& t : truth_by_log) {
      if (t.log_time <= rec->log_time || !at) at = &t;
      if (t.log_time > rec->log_time) break;
    }
    if (target && at) {
      const Eigen::Vector3d f = Floor(at->box_p, at->box_q);
      g["error_m"] = Num(std::hypot(f.x() - (*target)[0], f.y() - (*target)[1]));
      g["error_yaw_rad"] = Num(std::abs(pg::WrapAngle(f.z() - (*target)[2])));
    } else {
      g["error_m"] = nullptr;
      g["error_yaw_rad"] = nullptr;
    }
    goals.push_back(g);
  }
  s["goals"] = goals;
  s["goals_total"] = goals.size();
  s["goals_succeeded"] = succeeded;

  // ---- contact forces and balance (status samples in step order) ----
  std::vector<double> t, fr, fl;
  std::vector<bool> manip;
  std::optional<size_t> motion_end;
  double max_ps = NAN, sum_ps = 0.0, waist = NAN;
  double max_rot_r = NAN, max_rot_l = NAN;
  size_t n_ps = 0;
  const StatusSample* prev = nullptr;
  for (const Joined* j : rows) {
    if (!j->status) continue;
    const StatusSample& st = *j->status;
    const bool is_manip = st.phase == pivot::control::PHASE_MANIPULATE;
    t.push_back(st.stamp);
    fr.push_back(st.force_right);
    fl.push_back(st.force_left);
    manip.push_back(is_manip);
    if (is_manip && prev) {
      bool changed = false;
      for (int k = 0; k < 7; ++k) {
        changed = changed || std::abs(st.planned_box[k] - prev->planned_box[k]) > kMotionEpsilon;
      }
      if (changed) motion_end = t.size() - 1;
    }
    if (is_manip) {
      const double e = st.ps_error.norm();
      KeepMax(e, &max_ps);
      if (std::isfinite(e)) {
        sum_ps += e;
        ++n_ps;
      }
      if (std::isfinite(st.waist_shift_x) &&
          (!std::isfinite(waist) || std::abs(st.waist_shift_x) > std::abs(waist))) {
        waist = st.waist_shift_x;
      }
      KeepMax(st.rotation_error_right, &max_rot_r);
      KeepMax(st.rotation_error_left, &max_rot_l);
    }
    prev = &st;
  }
  // Status and state stamps share the mesh clock; first_contact_s counts from the first state.
  const double t0 = first_stamp ? *first_stamp : (t.empty() ? 0.0 : t.front());
  auto forces = [&](const std::vector<double>& f) {
    return ForceFigures(t, f, manip, motion_end, spec.grasp.force, t0);
  };
  s["contact_force"] = {{"right", forces(fr)}, {"left", forces(fl)}};
  s["balance"] = {{"max_ps_error_m", Num(max_ps)},
                  {"mean_ps_error_m", n_ps ? Num(sum_ps / static_cast<double>(n_ps)) : json(nullptr)},
                  {"waist_shift_x_m", Num(waist)}};
  s["hands"] = {{"max_rotation_error_right_rad", Num(max_rot_r)},
                {"max_rotation_error_left_rad", Num(max_rot_l)}};

  // ---- kinematic figures: stepping hands, CoM margin, grasp-offset truth ----
  std::unique_ptr<Kinematics> kin;
  bool need_kin = false;
  for (const Joined* j : rows) {
    if (j->status && (j->status->phase == pivot::control::PHASE_STEP ||
                      j->status->phase == pivot::control::PHASE_MANIPULATE)) {
      need_kin = true;
      break;
    }
  }
  if (need_kin) {
    const std::string urdf =
        run.urdf_path.empty() ? pivot::robot_model::DefaultUrdfPath() : run.urdf_path;
    try {
      kin = std::make_unique<Kinematics>(urdf);
    } catch (const std::exception& e) {
      warnings.push_back(std::string("robot model for forward kinematics: ") + e.what());
    }
  }
  double max_hand = NAN, min_margin = NAN;
  uint64_t no_support = 0;
  std::optional<Eigen::Vector3d> grasp_truth_r, grasp_truth_l;
  if (kin) {
    bool have_ref = false;
    Eigen::Vector3d ref_r = Eigen::Vector3d::Zero(), ref_l = Eigen::Vector3d::Zero();
    bool manip_seen = false;
    pivot::control::SupportPolygon poly;
    for (const Joined* j : rows) {
      if (!j->status) continue;
      const auto phase = j->status->phase;
      const bool is_step = phase == pivot::control::PHASE_STEP;
      if (!is_step) have_ref = false;  // a new run starts at the next STEP sample
      const bool full = j->state && j->truth;
      if (phase == pivot::control::PHASE_MANIPULATE && !manip_seen && full) {
        manip_seen = true;
        kin->Update(*j->truth, *j->state);
        const pg::BoxGeometry geom(spec.box.size[0], spec.box.size[1], spec.box.size[2]);
        grasp_truth_r = InBox(*j->truth, kin->Pose(kin->r_pad()).translation()) -
                        geom.GraspPoint(true, spec.grasp.height);
        grasp_truth_l = InBox(*j->truth, kin->Pose(kin->l_pad()).translation()) -
                        geom.GraspPoint(false, spec.grasp.height);
      }
      if (!is_step) continue;
      if (!full) continue;
      kin->Update(*j->truth, *j->state);
      const Eigen::Vector3d pr = InBox(*j->truth, kin->Pose(kin->r_pad()).translation());
      const Eigen::Vector3d pl = InBox(*j->truth, kin->Pose(kin->l_pad()).translation());
      if (!have_ref) {
        ref_r = pr;
        ref_l = pl;
        have_ref = true;
      }
      const double e = std::max((pr - ref_r).norm(), (pl - ref_l).norm());
      KeepMax(e, &max_hand);
      // Support: world-vertical ankle force.
      const double fz_r = (kin->Pose(kin->r_ankle()).linear() * j->state->force[2]).z();
      const double fz_l = (kin->Pose(kin->l_ankle()).linear() * j->state->force[3]).z();
      poly.Clear();
      if (std::abs(fz_r) > kSupportForceN) poly.AddFoot(kin->Pose(kin->r_sole()), kSoleLength, kSoleWidth);
      if (std::abs(fz_l) > kSupportForceN) poly.AddFoot(kin->Pose(kin->l_sole()), kSoleLength, kSoleWidth);
      if (!(std::abs(fz_r) > kSupportForceN) && !(std::abs(fz_l) > kSupportForceN)) {
        ++no_support;
        continue;
      }
      poly.Build();
      KeepMin(poly.Margin(j->truth->com.head<2>()), &min_margin);
    }
  }
  s["stepping"] = {
      {"steps", last_status ? json(steps_total) : json(nullptr)},
      {"steps_planned", last_status ? json(steps_planned_total) : json(nullptr)},
      {"max_hand_error_m", Num(max_hand)},
      {"min_com_margin_m", Num(min_margin)},
      {"no_support_samples", no_support}};

  // ---- pivot contact: does the box stand on its vertex while it rotates? ----
  {
    std::vector<double> clearance;
    uint64_t touching = 0;
    const double hx = 0.5 * spec.box.size[0], hy = 0.5 * spec.box.size[1];
    for (const Joined* j : rows) {
      if (!j->status || !j->truth || j->status->phase != pivot::control::PHASE_MANIPULATE ||
          j->status->contact_state != kContactRotating)
        continue;
      const Eigen::Matrix3d R = j->truth->box_q.toRotationMatrix();
      double lowest = std::numeric_limits<double>::infinity();
      for (double sx : {-hx, hx})
        for (double sy : {-hy, hy})
          lowest = std::min(lowest, (j->truth->box_p + R * Eigen::Vector3d(sx, sy, 0.0)).z());
      clearance.push_back(lowest);
      touching += j->truth->box_floor_contacts > 0;
    }
    const double n = static_cast<double>(clearance.size());
    s["pivot_contact"] = {{"rotating_samples", clearance.size()},
                          {"floor_contact_fraction", n > 0 ? Num(touching / n) : json(nullptr)},
                          {"vertex_clearance_median_m", Num(Percentile(clearance, 0.5))},
                          {"vertex_clearance_max_m", Num(Percentile(clearance, 1.0))}};
  }

  // ---- estimator ----
  // "After the first full pivot cycle" (issue 6): the first estimate whose newest sample is at or
  // after the first PHASE_STEP status, i.e. the estimate of the cycle's data with the step's
  // data not in it yet (estimator_offline prints the same one).
  std::optional<uint64_t> first_step;
  for (const auto& [step, j] : by_step) {
    if (j.status && j.status->phase == pivot::control::PHASE_STEP) {
      first_step = step;
      break;
    }
  }
  const pivot::estimator::ObjectEstimate* after_cycle = nullptr;
  for (const auto& e : estimates) {
    if (first_step && e.step() >= *first_step) {
      after_cycle = &e;
      break;
    }
  }
  const std::optional<double> mass_truth =
      last_truth ? std::optional<double>(last_truth->box_mass) : std::nullopt;
  const std::optional<Eigen::Vector3d> com_truth =
      last_truth ? std::optional<Eigen::Vector3d>(last_truth->box_com) : std::nullopt;
  json est = EstimateJson(estimates.empty() ? nullptr : &estimates.back(), mass_truth, com_truth,
                          grasp_truth_r, grasp_truth_l);
  est["available"] = !estimates.empty();
  json first = EstimateJson(after_cycle, mass_truth, com_truth, grasp_truth_r, grasp_truth_l);
  first["available"] = after_cycle != nullptr;
  est["after_first_cycle"] = first;
  s["estimator"] = est;

  // ---- timing ----
  std::vector<double> step_us, period_us;
  for (const Joined* j : rows) {
    if (!j->status) continue;
    if (std::isfinite(j->status->control_step_us) && j->status->control_step_us > 0.0) {
      step_us.push_back(j->status->control_step_us);
    }
    if (std::isfinite(j->status->loop_period_us) && j->status->loop_period_us > 0.0) {
      period_us.push_back(j->status->loop_period_us);
    }
  }
  s["timing"] = {{"control_step_p99_us", Num(Percentile(step_us, 0.99))},
                 {"loop_period_p99_us", Num(Percentile(period_us, 0.99))},
                 {"rtf", run.wall_time_s > 0.0 ? Num(sim_time / run.wall_time_s) : json(nullptr)}};

  // ---- plan, control ----
  json plan = {{"received", plans.size()}, {"accepted", nullptr}, {"reason", nullptr},
               {"plan_id", nullptr}};
  if (!plans.empty()) {
    plan["accepted"] = plans.back().accepted();
    plan["reason"] = plans.back().reason().to_string();
    plan["plan_id"] = plans.back().plan_id().to_string();
  }
  s["plan"] = plan;
  json control = {{"final_phase", nullptr}, {"final_message", nullptr}, {"fault", false},
                  {"fault_message", nullptr}};
  if (last_status) {
    control["final_phase"] = PhaseName(last_status->phase);
    control["final_message"] = last_status->message;
  }
  for (const Joined* j : rows) {
    if (j->status && j->status->phase == pivot::control::PHASE_FAULT) {
      control["fault"] = true;
      control["fault_message"] = j->status->message;
      break;
    }
  }
  s["control"] = control;
  s["samples"] = {{"state", n_state},           {"truth", n_truth},
                  {"status", n_status},         {"estimate", n_estimate},
                  {"goal_state", n_goal_state}, {"plan_result", n_plan},
                  {"decode_errors", decode_errors}};
  s["warnings"] = warnings;
  s["expectations"] = json::array();
  return s;
}

void WriteSummary(const nlohmann::json& summary, const std::string& path) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << summary.dump(2) << "\n";
  out.close();
  if (!out) throw std::runtime_error(path + ": write failed");
}

namespace {

std::string Fmt(const json& v, int precision = 4) {
  if (v.is_null()) return "-";
  if (v.is_number_float()) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(precision);
    s << v.get<double>();
    return s.str();
  }
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

const json& At(const json& j, std::initializer_list<const char*> keys) {
  static const json null_value;
  const json* cur = &j;
  for (const char* k : keys) {
    if (!cur->is_object() || !cur->contains(k)) return null_value;
    cur = &(*cur)[k];
  }
  return *cur;
}

std::string Triple(const json& v, int precision = 4) {
  if (!v.is_array() || v.size() != 3) return "-";
  return "[" + Fmt(v[0], precision) + ", " + Fmt(v[1], precision) + ", " + Fmt(v[2], precision) + "]";
}

}  // namespace

std::string SummaryReport(const nlohmann::json& s) {
  std::ostringstream o;
  o << "scenario " << Fmt(At(s, {"scenario"})) << ": " << (At(s, {"ok"}) == true ? "OK" : "NOT OK")
    << "  (fell: " << Fmt(At(s, {"fell"})) << ", sim " << Fmt(At(s, {"sim_time_s"}), 2) << " s, wall "
    << Fmt(At(s, {"wall_time_s"}), 2) << " s, rtf " << Fmt(At(s, {"timing", "rtf"}), 2) << ")\n";
  o << "  box [x, y, yaw]      initial " << Triple(At(s, {"box", "initial"})) << "  final "
    << Triple(At(s, {"box", "final"})) << "\n";
  o << "  displacement         measured " << Triple(At(s, {"box", "displacement"})) << "  planned "
    << Triple(At(s, {"box", "planned_displacement"})) << "  error "
    << Triple(At(s, {"box", "error_vs_plan"})) << "\n";
  o << "  body on box          unsensed links, max " << Fmt(At(s, {"box", "max_body_contact_n"}), 1)
    << " N (" << Fmt(At(s, {"box", "body_contact_link"})) << "), for "
    << Fmt(At(s, {"box", "body_contact_s"}), 3) << " s\n";
  for (const char* hand : {"right", "left"}) {
    const json& f = At(s, {"contact_force", hand});
    o << "  force " << (std::string(hand) == "right" ? "right" : "left ") << "          contact "
      << Fmt(At(f, {"first_contact_s"}), 3) << " s, settle " << Fmt(At(f, {"settle_time_s"}), 3)
      << " s, manip mean " << Fmt(At(f, {"mean_manip_n"}), 2) << " N min "
      << Fmt(At(f, {"min_manip_n"}), 2) << " N, recover " << Fmt(At(f, {"recover_time_s"}), 3)
      << " s\n";
  }
  o << "  balance              max |p_s error| " << Fmt(At(s, {"balance", "max_ps_error_m"}))
    << " m, waist shift x " << Fmt(At(s, {"balance", "waist_shift_x_m"})) << " m\n";
  o << "  hands                pad rotation vs target, max over manipulation: right "
    << Fmt(At(s, {"hands", "max_rotation_error_right_rad"}), 4) << " rad, left "
    << Fmt(At(s, {"hands", "max_rotation_error_left_rad"}), 4) << " rad\n";
  o << "  stepping             steps " << Fmt(At(s, {"stepping", "steps"})) << ", max hand error "
    << Fmt(At(s, {"stepping", "max_hand_error_m"})) << " m, min CoM margin "
    << Fmt(At(s, {"stepping", "min_com_margin_m"})) << " m\n";
  o << "  pivot contact        vertex clearance while rotating median "
    << Fmt(At(s, {"pivot_contact", "vertex_clearance_median_m"}), 5) << " m max "
    << Fmt(At(s, {"pivot_contact", "vertex_clearance_max_m"}), 5) << " m, on the floor "
    << Fmt(At(s, {"pivot_contact", "floor_contact_fraction"}), 3) << " of "
    << Fmt(At(s, {"pivot_contact", "rotating_samples"})) << " samples\n";
  if (At(s, {"estimator", "available"}) == true) {
    // Errors against the truth, in the units of issue 6's bounds (3 %, 1 cm, 5 mm).
    auto line = [&](const char* label, const json& e) {
      auto mm = [&](const char* k) {
        const json& v = At(e, {k});
        return v.is_number() ? Fmt(json(v.get<double>() * 1e3), 1) + " mm" : std::string("-");
      };
      const json& m = At(e, {"mass_error_fraction"});
      std::string percent = "-";
      if (m.is_number()) {
        percent = (m.get<double>() >= 0.0 ? "+" : "") + Fmt(json(m.get<double>() * 100.0), 2) + " %";
      }
      o << label << " (t " << Fmt(At(e, {"t_s"}), 2) << " s): mass "
        << Fmt(At(e, {"mass", "estimate"}), 3) << " kg (" << percent
        << "), CoM horizontal " << mm("com_horizontal_error_m") << ", grasps right "
        << mm("grasp_offset_right_error_m") << " left " << mm("grasp_offset_left_error_m")
        << ", residual " << Fmt(At(e, {"residual_rms_sigma"}), 2) << " sigma\n";
    };
    const json& first = At(s, {"estimator", "after_first_cycle"});
    if (At(first, {"available"}) == true) {
      line("  estimator            after the first cycle", first);
    }
    line("  estimator            last estimate", At(s, {"estimator"}));
  }
  o << "  control              final phase " << Fmt(At(s, {"control", "final_phase"}))
    << ", plan accepted " << Fmt(At(s, {"plan", "accepted"}));
  if (At(s, {"plan", "reason"}).is_string() && !At(s, {"plan", "reason"}).get<std::string>().empty()) {
    o << " (" << At(s, {"plan", "reason"}).get<std::string>() << ")";
  }
  o << "\n";
  const json& goals = At(s, {"goals"});
  if (goals.is_array()) {
    for (const auto& g : goals) {
      o << "  goal " << Fmt(At(g, {"goal_id"})) << "  " << Fmt(At(g, {"status"})) << ", error "
        << Fmt(At(g, {"error_m"})) << " m / " << Fmt(At(g, {"error_yaw_rad"})) << " rad\n";
    }
  }
  const json& ex = At(s, {"expectations"});
  if (ex.is_array()) {
    for (const auto& e : ex) {
      o << "  " << (At(e, {"ok"}) == true ? "PASS" : "FAIL") << "  " << Fmt(At(e, {"path"})) << " "
        << Fmt(At(e, {"bound"})) << "  (actual " << Fmt(At(e, {"actual"})) << ")\n";
    }
  }
  const json& w = At(s, {"warnings"});
  if (w.is_array()) {
    for (const auto& x : w) o << "  warning: " << Fmt(x) << "\n";
  }
  return o.str();
}

}  // namespace pivot::scenario
