#include "pivot/control/whole_body_ik.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pivot::control {

using robot_model::ConfigVector;
using robot_model::kNumJoints;
using robot_model::kNv;
using robot_model::RotationError;

namespace {

bool Finite(const Eigen::Isometry3d& x) { return x.matrix().allFinite(); }

}  // namespace

bool WholeBodyIkOptions::IsValid(std::string* why) const {
  std::ostringstream err;
  if (iterations < 1 || iterations > 50) err << "WholeBodyIkOptions.iterations must be in [1, 50]; ";
  if (!(std::isfinite(damping) && damping >= 0.0)) err << "damping must be >= 0; ";
  if (!(std::isfinite(dt) && dt > 0.0)) err << "dt must be > 0; ";
  if (!(std::isfinite(momentum_gain) && momentum_gain >= 0.0 && momentum_gain * dt <= 1.0))
    err << "momentum_gain must be >= 0 with momentum_gain * dt <= 1; ";
  const double w[] = {foot_weight, hand_position_weight, hand_orientation_weight, hand_normal_weight, com_weight,
                      waist_height_weight, waist_orientation_weight, chest_weight, posture_weight};
  for (double x : w) {
    if (!(std::isfinite(x) && x >= 0.0)) {
      err << "task weights must be finite and >= 0; ";
      break;
    }
  }
  if (!(std::isfinite(limit_margin) && limit_margin > 0.0)) err << "limit_margin must be > 0; ";
  if (!(std::isfinite(limit_weight) && limit_weight >= 0.0)) err << "limit_weight must be >= 0; ";
  if (!(velocity_limit_fraction > 0.0 && velocity_limit_fraction <= 1.0))
    err << "velocity_limit_fraction must be in (0, 1]; ";
  if (!(std::isfinite(max_base_speed) && max_base_speed > 0.0)) err << "max_base_speed must be > 0; ";
  if (!(std::isfinite(head_pitch_rate) && head_pitch_rate > 0.0)) err << "head_pitch_rate must be > 0; ";
  if (why != nullptr) *why = err.str();
  return err.str().empty();
}

WholeBodyIk::WholeBodyIk(const robot_model::Model& model, const WholeBodyIkOptions& options)
    : model_(model),
      options_(options),
      f_rhand_(model.FrameIndex("r_hand_contact")),
      f_lhand_(model.FrameIndex("l_hand_contact")),
      f_rsole_(model.FrameIndex("r_sole")),
      f_lsole_(model.FrameIndex("l_sole")),
      f_waist_(model.FrameIndex("waist")),
      f_chest_(model.FrameIndex("chest")),
      j_head_pitch_(model.JointIndex("hp")),
      posture_ref_(robot_model::Model::HalfSitting()),
      q_(robot_model::StandingConfiguration(model, robot_model::Model::HalfSitting())),
      data_(model),
      llt_(kNv) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  for (const char* name : {"hy", "hp", "rh", "lh"}) locked_.set(model.JointIndex(name));
  J_.setZero();
  Jc_.setZero();
  Jn_.setZero();
  Reset(q_);
}

void WholeBodyIk::Reset(const ConfigVector& q) {
  q_ = q;
  q_.segment<4>(3).normalize();
  robot_model::ForwardKinematics(model_, q_, &data_);
}

void WholeBodyIk::AddPose(int frame, const Eigen::Isometry3d& target, double wp, double wo,
                          double wn) {
  const Eigen::Isometry3d& x = data_.frame_pose[frame];
  robot_model::FrameJacobian(model_, data_, frame, &J_);
  const Eigen::Vector3d ep = target.translation() - x.translation();
  const Eigen::Vector3d eo = RotationError(target.linear(), x.linear());
  const auto Jl = J_.topRows<3>();
  const auto Ja = J_.bottomRows<3>();
  H_.noalias() += wp * Jl.transpose() * Jl;
  g_.noalias() += wp * Jl.transpose() * ep;
  if (wo > 0.0) {
    H_.noalias() += wo * Ja.transpose() * Ja;
    g_.noalias() += wo * Ja.transpose() * eo;
  }
  if (wn > 0.0) {
    // Frame z axis along the target's: e = z_t - z, d(z)/dt = omega x z = -[z]x omega.
    const Eigen::Vector3d z = x.linear().col(2);
    const Eigen::Vector3d en = target.linear().col(2) - z;
    Eigen::Matrix3d skew;
    skew << 0.0, -z.z(), z.y(), z.z(), 0.0, -z.x(), -z.y(), z.x(), 0.0;
    Jn_.noalias() = -skew * Ja;
    H_.noalias() += wn * Jn_.transpose() * Jn_;
    g_.noalias() += wn * Jn_.transpose() * en;
  }
}

