#include "synthetic_run.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>

namespace pivot::pivot_estimator::synthetic {

using pivot_geometry::PivotStep;
using pivot_geometry::StepType;
using robot_model::IkTarget;

RunConfig::RunConfig() {
  plan.plan_id = "synthetic";
  plan.box_mass = 2.5;  // the plan's nominal mass is not the truth: the estimate must come from data
  estimation::EstimationModel m = ModelForPlan(plan);
  grasp[0].contact_point = m.NominalContactPoint(estimation::kRight) + Eigen::Vector3d(0.005, 0.0, 0.008);
  grasp[0].rotation = Eigen::Vector3d(0.010, -0.006, 0.012);
  grasp[1].contact_point = m.NominalContactPoint(estimation::kLeft) + Eigen::Vector3d(-0.006, 0.0, -0.005);
  grasp[1].rotation = Eigen::Vector3d(-0.008, 0.005, -0.010);
}

std::vector<PivotStep> CycleSteps(int cycles, double rest_between_s) {
  std::vector<PivotStep> out;
  const std::vector<PivotStep> table2 = pivot_geometry::PaperTable2Sequence();
  for (int c = 0; c < cycles; ++c) {
    if (c > 0 && rest_between_s > 0) out.push_back(PivotStep::RobotStep(0.0, rest_between_s));
    for (PivotStep s : table2) {
      if (c % 2 == 1 && s.type == StepType::kRotate) s.angle_rad = -s.angle_rad;
      out.push_back(s);
    }
  }
  return out;
}

namespace {
Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}
}  // namespace

RunSynthesizer::RunSynthesizer(const robot_model::Model& model, const RunConfig& config)
    : model_(model),
      config_(config),
      est_model_(ModelForPlan(config.plan)),
      q_(robot_model::StandingConfiguration(model, robot_model::Model::HalfSitting())),
      ws_(model),
      rng_(config.seed) {
  pivot_geometry::BoxGeometry box(config.plan.box_size[0], config.plan.box_size[1], config.plan.box_size[2]);
  const auto steps = CycleSteps(config.cycles, config.rest_between_s);
  auto pred = pivot_geometry::PredictSequence(box, config.initial, steps);
  if (!pred.ok) throw std::runtime_error("synthetic run: invalid sequence: " + pred.error);
  trajectory_ = pred.trajectory;
  // Last segment of each cycle: every 6 pivot primitives.
  int primitives = 0;
  for (const auto& seg : trajectory_.segments()) {
    if (seg.step.type == StepType::kStep) continue;
    if (++primitives % 6 == 0) cycle_last_segment_.push_back(seg.index);
  }
  seq_start_ = config.grasp_s + config.rest_before_s;
  num_samples_ = static_cast<int>(
      std::lround((seq_start_ + trajectory_.duration() + config.rest_after_s) / config.dt));
  for (int h = 0; h < 2; ++h) {
    f_contact_[h] = model.FrameIndex(h == 0 ? "r_hand_contact" : "l_hand_contact");
    f_sensor_[h] = model.FrameIndex(h == 0 ? "r_wrist_ft" : "l_wrist_ft");
  }
  // Whole-body IK: floating base, feet where half-sitting puts them, hands on the box. Neck and
  // finger joints stay put.
  ik_.fixed_base = false;
  ik_.locked.set(14);
  ik_.locked.set(15);
  ik_.locked.set(22);
  ik_.locked.set(29);
  ik_.position_tolerance = 1e-8;
  ik_.orientation_tolerance = 1e-8;
  ik_.max_iterations = 500;
  robot_model::Data d(model);
  robot_model::ForwardKinematics(model, q_, &d);
  targets_.push_back(IkTarget::Pose(model.FrameIndex("r_sole"), d.frame_pose[model.FrameIndex("r_sole")]));
  targets_.push_back(IkTarget::Pose(model.FrameIndex("l_sole"), d.frame_pose[model.FrameIndex("l_sole")]));
  targets_.push_back(IkTarget::Pose(f_contact_[0], Eigen::Isometry3d::Identity()));
  targets_.push_back(IkTarget::Pose(f_contact_[1], Eigen::Isometry3d::Identity()));
}

