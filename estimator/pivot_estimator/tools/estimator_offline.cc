// estimator_offline: runs the EstimatorPipeline on ONE recorded run (run.mcap of `pivot
// scenario`) without DDS and without the simulator, and scores it against the recorded ground
// truth. For iterating on the estimator against real Bullet data: the pipeline is deterministic
// on the recorded state + status + plan streams, so a change to the estimator can be judged in
// seconds instead of re-running the scene.
//
//   estimator_offline RUN.mcap [--no-inertia-compensation] [--inertia-stencil N] [--window S]
//                              [--position-std M] [--moment-std NM] [--no-marginalize]
//                              [--csv F] [--trace F] [--urdf F]
//
// Ground truth (pivot/sim/ground_truth) is read ONLY here, for scoring and diagnostics; it never
// reaches the pipeline. Printed: the estimate after the first full pivot cycle (the first
// estimate at or after the first PHASE_STEP sample) and the last estimate, each with its error
// against truth the way summary.json computes it (grasp truth: the hand contact frames in the
// truth box frame at the first PHASE_MANIPULATE sample, minus the nominal grasp points).
// --csv F writes one row per holding step with what the static pivot model assumes and what
// Bullet did: floor contacts (count, spread, farthest from the vertex), the height of the
// vertex and of the next-lowest bottom vertex, slip of each hand contact in the truth box
// frame, the controller's waist estimate against truth, the horizontal moment balance about the
// truth vertex with the true mass and CoM (the residual the estimator would see with exact
// unknowns, without the inertial terms), the hands' total vertical force on the box, the truth
// box pose and the adapter's wrenches and contact positions, how each pad has turned in the
// grasp (truth), the angle between the two pads' measured orientations against its first value,
// and the error of the box orientation the right pad implies with its first grasp rotation.
// Printed too: for each rotation about a vertex, how far the true vertex moved and the box point
// that stayed most still.
// --trace F writes every estimate (step, mass, com, grasp positions).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <pivot_idl/controlPubSubTypes.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/mcap/reader.h"
#include "pivot/mcap/typed_decode.h"
#include "pivot/pivot_estimator/idl_conversions.h"
#include "pivot/pivot_estimator/pipeline.h"
#include "pivot/pivot_geometry/box_geometry.h"
#include "pivot/robot_model/kinematics.h"
#include "pivot/robot_model/model.h"

namespace {

using pivot::pivot_estimator::EstimateOutput;
using pivot::pivot_estimator::PlanInfo;
using pivot::pivot_estimator::StateInput;
using pivot::pivot_estimator::StatusInput;


struct Truth {
  Eigen::Vector3d base_p, box_p, box_com;
  Eigen::Quaterniond base_q, box_q;
  double box_mass = 0.0;
  std::vector<Eigen::Vector3d> floor;
};

Eigen::Vector3d V(const pivot::robot::Vector3& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Quaterniond Q(const pivot::robot::Quaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }

// Forward kinematics of the measured joints on a given waist pose.
class Fk {
 public:
  explicit Fk(const pivot::robot_model::Model& m)
      : model_(m), data_(m), r_(m.FindFrame("r_hand_contact")), l_(m.FindFrame("l_hand_contact")) {}
  void Update(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const StateInput& s) {
    pivot::robot_model::ConfigVector c;
    c.head<3>() = p;
    c[3] = q.w();
    c[4] = q.x();
    c[5] = q.y();
    c[6] = q.z();
    c.tail<pivot::robot_model::kNumJoints>() = s.q;
    pivot::robot_model::ForwardKinematics(model_, c, &data_);
  }
  const Eigen::Isometry3d& Hand(int h) const {
    return pivot::robot_model::FramePose(model_, data_, h == 0 ? r_ : l_);
  }

 private:
  const pivot::robot_model::Model& model_;
  pivot::robot_model::Data data_;
  int r_, l_;
};

double Angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.conjugate() * b).angle();
}

struct Score {
  double mass_err_pct = NAN, com_h_mm = NAN, grasp_r_mm = NAN, grasp_l_mm = NAN;
};