bool WholeBodyIk::Iterate(const WholeBodyTargets& t, const Eigen::Vector2d& com_goal,
                          WholeBodyIkSummary* summary) {
  const WholeBodyIkOptions& o = options_;
  H_.setZero();
  g_.setZero();
  AddPose(f_rsole_, t.right_foot, o.foot_weight, o.foot_weight);
  AddPose(f_lsole_, t.left_foot, o.foot_weight, o.foot_weight);
  if (t.track_right_hand) AddPose(f_rhand_, t.right_hand, o.hand_position_weight, o.hand_orientation_weight, o.hand_normal_weight);
  if (t.track_left_hand) AddPose(f_lhand_, t.left_hand, o.hand_position_weight, o.hand_orientation_weight, o.hand_normal_weight);

  // CoM x, y (resolved momentum: the goal is p_g + P/M dt, fixed over the step's iterations).
  robot_model::ComJacobian(model_, data_, &Jc_);
  {
    const auto Jxy = Jc_.topRows<2>();
    const Eigen::Vector2d e = com_goal - data_.com.head<2>();
    H_.noalias() += o.com_weight * Jxy.transpose() * Jxy;
    g_.noalias() += o.com_weight * Jxy.transpose() * e;
  }
  // Waist height and orientation (upright, heading).
  const Eigen::Matrix3d upright = Eigen::AngleAxisd(t.heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  {
    robot_model::FrameJacobian(model_, data_, f_waist_, &J_);
    const Eigen::Isometry3d& x = data_.frame_pose[f_waist_];
    const auto Jz = J_.row(2);
    H_.noalias() += o.waist_height_weight * Jz.transpose() * Jz;
    g_.noalias() += o.waist_height_weight * Jz.transpose() * (t.waist_height - x.translation().z());
    const auto Ja = J_.bottomRows<3>();
    const double w = o.waist_orientation_weight * t.waist_orientation_scale;
    H_.noalias() += w * Ja.transpose() * Ja;
    g_.noalias() += w * Ja.transpose() * RotationError(upright, x.linear());
  }
  {
    robot_model::FrameJacobian(model_, data_, f_chest_, &J_);
    const auto Ja = J_.bottomRows<3>();
    H_.noalias() += o.chest_weight * Ja.transpose() * Ja;
    g_.noalias() +=
        o.chest_weight * Ja.transpose() * RotationError(upright, data_.frame_pose[f_chest_].linear());
  }
  // Posture (joint columns only).
  for (int j = 0; j < kNumJoints; ++j) {
    H_(6 + j, 6 + j) += o.posture_weight;
    g_[6 + j] += o.posture_weight * (posture_ref_[j] - q_[7 + j]);
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const double d = std::min(q_[7 + j] - model_.lower_limits()[j], model_.upper_limits()[j] - q_[7 + j]);
    if (d < o.limit_margin) {
      const double s = 1.0 - std::max(0.0, d) / o.limit_margin;
      H_(6 + j, 6 + j) += o.limit_weight * s * s;
    }
  }
  H_.diagonal().array() += o.damping * o.damping;
  if (!H_.allFinite() || !g_.allFinite()) return false;

  bool pinned[kNv];
  for (int c = 0; c < kNv; ++c) pinned[c] = c >= 6 && locked_[c - 6];
  const robot_model::JointVector& lo = model_.lower_limits();
  const robot_model::JointVector& hi = model_.upper_limits();
  int n_pinned = 0;
  for (int pass = 0; pass <= kNumJoints; ++pass) {
    H_work_ = H_;
    for (int c = 0; c < kNv; ++c) {
      if (!pinned[c]) continue;
      H_work_.row(c).setZero();
      H_work_.col(c).setZero();
      H_work_(c, c) = 1.0;
    }
    llt_.compute(H_work_);
    dv_ = llt_.solve(g_);
    for (int c = 0; c < kNv; ++c) {
      if (pinned[c]) dv_[c] = 0.0;
    }
    bool changed = false;
    for (int j = 0; j < kNumJoints; ++j) {
      const int c = 6 + j;
      if (pinned[c]) continue;
      const double qj = q_[7 + j];
      if ((qj >= hi[j] - 1e-9 && dv_[c] > 0.0) || (qj <= lo[j] + 1e-9 && dv_[c] < 0.0)) {
        pinned[c] = true;
        changed = true;
        ++n_pinned;
      }
    }
    if (!changed) break;
  }
  if (!dv_.allFinite()) return false;

  // Uniform scaling to the velocity limits of one iteration's share of the period.
  const double h = o.dt / o.iterations;
  double ratio = 0.0;
  for (int c = 0; c < 6; ++c) ratio = std::max(ratio, std::abs(dv_[c]) / (o.max_base_speed * h));
  const robot_model::JointVector& vmax = model_.velocity_limits();
  for (int j = 0; j < kNumJoints; ++j)
    ratio = std::max(ratio, std::abs(dv_[6 + j]) / (o.velocity_limit_fraction * vmax[j] * h));
  if (ratio > 1.0) {
    dv_ /= ratio;
    summary->velocity_limited = true;
  }
  robot_model::Integrate(q_, dv_, 1.0, &q_);
  for (int j = 0; j < kNumJoints; ++j) q_[7 + j] = std::min(hi[j], std::max(lo[j], q_[7 + j]));
  robot_model::ForwardKinematics(model_, q_, &data_);
  summary->pinned_joints = std::max(summary->pinned_joints, n_pinned);
  return true;
}

WholeBodyIkSummary WholeBodyIk::Step(const WholeBodyTargets& t) {
  WholeBodyIkSummary s;
  if (!Finite(t.right_hand) || !Finite(t.left_hand) || !Finite(t.right_foot) ||
      !Finite(t.left_foot) || !t.com_reference.allFinite() || !std::isfinite(t.waist_height) ||
      !std::isfinite(t.heading) ||
      !(std::isfinite(t.waist_orientation_scale) && t.waist_orientation_scale >= 0.0)) {
    s.ok = false;
    return s;
  }
  if (std::isfinite(t.head_pitch)) {
    double& q = q_[7 + j_head_pitch_];
    const double goal = std::clamp(t.head_pitch, model_.lower_limits()[j_head_pitch_],
                                   model_.upper_limits()[j_head_pitch_]);
    const double step = options_.head_pitch_rate * options_.dt;
    if (q != goal) {
      q += std::clamp(goal - q, -step, step);
      robot_model::ForwardKinematics(model_, q_, &data_);  // the CoM moves with the head
    }
  }
  const double mass = data_.mass;
  const Eigen::Vector2d pg = data_.com.head<2>();
  s.linear_momentum = options_.momentum_gain * mass * (t.com_reference - pg);
  const Eigen::Vector2d com_goal = pg + s.linear_momentum / mass * options_.dt;
  const ConfigVector q_before = q_;
  for (int it = 0; it < options_.iterations; ++it) {
    if (!Iterate(t, com_goal, &s)) {
      Reset(q_before);
      s.ok = false;
      return s;
    }
  }
  auto err = [&](int frame, const Eigen::Isometry3d& target, double* ep, double* eo) {
    const Eigen::Isometry3d& x = data_.frame_pose[frame];
    *ep = (target.translation() - x.translation()).norm();
    *eo = RotationError(target.linear(), x.linear()).norm();
  };
  err(f_rhand_, t.right_hand, &s.right_hand_position_error, &s.right_hand_orientation_error);
  err(f_lhand_, t.left_hand, &s.left_hand_position_error, &s.left_hand_orientation_error);
  s.right_hand_normal_error = (t.right_hand.linear().col(2) - FramePose(f_rhand_).linear().col(2)).norm();
  s.left_hand_normal_error = (t.left_hand.linear().col(2) - FramePose(f_lhand_).linear().col(2)).norm();
  double p1, o1, p2, o2;
  err(f_rsole_, t.right_foot, &p1, &o1);
  err(f_lsole_, t.left_foot, &p2, &o2);
  s.foot_position_error = std::max(p1, p2);
  s.foot_orientation_error = std::max(o1, o2);
  s.com_error = (t.com_reference - data_.com.head<2>()).norm();
  return s;
}

}  // namespace pivot::control