std::uint64_t RunSynthesizer::pivot_start_step() const {
  return config_.first_step + static_cast<std::uint64_t>(std::lround(seq_start_ / config_.dt));
}
std::uint64_t RunSynthesizer::pivot_end_step() const {
  return config_.first_step +
         static_cast<std::uint64_t>(std::lround((seq_start_ + trajectory_.duration()) / config_.dt));
}
std::uint64_t RunSynthesizer::cycle_end_step(int cycle) const {
  const auto& seg = trajectory_.segments().at(static_cast<std::size_t>(cycle_last_segment_.at(static_cast<std::size_t>(cycle))));
  return config_.first_step + static_cast<std::uint64_t>(std::lround((seq_start_ + seg.t_end) / config_.dt));
}

bool RunSynthesizer::Next(SyntheticSample* out) {
  if (index_ >= num_samples_) return false;
  const RunConfig& c = config_;
  const double tau = index_ * c.dt;
  const std::uint64_t step = c.first_step + static_cast<std::uint64_t>(index_);
  ++index_;

  // Box motion and what the controller would report.
  StatusInput& st = out->status;
  st = StatusInput();
  st.step = step;
  st.stamp = step * c.dt;
  st.plan_id = c.plan.plan_id;
  pivot_geometry::BoxMotion motion;
  bool pivoting = false;
  double squeeze = c.squeeze_n;
  double lift = c.rest_lift_n;
  if (tau < c.grasp_s) {
    st.phase = ControllerPhase::kGrasp;
    const double ramp = std::min(1.0, tau / (0.6 * c.grasp_s));
    squeeze *= ramp;
    lift *= ramp;
    motion.pose = trajectory_.PoseAt(0.0);
  } else {
    st.phase = ControllerPhase::kManipulate;
    const double ts = tau - seq_start_;
    if (ts < 0.0 || ts >= trajectory_.duration()) {
      motion.pose = trajectory_.PoseAt(ts < 0.0 ? 0.0 : trajectory_.duration());
    } else {
      motion = trajectory_.MotionAt(ts);
      const auto& seg = trajectory_.segments()[static_cast<std::size_t>(trajectory_.SegmentIndexAt(ts))];
      if (seg.step.type == StepType::kStep) {
        st.phase = ControllerPhase::kStep;
      } else {
        pivoting = true;
        st.contact_state = seg.step.type == StepType::kRotate ? 2 : 1;
        st.vertex = static_cast<int>(seg.step.vertex);
      }
    }
  }
  const Eigen::Isometry3d T_WB = motion.pose.ToIsometry();
  out->box = T_WB;

  // Robot: whole-body IK to the grasp poses (warm start).
  for (int h = 0; h < 2; ++h) {
    const Eigen::Isometry3d T_WH =
        estimation::HandPoseFromBox(est_model_, static_cast<estimation::Hand>(h), T_WB, c.grasp[h]);
    targets_[2 + h].position = T_WH.translation();
    targets_[2 + h].rotation = T_WH.linear();
  }
  const robot_model::IkSummary ik = robot_model::SolveIk(model_, targets_, ik_, &q_, &ws_);
  if (!ik.converged || ik.max_position_error > 1e-6 || ik.max_orientation_error > 1e-6) {
    std::ostringstream os;
    os << "synthetic run: IK cannot follow the box at t = " << tau << " s (" << ik.message
       << ", position error " << ik.max_position_error << " m)";
    throw std::runtime_error(os.str());
  }
  q_.segment<4>(3).normalize();
  robot_model::ForwardKinematics(model_, q_, &ws_.data);
  std::array<Eigen::Vector3d, 2> p_c, p_s;
  std::array<Eigen::Matrix3d, 2> R_S;
  for (int h = 0; h < 2; ++h) {
    out->hand[h] = ws_.data.frame_pose[f_contact_[h]];
    p_c[h] = out->hand[h].translation();
    p_s[h] = ws_.data.frame_pose[f_sensor_[h]].translation();
    R_S[h] = ws_.data.frame_pose[f_sensor_[h]].linear();
  }

  // Forces on the box (world): squeeze along the contact line (no moment), then the balance.
  const Eigen::Vector3d u = (p_c[1] - p_c[0]).normalized();
  std::array<Eigen::Vector3d, 2> f = {squeeze * u, -squeeze * u};
  const Eigen::Vector3d g(0.0, 0.0, -est_model_.gravity);
  const Eigen::Vector3d p_g = T_WB * c.com;
  Eigen::Vector3d a_g = Eigen::Vector3d::Zero();
  if (pivoting) {
    const Eigen::Vector3d nu = motion.pivot_world;
    const Eigen::Vector3d r = p_g - nu;
    const Eigen::Vector3d& w = motion.angular_velocity;
    const Eigen::Vector3d& alpha = motion.angular_acceleration;
    Eigen::Vector3d m_req = -r.cross(c.mass * g);
    if (c.dynamics) {
      a_g = alpha.cross(r) + w.cross(w.cross(r));
      const double dx = c.plan.box_size[0], dy = c.plan.box_size[1], dz = c.plan.box_size[2];
      const Eigen::Vector3d I_diag = c.mass / 12.0 *
          Eigen::Vector3d(dy * dy + dz * dz, dx * dx + dz * dz, dx * dx + dy * dy);
      const Eigen::Matrix3d I_W = T_WB.linear() * I_diag.asDiagonal() * T_WB.linear().transpose();
      m_req += c.mass * r.cross(a_g) + I_W * alpha + w.cross(I_W * w);
    }
    Eigen::Matrix<double, 3, 6> A;
    A << Skew(p_c[0] - nu), Skew(p_c[1] - nu);
    const Eigen::Matrix<double, 6, 1> delta = A.transpose() * (A * A.transpose()).inverse() * m_req;
    f[0] += delta.head<3>();
    f[1] += delta.tail<3>();
  } else {
    f[0].z() += lift;
    f[1].z() += lift;
  }
  const Eigen::Vector3d floor = c.mass * a_g - c.mass * g - f[0] - f[1];
  if (!(floor.z() > 0.0)) {
    std::ostringstream os;
    os << "synthetic run: the floor would have to pull the box down at t = " << tau << " s";
    throw std::runtime_error(os.str());
  }
  out->force = f;

  // Sensors: on the robot = minus on the box; sensor axes; torque about the sensor origin.
  StateInput& s = out->state;
  s.step = step;
  s.stamp = st.stamp;
  s.q = q_.tail<robot_model::kNumJoints>();
  for (int h = 0; h < 2; ++h) {
    const Eigen::Vector3d on_robot = -f[h];
    const Eigen::Vector3d torque = (p_c[h] - p_s[h]).cross(on_robot);
    Eigen::Vector3d nf, nt;
    for (int i = 0; i < 3; ++i) nf(i) = c.force_std_n * normal_(rng_);
    for (int i = 0; i < 3; ++i) nt(i) = c.torque_std_nm * normal_(rng_);
    s.wrist_force[h] = R_S[h].transpose() * on_robot + nf;
    s.wrist_torque[h] = R_S[h].transpose() * torque + nt;
  }

  st.base_position = q_.head<3>();
  st.base_orientation = Eigen::Quaterniond(q_(3), q_(4), q_(5), q_(6));
  // Normal (squeeze) components along each pad's normal, which points into the box.
  st.normal_force_right = f[0].dot(out->hand[0].linear().col(2));
  st.normal_force_left = f[1].dot(out->hand[1].linear().col(2));
  out->holding = st.phase != ControllerPhase::kGrasp ||
                 (st.normal_force_right > 10.0 && st.normal_force_left > 10.0);
  return true;
}

}  // namespace pivot::pivot_estimator::synthetic
