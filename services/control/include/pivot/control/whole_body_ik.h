// Whole-body inverse kinematics of one control step (paper §4: hands on the box, feet fixed or
// stepping, CoM/waist for balance, chest upright).
//
// Weighted damped least squares on the 36 floating-base velocity columns (robot_model Jacobians):
//   min_dv  sum_k w_k |J_k dv - e_k|^2 + posture_weight |dq - (q_ref - q)|^2 + lambda^2 |dv|^2
// Tasks (rows): both soles, full pose (6 + 6); both hand pads (r_hand_contact / l_hand_contact),
// position, pad normal and (weakly) full orientation; CoM x, y (2); waist height (1) and orientation (3); chest
// orientation (3); joint posture (30). Priorities are expressed by weights one to seven orders of
// magnitude apart (feet > CoM ~ hands > waist, chest > posture), which with one warm-started
// iteration per 5 ms step tracks smooth targets within a fraction of a millimetre.
//
// The CoM task is resolved momentum control (Kajita et al. 2003, paper §4.4): the step asks for
// the linear momentum P = k M (p~_g - p_g) in x, y, i.e. the CoM moves by P/M * dt this step
// (rows of the centroidal momentum matrix / M = CoM Jacobian).
//
// Joints at a limit that the step would push through are pinned and the step re-solved; the neck
// and the two 1-DoF hands are locked (the neck pitch can be set, WholeBodyTargets::head_pitch);
// every joint's change per step is bounded by its velocity
// limit (the step is scaled uniformly, so the task direction is kept). No allocation: every
// buffer is a member sized at construction.
#pragma once

#include <bitset>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pivot/robot_model/kinematics.h"

namespace pivot::control {

struct WholeBodyIkOptions {
  int iterations = 1;        // DLS iterations per Step (warm-started). [1, 50]
  // lambda. Large on purpose: next to task weights of 1e3-1e6 it only acts near singular arm
  // configurations, where it stops the wrists from spinning through the singularity.
  double damping = 3.0;
  double dt = 0.005;         // control period [s]
  double momentum_gain = 20.0;  // k of P = k M (p~_g - p_g) [1/s]; k * dt must be <= 1
  // Weights. The CoM row asks for only k dt (10 %) of its error per step, so its weight is
  // effectively k dt * com_weight = 1e4, level with the hands; the feet are two orders above.
  double foot_weight = 1e6;
  double hand_position_weight = 1e4;
  // Hand orientation: the pad normal (z axis of the pad frame) along the target's is firm
  // (hand_normal_weight); the rotation about the normal is only weakly held
  // (hand_orientation_weight on the full rotation error), which keeps the wrists away from their
  // singular, fast-spinning solutions. rad vs m: 1 rad ~ 0.1 m at weight ratio 1e-2.
  double hand_normal_weight = 10.0;
  double hand_orientation_weight = 30.0;
  double com_weight = 1e5;
  // Firm enough that holding the faces' orientation (hand_orientation_weight) does not fold
  // the robot into a deep crouch (10 let the waist sink to 0.36 m during Table 2 in Bullet).
  double waist_height_weight = 100.0;
  double waist_orientation_weight = 10.0;
  double chest_weight = 1.0;
  double posture_weight = 0.1;
  // Joint-limit damping: within limit_margin [rad] of a limit a joint's motion is penalised with
  // limit_weight * (1 - d / limit_margin)^2, so it approaches the limit smoothly instead of
  // toggling between pinned and free (which makes the reference robot chatter at 100 Hz).
  double limit_margin = 0.15;
  double limit_weight = 1e3;
  // Fraction of each joint's URDF velocity limit usable per step (the rest is margin for the
  // servo). (0, 1].
  double velocity_limit_fraction = 0.8;
  double max_base_speed = 0.5;  // [m/s] and [rad/s] bound on the base columns per step
  // The neck is locked (no task uses it); WholeBodyTargets::head_pitch moves its pitch joint at
  // this rate [rad/s], > 0, well under the joint's 5 rad/s.
  double head_pitch_rate = 0.3;
  bool IsValid(std::string* why) const;
};

// Targets of one step, world frame.
struct WholeBodyTargets {
  Eigen::Isometry3d right_hand = Eigen::Isometry3d::Identity();  // r_hand_contact pose
  Eigen::Isometry3d left_hand = Eigen::Isometry3d::Identity();   // l_hand_contact pose
  bool track_right_hand = true;
  bool track_left_hand = true;
  Eigen::Isometry3d right_foot = Eigen::Isometry3d::Identity();  // r_sole pose
  Eigen::Isometry3d left_foot = Eigen::Isometry3d::Identity();   // l_sole pose
  Eigen::Vector2d com_reference = Eigen::Vector2d::Zero();       // p~_g (x, y)
  double waist_height = 0.649;  // waist origin z
  double heading = 0.0;         // yaw of waist and chest [rad]; both kept upright
  // This step's multiple of WholeBodyIkOptions::waist_orientation_weight (finite, >= 0).
  double waist_orientation_scale = 1.0;
  // Neck pitch to move to [rad, + forward], clamped to the joint's limits; NaN keeps it where it
  // is. Not a task: the locked joint is set directly, at WholeBodyIkOptions::head_pitch_rate.
  double head_pitch = std::numeric_limits<double>::quiet_NaN();
};

struct WholeBodyIkSummary {
  // Errors at the configuration after the step.
  double right_hand_position_error = 0.0;  // m
  double left_hand_position_error = 0.0;
  double right_hand_orientation_error = 0.0;  // rad (full rotation)
  double right_hand_normal_error = 0.0;       // |z_target - z| of the pad normal
  double left_hand_normal_error = 0.0;
  double left_hand_orientation_error = 0.0;
  double foot_position_error = 0.0;  // max over both feet, m
  double foot_orientation_error = 0.0;
  double com_error = 0.0;  // |p~_g - p_g| (x, y) after the step, m
  Eigen::Vector2d linear_momentum = Eigen::Vector2d::Zero();  // P asked this step, N s
  int pinned_joints = 0;    // joints pinned at a limit this step
  bool velocity_limited = false;
  bool ok = true;           // false: non-finite target or solve; q left unchanged
};

class WholeBodyIk {
 public:
  // Throws std::invalid_argument when options are invalid. The model must outlive this object.
  WholeBodyIk(const robot_model::Model& model, const WholeBodyIkOptions& options);