Score ScoreOf(const EstimateOutput& e, const Truth& t, const Eigen::Vector3d& gr, const Eigen::Vector3d& gl) {
  Score s;
  s.mass_err_pct = 100.0 * (e.params.mass - t.box_mass) / t.box_mass;
  s.com_h_mm = 1e3 * (e.params.com - t.box_com).head<2>().norm();
  s.grasp_r_mm = 1e3 * ((e.params.grasp[0].contact_point - e.nominal_contact[0]) - gr).norm();
  s.grasp_l_mm = 1e3 * ((e.params.grasp[1].contact_point - e.nominal_contact[1]) - gl).norm();
  return s;
}

void Print(const char* what, const EstimateOutput& e, const Truth& t, const Eigen::Vector3d& gr,
           const Eigen::Vector3d& gl) {
  const Score s = ScoreOf(e, t, gr, gl);
  const Eigen::Vector3d dr = e.params.grasp[0].contact_point - e.nominal_contact[0];
  const Eigen::Vector3d dl = e.params.grasp[1].contact_point - e.nominal_contact[1];
  std::printf("%s (step %llu, t %.2f s, %s):\n", what, static_cast<unsigned long long>(e.step), e.stamp,
              e.message.c_str());
  std::printf("  mass %.4f kg (truth %.4f): %+.2f %%  [std %.3f, observable %d]\n", e.params.mass,
              t.box_mass, s.mass_err_pct, e.std.mass, e.mass_observable);
  std::printf("  com (%.4f, %.4f, %.4f) truth (%.4f, %.4f, %.4f): horizontal %.1f mm [observable %d]\n",
              e.params.com.x(), e.params.com.y(), e.params.com.z(), t.box_com.x(), t.box_com.y(),
              t.box_com.z(), s.com_h_mm, e.com_observable);
  std::printf("  grasp right (%.4f, %.4f, %.4f) truth (%.4f, %.4f, %.4f): %.1f mm [observable %d]\n",
              dr.x(), dr.y(), dr.z(), gr.x(), gr.y(), gr.z(), s.grasp_r_mm, e.grasp_observable[0]);
  std::printf("  grasp left  (%.4f, %.4f, %.4f) truth (%.4f, %.4f, %.4f): %.1f mm [observable %d]\n",
              dl.x(), dl.y(), dl.z(), gl.x(), gl.y(), gl.z(), s.grasp_l_mm, e.grasp_observable[1]);
  std::printf("  residual rms %.2f sigma, window %d\n", e.residual_rms, e.window_samples);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs pivot_estimator's pipeline on a recorded run and scores it against the recorded truth"};
  std::string file, csv, trace, urdf;
  bool no_comp = false;
  int stencil = 8;
  int window_s = 0;
  app.add_option("file", file, "run.mcap of a pivot scenario run")->required();
  app.add_flag("--no-inertia-compensation", no_comp, "feed the static model without the d'Alembert wrench");
  app.add_option("--inertia-stencil", stencil, "central-difference half width, steps");
  app.add_option("--window", window_s, "window duration, s (0: the default)");
  double position_std = -1.0, moment_std = -1.0;
  bool no_marg = false;
  app.add_option("--position-std", position_std, "EstimatorOptions.position_std_m");
  app.add_option("--moment-std", moment_std, "EstimatorOptions.moment_std_nm");
  double lifted = 0.0;
  app.add_option("--lifted-height", lifted, "EstimatorOptions.lifted_vertex_height_m");
  app.add_flag("--no-marginalize", no_marg, "EstimatorOptions.marginalize = false");
  bool no_unilateral = false;
  double force_std = -1.0;
  app.add_flag("--no-unilateral-floor", no_unilateral, "EstimatorOptions.unilateral_floor = false");
  app.add_option("--force-std", force_std, "EstimatorOptions.force_std_n");
  app.add_option("--csv", csv, "per-step diagnostics of the holding samples");
  app.add_option("--trace", trace, "every estimate");
  app.add_option("--urdf", urdf, "robot model");
  CLI11_PARSE(app, argc, argv);

  const auto model = pivot::robot_model::LoadModel(urdf.empty() ? pivot::robot_model::DefaultUrdfPath() : urdf);
  pivot::pivot_estimator::PipelineOptions po;
  po.compensate_box_inertia = !no_comp;
  po.inertia_stencil_steps = stencil;
  if (window_s > 0) po.estimator.window_duration_s = window_s;
  if (position_std > 0.0) po.estimator.position_std_m = position_std;
  if (moment_std > 0.0) po.estimator.moment_std_nm = moment_std;
  if (lifted > 0.0) po.estimator.lifted_vertex_height_m = lifted;
  if (no_marg) po.estimator.marginalize = false;
  if (no_unilateral) po.estimator.unilateral_floor = false;
  if (force_std > 0.0) po.estimator.force_std_n = force_std;
  po.on_note = [](const std::string& l) { std::fprintf(stderr, "note: %s\n", l.c_str()); };
  pivot::pivot_estimator::EstimatorPipeline pipeline(model, po);

  pivot::mcap::Reader reader(file);
  pivot::mcap::ReadFilter filter;
  filter.topics = {"pivot/robot/state", "pivot/control/status", "pivot/control/plan", "pivot/sim/ground_truth"};
  auto cursor = reader.Messages(filter);
  pivot::mcap::MessageView m;
  std::vector<EstimateOutput> outs;
  std::map<std::uint64_t, StateInput> states;
  std::map<std::uint64_t, StatusInput> statuses;
  std::map<std::uint64_t, Truth> truths;
  // Messages a generated type could not decode, per topic: a recording made with an older IDL
  // (e.g. before fields were appended to ControlStatus) does not decode with the new types.
  std::map<std::string, std::uint64_t> undecodable;
  while (cursor.Next(&m)) {
    const std::string& topic = m.channel->topic;
    ++undecodable[topic];  // taken back below once decoded
    if (topic == "pivot/robot/state") {
      pivot::robot::RobotState msg;
      if (!pivot::mcap::DecodeTyped<pivot::robot::RobotStatePubSubType>(m, &msg)) continue;
      --undecodable[topic];
      StateInput s;
      pivot::pivot_estimator::FromIdl(msg, &s);
      states[s.step] = s;
      pipeline.AddState(s, &outs);
    } else if (topic == "pivot/control/status") {
      pivot::control::ControlStatus msg;
      if (!pivot::mcap::DecodeTyped<pivot::control::ControlStatusPubSubType>(m, &msg)) continue;
      --undecodable[topic];
      StatusInput s;
      pivot::pivot_estimator::FromIdl(msg, &s);
      statuses[s.step] = s;
      pipeline.AddStatus(s, &outs);
    } else if (topic == "pivot/control/plan") {
      pivot::control::PivotPlan msg;
      if (!pivot::mcap::DecodeTyped<pivot::control::PivotPlanPubSubType>(m, &msg)) continue;
      --undecodable[topic];
      PlanInfo p;
      pivot::pivot_estimator::FromIdl(msg, &p);
      pipeline.AddPlan(p, &outs);
    } else {
      pivot::robot::GroundTruth g;
      if (!pivot::mcap::DecodeTyped<pivot::robot::GroundTruthPubSubType>(m, &g)) continue;
      --undecodable[topic];
      Truth t;
      t.base_p = V(g.base().position());
      t.base_q = Q(g.base().orientation()).normalized();
      t.box_p = V(g.box().position());
      t.box_q = Q(g.box().orientation()).normalized();
      t.box_mass = g.box_mass();
      t.box_com = V(g.box_com());
      for (const auto& c : g.box_floor_contacts()) t.floor.push_back(V(c));
      truths[g.step()] = t;
    }
  }
  for (const auto& [topic, n] : undecodable) {
    if (n > 0) {
      std::fprintf(stderr, "%s: %llu message(s) not decodable with this build's IDL types\n", topic.c_str(),
                   static_cast<unsigned long long>(n));
    }
  }
  if (outs.empty() || truths.empty()) {
    std::fprintf(stderr, "no estimates (%zu) or no truth (%zu) in %s\n", outs.size(), truths.size(), file.c_str());
    return 2;
  }
  const auto& c = pipeline.counters();
  std::printf("pairs %llu, samples %llu, rejected %llu, compensated %llu, updates %llu\n",
              static_cast<unsigned long long>(c.joined), static_cast<unsigned long long>(c.samples),
              static_cast<unsigned long long>(c.rejected), static_cast<unsigned long long>(c.compensated),
              static_cast<unsigned long long>(c.updates));

  // Truth of the grasp offsets as summary.json takes it; first PHASE_STEP step.
  Fk fk(model), fk_est(model);
  std::optional<Eigen::Vector3d> gr, gl;
  std::optional<std::uint64_t> first_step_phase;
  std::array<Eigen::Vector3d, 2> ref_in_box;
  std::array<Eigen::Vector3d, 2> rotation_truth;  // grasp rotation (frame G) at the same sample
  PlanInfo plan_geom;
  const pivot::pivot_geometry::BoxGeometry geom(plan_geom.box_size[0], plan_geom.box_size[1], plan_geom.box_size[2]);
  for (const auto& [step, st] : statuses) {
    auto si = states.find(step);
    auto ti = truths.find(step);
    if (si == states.end() || ti == truths.end()) continue;
    const Truth& t = ti->second;
    if (!gr && st.phase == pivot::pivot_estimator::ControllerPhase::kManipulate) {
      fk.Update(t.base_p, t.base_q, si->second);
      for (int h = 0; h < 2; ++h) {
        ref_in_box[h] = t.box_q.conjugate() * (fk.Hand(h).translation() - t.box_p);
      }
      for (int h = 0; h < 2; ++h) {
        const Eigen::Matrix3d R_BH = t.box_q.conjugate().toRotationMatrix() * fk.Hand(h).linear();
        const Eigen::Matrix3d R_BG = pivot::pivot_estimator::NominalHandRotationInBox(
            h == 0 ? pivot::estimation::kRight : pivot::estimation::kLeft);
        const Eigen::AngleAxisd aa(R_BG.transpose() * R_BH);
        rotation_truth[h] = aa.angle() * aa.axis();
      }
      gr = ref_in_box[0] - geom.GraspPoint(true, plan_geom.grasp_height);
      gl = ref_in_box[1] - geom.GraspPoint(false, plan_geom.grasp_height);
    }
    if (!first_step_phase && st.phase == pivot::pivot_estimator::ControllerPhase::kStep) first_step_phase = step;
  }
  if (!gr) {
    std::fprintf(stderr, "no PHASE_MANIPULATE sample with truth\n");
    return 2;
  }
  const Truth& last_truth = truths.rbegin()->second;
  const EstimateOutput* after_cycle = nullptr;
  for (const auto& e : outs) {
    if (first_step_phase && e.step >= *first_step_phase) {
      after_cycle = &e;
      break;
    }
  }
  if (after_cycle) Print("after the first pivot cycle", *after_cycle, last_truth, *gr, *gl);
  Print("last estimate", outs.back(), last_truth, *gr, *gl);
  // The grasp rotation (frame G: about the box's z, x, y at the nominal grasp): the first two
  // tilt the pad on its face, which a flat pad cannot do much.
  for (int h = 0; h < 2; ++h) {
    const Eigen::Vector3d& r = outs.back().params.grasp[h].rotation;
    const Eigen::Vector3d& g = rotation_truth[h];
    std::printf("  grasp %s rotation (about box z, x, y) (%.4f, %.4f, %.4f) rad, truth (%.4f, %.4f, %.4f)\n",
                h == 0 ? "right" : "left ", r.x(), r.y(), r.z(), g.x(), g.y(), g.z());
  }

  // Each rotation about a vertex, from the truth: how far the vertex moved over the floor, and
  // the box point that stayed most still (least squares over the floor plane of the box frame,
  // z = 0) with its rms motion. The estimator's pivot-point residual assumes the vertex itself
  // stays put.
  {
    std::vector<std::pair<int, std::vector<const Truth*>>> rotations;
    int last_vertex = -1;
    for (const auto& [step, st] : statuses) {
      auto ti = truths.find(step);
      const bool rotating = st.contact_state == 2 && st.vertex >= 0 && st.vertex <= 3 && ti != truths.end();
      if (!rotating) {
        last_vertex = -1;
        continue;
      }
      if (st.vertex != last_vertex) rotations.push_back({st.vertex, {}});
      last_vertex = st.vertex;
      rotations.back().second.push_back(&ti->second);
    }
    const char* names[4] = {"near_right", "near_left", "far_right", "far_left"};
    for (const auto& [vertex, poses] : rotations) {
      if (poses.size() < 10) continue;
      const Eigen::Vector3d v_B = geom.BottomVertex(static_cast<pivot::pivot_geometry::Vertex>(vertex));
      // P_k + R_k c = m in x and y: unknowns (c_x, c_y, m_x, m_y), c_z = 0.
      Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
      Eigen::Vector4d b = Eigen::Vector4d::Zero();
      for (const Truth* t : poses) {
        const Eigen::Matrix3d R = t->box_q.toRotationMatrix();
        for (int row = 0; row < 2; ++row) {
          const Eigen::Vector4d a(R(row, 0), R(row, 1), row == 0 ? -1.0 : 0.0, row == 1 ? -1.0 : 0.0);
          A += a * a.transpose();
          b -= a * t->box_p[row];
        }
      }
      const Eigen::Vector4d x = A.ldlt().solve(b);
      const Eigen::Vector3d still(x[0], x[1], 0.0);
      double ss = 0.0;
      for (const Truth* t : poses) ss += ((t->box_p + t->box_q * still).head<2>() - x.tail<2>()).squaredNorm();
      const Eigen::Vector3d v0 = poses.front()->box_p + poses.front()->box_q * v_B;
      const Eigen::Vector3d v1 = poses.back()->box_p + poses.back()->box_q * v_B;
      std::printf("  rotation about %s (truth): vertex moved %.1f mm over the floor (%.1f mm above it at the "
                  "start); stillest box point (%.3f, %.3f, 0) m, %.1f mm rms (vertex (%.3f, %.3f, 0))\n",
                  names[vertex], 1e3 * (v1 - v0).head<2>().norm(), 1e3 * v0.z(), still.x(), still.y(),
                  1e3 * std::sqrt(ss / static_cast<double>(poses.size())), v_B.x(), v_B.y());
    }
  }

  if (!trace.empty()) {
    std::ofstream f(trace);
    f << "step,t,mass,com_x,com_y,com_z,gr_x,gr_y,gr_z,gl_x,gl_y,gl_z,mass_obs,com_obs,rms,window\n";
    for (const auto& e : outs) {
      const Eigen::Vector3d dr = e.params.grasp[0].contact_point - e.nominal_contact[0];
      const Eigen::Vector3d dl = e.params.grasp[1].contact_point - e.nominal_contact[1];
      f << e.step << ',' << e.stamp << ',' << e.params.mass << ',' << e.params.com.x() << ',' << e.params.com.y()
        << ',' << e.params.com.z() << ',' << dr.x() << ',' << dr.y() << ',' << dr.z() << ',' << dl.x() << ','
        << dl.y() << ',' << dl.z() << ',' << e.mass_observable << ',' << e.com_observable << ',' << e.residual_rms
        << ',' << e.window_samples << '\n';
    }
  }

  if (!csv.empty()) {
    std::ofstream f(csv);
    f << "step,t,phase,contact_state,vertex,n_floor,floor_spread_mm,tilt_deg,"
         "slip_r_x,slip_r_y,slip_r_z,slip_l_x,slip_l_y,slip_l_z,"
         "base_err_mm,base_err_mrad,moment_x,moment_y,moment_truth_base_x,moment_truth_base_y,"
         "fz_total,vertex_err_mm,nu_z_mm,second_z_mm,box_px,box_py,box_pz,box_qw,box_qx,box_qy,box_qz,"
         "fr_x,fr_y,fr_z,fl_x,fl_y,fl_z,tr_x,tr_y,tr_z,tl_x,tl_y,tl_z,pr_x,pr_y,pr_z,pl_x,pl_y,pl_z,"
         "turn_r_z,turn_r_x,turn_r_y,turn_l_z,turn_l_x,turn_l_y,pads_mrad,seen_x,seen_y,seen_z\n";
    pivot::pivot_estimator::AdapterOptions ao;
    pivot::pivot_estimator::SampleAdapter adapter(model);
    const double g = 9.81;
    const pivot::pivot_geometry::Vertex all[4] = {
        pivot::pivot_geometry::Vertex::kNearRight, pivot::pivot_geometry::Vertex::kNearLeft,
        pivot::pivot_geometry::Vertex::kFarRight, pivot::pivot_geometry::Vertex::kFarLeft};
    std::optional<Eigen::Matrix3d> R_rl0;
    for (const auto& [step, st] : statuses) {
      auto si = states.find(step);
      auto ti = truths.find(step);
      if (si == states.end() || ti == truths.end()) continue;
      const auto mapping = pivot::pivot_estimator::MapPhase(st, ao);
      if (!mapping.holding) continue;
      const Truth& t = ti->second;
      pivot::estimation::Sample s;
      adapter.Convert(si->second, st, mapping, &s);  // status base: what the estimator sees
      fk.Update(t.base_p, t.base_q, si->second);      // truth base
      std::array<Eigen::Vector3d, 2> slip;
      for (int h = 0; h < 2; ++h) {
        slip[h] = t.box_q.conjugate() * (fk.Hand(h).translation() - t.box_p) - ref_in_box[h];
      }
      // Floor contacts: count and spread (a point contact has spread ~0).
      double spread = 0.0;
      for (const auto& a : t.floor) {
        for (const auto& b : t.floor) spread = std::max(spread, (a - b).norm());
      }
      const double tilt = std::acos(std::min(1.0, (t.box_q * Eigen::Vector3d::UnitZ()).z())) * 180.0 / M_PI;
      // Vertex: the labelled one, else the lowest in truth.
      int vi = st.vertex;
      if (vi < 0 || vi > 3) {
        double zmin = 1e9;
        for (int k = 0; k < 4; ++k) {
          const double z = (t.box_p + t.box_q * geom.BottomVertex(all[k])).z();
          if (z < zmin) {
            zmin = z;
            vi = k;
          }
        }
      }
      const Eigen::Vector3d nu = t.box_p + t.box_q * geom.BottomVertex(all[vi]);
      double second_z = 1e9;  // the lowest of the other bottom vertices
      for (int k = 0; k < 4; ++k) {
        if (k != vi) second_z = std::min(second_z, (t.box_p + t.box_q * geom.BottomVertex(all[k])).z());
      }
      // Where the floor contacts are relative to nu (the model puts f0 at nu).
      double verr = 0.0;
      for (const auto& a : t.floor) verr = std::max(verr, (a - nu).head<2>().norm());
      const Eigen::Vector3d pg = t.box_p + t.box_q * t.box_com;
      auto moment = [&](const std::array<Eigen::Vector3d, 2>& p) {
        Eigen::Vector3d mo = (pg - nu).cross(Eigen::Vector3d(0, 0, -t.box_mass * g));
        for (int h = 0; h < 2; ++h) mo += (p[h] - nu).cross(s.hand[h].force) + s.hand[h].torque;
        return mo;
      };
      const Eigen::Vector3d m_est = moment({s.hand[0].position, s.hand[1].position});
      // Same wrench, hand positions from the truth waist (the torque about the contact point is
      // unchanged by a pure translation of the waist; a waist rotation error also rotates the
      // wrench, which this column does not undo).
      const Eigen::Vector3d m_tru = moment({fk.Hand(0).translation(), fk.Hand(1).translation()});
      const Eigen::Vector3d bp = st.base_position - t.base_p;
      f << step << ',' << si->second.stamp << ',' << static_cast<int>(st.phase) << ',' << st.contact_state << ','
        << st.vertex << ',' << t.floor.size() << ',' << 1e3 * spread << ',' << tilt << ',' << slip[0].x() * 1e3 << ','
        << slip[0].y() * 1e3 << ',' << slip[0].z() * 1e3 << ',' << slip[1].x() * 1e3 << ',' << slip[1].y() * 1e3
        << ',' << slip[1].z() * 1e3 << ',' << bp.norm() * 1e3 << ',' << 1e3 * Angle(st.base_orientation, t.base_q)
        << ',' << m_est.x() << ',' << m_est.y() << ',' << m_tru.x() << ',' << m_tru.y() << ','
        << (s.hand[0].force + s.hand[1].force).z() << ',' << 1e3 * verr << ',' << 1e3 * nu.z() << ','
        << 1e3 * second_z << ',' << t.box_p.x() << ',' << t.box_p.y() << ',' << t.box_p.z() << ',' << t.box_q.w()
        << ',' << t.box_q.x() << ',' << t.box_q.y() << ',' << t.box_q.z();
      for (int h = 0; h < 2; ++h) f << ',' << s.hand[h].force.x() << ',' << s.hand[h].force.y() << ',' << s.hand[h].force.z();
      for (int h = 0; h < 2; ++h) f << ',' << s.hand[h].torque.x() << ',' << s.hand[h].torque.y() << ',' << s.hand[h].torque.z();
      for (int h = 0; h < 2; ++h) f << ',' << s.hand[h].position.x() << ',' << s.hand[h].position.y() << ',' << s.hand[h].position.z();
      // How each pad has turned in the grasp since manipulation started (truth; frame G, mrad:
      // about the box's z, x, y): the rigid-grasp model takes this as 0.
      std::array<Eigen::Matrix3d, 2> R_BH0;
      for (int h = 0; h < 2; ++h) {
        const Eigen::Matrix3d R_BG = pivot::pivot_estimator::NominalHandRotationInBox(
            h == 0 ? pivot::estimation::kRight : pivot::estimation::kLeft);
        const Eigen::Matrix3d R_BH = t.box_q.conjugate().toRotationMatrix() * fk.Hand(h).linear();
        const Eigen::AngleAxisd aa(R_BG.transpose() * R_BH);
        const Eigen::Vector3d turn = aa.angle() * aa.axis() - rotation_truth[h];
        f << ',' << 1e3 * turn.x() << ',' << 1e3 * turn.y() << ',' << 1e3 * turn.z();
        const Eigen::Vector3d& r0 = rotation_truth[h];
        R_BH0[h] = R_BG * (r0.norm() > 0.0 ? Eigen::AngleAxisd(r0.norm(), r0.normalized()).toRotationMatrix()
                                           : Eigen::Matrix3d::Identity());
      }
      // What the estimator could see of it: the angle between the two pads' measured orientations
      // against its value at the first holding sample (kinematics only) ...
      const Eigen::Matrix3d R_rl =
          s.hand[0].orientation.toRotationMatrix().transpose() * s.hand[1].orientation.toRotationMatrix();
      if (!R_rl0) R_rl0 = R_rl;
      f << ',' << 1e3 * Eigen::AngleAxisd(R_rl0->transpose() * R_rl).angle();
      // ... and the error of the box orientation the right pad implies at its first grasp
      // rotation (box frame, mrad).
      const Eigen::AngleAxisd seen(t.box_q.conjugate().toRotationMatrix() * s.hand[0].orientation.toRotationMatrix() *
                                   R_BH0[0].transpose());
      const Eigen::Vector3d sv = seen.angle() * seen.axis();
      f << ',' << 1e3 * sv.x() << ',' << 1e3 * sv.y() << ',' << 1e3 * sv.z() << '\n';
    }
  }
  return 0;
}