  // Sets the warm-start configuration (the reference robot) and runs FK on it.
  void Reset(const robot_model::ConfigVector& q);
  // Joint posture the null space is pulled to (default half-sitting).
  void set_posture_reference(const robot_model::JointVector& q_ref) { posture_ref_ = q_ref; }

  // One control step: `iterations` DLS iterations from q(); q() and data() updated.
  WholeBodyIkSummary Step(const WholeBodyTargets& targets);

  const robot_model::ConfigVector& q() const { return q_; }
  const robot_model::Data& data() const { return data_; }  // FK at q()
  const Eigen::Vector3d& com() const { return data_.com; }
  const Eigen::Isometry3d& FramePose(int frame) const { return data_.frame_pose[frame]; }
  int right_hand_frame() const { return f_rhand_; }
  int left_hand_frame() const { return f_lhand_; }
  int right_foot_frame() const { return f_rsole_; }
  int left_foot_frame() const { return f_lsole_; }
  int waist_frame() const { return f_waist_; }
  int chest_frame() const { return f_chest_; }
  const WholeBodyIkOptions& options() const { return options_; }

 private:
  using Matrix36 = Eigen::Matrix<double, robot_model::kNv, robot_model::kNv>;
  void AddPose(int frame, const Eigen::Isometry3d& target, double wp, double wo, double wn = 0.0);
  bool Iterate(const WholeBodyTargets& targets, const Eigen::Vector2d& com_goal,
               WholeBodyIkSummary* summary);

  const robot_model::Model& model_;
  WholeBodyIkOptions options_;
  int f_rhand_, f_lhand_, f_rsole_, f_lsole_, f_waist_, f_chest_;
  int j_head_pitch_;  // joint index of the neck pitch (locked)
  std::bitset<robot_model::kNumJoints> locked_;
  robot_model::JointVector posture_ref_;
  robot_model::ConfigVector q_;
  robot_model::Data data_;
  robot_model::Matrix6x36 J_;
  robot_model::Matrix3x36 Jc_;
  robot_model::Matrix3x36 Jn_;
  Matrix36 H_, H_work_;
  robot_model::VelocityVector g_, dv_;
  Eigen::LLT<Matrix36> llt_;
};

}  // namespace pivot::control
