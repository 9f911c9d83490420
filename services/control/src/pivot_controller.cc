#include "pivot/control/pivot_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "pivot/control/pose_interpolation.h"
#include "pivot/pivot_geometry/box_geometry.h"

namespace pivot::control {

using pivot_geometry::BoxPose3;
using pivot_geometry::MinJerk;
using pivot_geometry::StepType;
using robot_model::ConfigVector;
using robot_model::kNumJoints;

namespace {

double Yaw(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

// Mid-feet heading of two footholds: the mean direction of the soles' x axes.
double StanceHeading(const Eigen::Isometry3d& right, const Eigen::Isometry3d& left) {
  const Eigen::Vector3d f = right.linear().col(0) + left.linear().col(0);
  return std::atan2(f.y(), f.x());
}

}  // namespace

bool ControllerOptions::IsValid(std::string* why) const {
  std::ostringstream err;
  std::string sub;
  if (!impedance.IsValid(&sub)) err << sub;
  if (!balance.IsValid(&sub)) err << sub;
  if (!ik.IsValid(&sub)) err << sub;
  if (!stepper.IsValid(&sub)) err << sub;
  if (!(std::isfinite(dt) && dt > 0.0)) err << "ControllerOptions.dt must be > 0; ";
  const double eps = 1e-12;
  if (std::abs(impedance.dt - dt) > eps || std::abs(balance.dt - dt) > eps ||
      std::abs(ik.dt - dt) > eps || std::abs(stepper.dt - dt) > eps)
    err << "ControllerOptions: impedance/balance/ik/stepper dt must equal dt; ";
  if (!(gravity > 0.0 && std::isfinite(gravity))) err << "ControllerOptions.gravity must be > 0; ";
  if (!(std::isfinite(grasp_height) && grasp_height > 0.0)) err << "ControllerOptions.grasp_height must be > 0; ";
  auto pos = [&](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0.0)) err << "ControllerOptions." << name << " must be > 0; ";
  };
  pos(approach_duration, "approach_duration");
  pos(approach_gap, "approach_gap");
  if (std::isinf(head_pitch)) err << "ControllerOptions.head_pitch must be finite or NaN (keep); ";
  pos(grasp_force_tolerance, "grasp_force_tolerance");
  pos(grasp_timeout, "grasp_timeout");
  pos(grasp_trim_delay, "grasp_trim_delay");
  pos(force_loss_time, "force_loss_time");
  pos(balance_fault_time, "balance_fault_time");
  pos(release_duration, "release_duration");
  pos(rest_load_fraction, "rest_load_fraction");
  pos(rest_load_time_constant, "rest_load_time_constant");
  pos(rest_settle_time, "rest_settle_time");
  pos(max_rest_wait, "max_rest_wait");
  pos(step_trigger_distance, "step_trigger_distance");
  if (!(follow_distance > 0.0 && follow_distance <= 1.0))
    err << "ControllerOptions.follow_distance must be in (0, 1] m (is " << follow_distance << "); ";
  if (!(std::isfinite(step_pair_pause) && step_pair_pause >= 0.0))
    err << "ControllerOptions.step_pair_pause must be >= 0 s (is " << step_pair_pause << "); ";
  if (!(max_plan_step_lateral > 0.0 && max_plan_step_lateral <= stepper.max_step_length))
    err << "ControllerOptions.max_plan_step_lateral must be in (0, stepper.max_step_length] m (is "
        << max_plan_step_lateral << "); ";
  if (!(std::isfinite(min_box_clearance) && min_box_clearance >= 0.0 &&
        min_box_clearance < follow_distance))
    err << "ControllerOptions.min_box_clearance must be in [0, follow_distance) m (is "
        << min_box_clearance << "); ";
  if (!(step_trigger_yaw > 0.0 && step_trigger_yaw < M_PI))
    err << "ControllerOptions.step_trigger_yaw must be in (0, pi) rad (is " << step_trigger_yaw << "); ";
  if (!(std::isfinite(grasp_settle_time) && grasp_settle_time >= 0.0))
    err << "ControllerOptions.grasp_settle_time must be >= 0; ";
  if (!(std::isfinite(box_mass) && box_mass >= 0.0)) err << "ControllerOptions.box_mass must be >= 0; ";
  if (!(std::isfinite(vertical_load_gain) && vertical_load_gain >= 0.0))
    err << "ControllerOptions.vertical_load_gain must be >= 0; ";
  pos(max_vertical_offset, "max_vertical_offset");
  if (!(std::isfinite(left_trim_gain) && left_trim_gain >= 0.0))
    err << "ControllerOptions.left_trim_gain must be >= 0; ";
  pos(max_left_trim, "max_left_trim");
  pos(estimate_max_residual_rms, "estimate_max_residual_rms");
  pos(estimate_max_mass_ratio, "estimate_max_mass_ratio");
  pos(estimate_max_grasp_shift, "estimate_max_grasp_shift");
  pos(estimate_max_grasp_rotation, "estimate_max_grasp_rotation");
  pos(estimate_mass_rate, "estimate_mass_rate");
  pos(grasp_relaxed_after, "grasp_relaxed_after");
  pos(max_vertical_rate, "max_vertical_rate");
  if (!(std::isfinite(vertical_load_share) && vertical_load_share >= 0.0 && vertical_load_share <= 1.0))
    err << "ControllerOptions.vertical_load_share must be in [0, 1]; ";
  if (!(std::isfinite(balance_feedforward_lead) && balance_feedforward_lead >= 0.0))
    err << "ControllerOptions.balance_feedforward_lead must be >= 0; ";
  if (!(std::isfinite(load_error_fault) && load_error_fault >= 0.0))
    err << "ControllerOptions.load_error_fault must be >= 0 (0 = off); ";
  if (!(std::isfinite(load_error_fault_time) && load_error_fault_time > 0.0))
    err << "ControllerOptions.load_error_fault_time must be > 0; ";
  if (!(std::isfinite(touchdown_load_fraction) && touchdown_load_fraction >= 0.0 &&
        touchdown_load_fraction < 1.0))
    err << "ControllerOptions.touchdown_load_fraction must be in [0, 1) (0 = off); ";
  if (!(std::isfinite(touchdown_fault_time) && touchdown_fault_time > 0.0))
    err << "ControllerOptions.touchdown_fault_time must be > 0; ";
  if (!(std::isfinite(step_waist_orientation_scale) && step_waist_orientation_scale >= 0.0))
    err << "ControllerOptions.step_waist_orientation_scale must be finite and >= 0; ";
  if (!(std::isfinite(load_ramp_duration) && load_ramp_duration >= 0.0))
    err << "ControllerOptions.load_ramp_duration must be >= 0 (0 = off); ";
  if (!(std::isfinite(left_press_depth) && std::abs(left_press_depth) < 0.05))
    err << "ControllerOptions.left_press_depth must be within +-0.05 m; ";
  if (!(std::isfinite(max_input_gap) && max_input_gap >= 0.0))
    err << "ControllerOptions.max_input_gap must be >= 0; ";
  if (!(std::isfinite(min_manipulation_force) && min_manipulation_force >= 0.0))
    err << "ControllerOptions.min_manipulation_force must be >= 0; ";
  if (why != nullptr) *why = err.str();
  return err.str().empty();
}

namespace {
const ControllerOptions& Checked(const ControllerOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  return o;
}
}  // namespace

PivotController::PivotController(const robot_model::Model& model, const ControllerOptions& options)
    : model_(model),
      options_(Checked(options)),
      ik_(model, options.ik),
      impedance_(options.impedance),
      balance_(options.balance),
      stepper_(options.stepper),
      meas_(model),
      odom_(model),
      q_meas_(ConfigVector::Zero()),
      f_rwrist_(model.FrameIndex("r_wrist_ft")),
      f_lwrist_(model.FrameIndex("l_wrist_ft")) {
  // Pad orientation in the box frame: the paper's grasp, as the estimator assumes it too.
  hand_r_box_ = pivot_geometry::GraspPadRotation(true);
  hand_l_box_ = pivot_geometry::GraspPadRotation(false);
  hand_box_used_[0] = hand_r_box_;
  hand_box_used_[1] = hand_l_box_;
  mass_used_ = options_.box_mass;
  approach_r0_ = approach_l0_ = release_r0_ = release_l0_ = Eigen::Isometry3d::Identity();
  // Preallocated support polygon state.
  support_.Clear();
  robot_model::ForwardKinematics(model, robot_model::StandingConfiguration(model, robot_model::Model::HalfSitting()), &odom_);
  stance_right_ = odom_.frame_pose[model.FrameIndex("r_sole")];
  stance_left_ = odom_.frame_pose[model.FrameIndex("l_sole")];
}

Eigen::Isometry3d PivotController::EstimateBasePose(const robot_model::JointVector& q_joints,
                                                    const Eigen::Quaterniond& imu_orientation) {
  ConfigVector q = ConfigVector::Zero();
  const Eigen::Quaterniond r = imu_orientation.normalized();
  q[3] = r.w();
  q[4] = r.x();
  q[5] = r.y();
  q[6] = r.z();
  q.tail<kNumJoints>() = q_joints;
  robot_model::ForwardKinematics(model_, q, &odom_);  // base at the origin
  const Eigen::Isometry3d& fr = initialised_ ? targets_.right_foot : stance_right_;
  const Eigen::Isometry3d& fl = initialised_ ? targets_.left_foot : stance_left_;
  bool use_r = true, use_l = true;
  if (phase_ == Phase::kStep) {
    use_r = stepper_.targets().right_support;
    use_l = stepper_.targets().left_support;
  }
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  int n = 0;
  if (use_r) {
    offset += fr.translation() - odom_.frame_pose[ik_.right_foot_frame()].translation();
    ++n;
  }
  if (use_l) {
    offset += fl.translation() - odom_.frame_pose[ik_.left_foot_frame()].translation();
    ++n;
  }
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.linear() = r.toRotationMatrix();
  base.translation() = n > 0 ? Eigen::Vector3d(offset / n) : Eigen::Vector3d::Zero();
  return base;
}

bool PivotController::LoadPlan(const pivot_geometry::BoxGeometry& box,
                               const pivot_geometry::FloorPose& initial,
                               const std::vector<pivot_geometry::PivotStep>& steps, std::string* why) {
  auto fail = [&](const std::string& w) {
    if (why != nullptr) *why = w;
    return false;
  };
  if (phase_ != Phase::kIdle && phase_ != Phase::kDone && phase_ != Phase::kFault)
    return fail(std::string("LoadPlan: refused while ") + PhaseName(phase_));
  if (options_.grasp_height >= box.dz())
    return fail("LoadPlan: grasp_height is not below the box top");
  for (size_t i = 0; i < steps.size(); ++i) {
    if (steps[i].type != StepType::kStep) continue;
    if (!std::isfinite(steps[i].distance_m) || !std::isfinite(steps[i].lateral_m) ||
        !std::isfinite(steps[i].turn_rad) ||
        std::abs(steps[i].distance_m) > options_.stepper.max_step_length ||
        std::abs(steps[i].lateral_m) > options_.stepper.max_step_length ||
        std::abs(steps[i].turn_rad) > options_.stepper.max_turn)
      return fail("LoadPlan: step " + std::to_string(i) + " is not finite or beyond the stepper's limits");
  }
  pivot_geometry::SequencePrediction pred = PredictSequence(box, initial, steps);
  std::vector<Eigen::Vector3d> step_goal;
  if (!pred.ok) return fail("LoadPlan: " + pred.error);
  {
    // Reach: walk the plan with the robot's mid-feet frame (plan steps and the D rule).
    const Eigen::Isometry3d& fr = initialised_ ? targets_.right_foot : stance_right_;
    const Eigen::Isometry3d& fl = initialised_ ? targets_.left_foot : stance_left_;
    Eigen::Vector2d mid = 0.5 * (fr.translation() + fl.translation()).head<2>();
    double heading = initialised_ ? targets_.heading : StanceHeading(fr, fl);
    const Eigen::Vector3d gr = box.GraspPoint(true, options_.grasp_height);
    const Eigen::Vector3d gl = box.GraspPoint(false, options_.grasp_height);
    const auto& segs = pred.trajectory.segments();
    // The plan's own steps, walked without the follow rule: where its author wants the feet.
    Eigen::Vector3d goal(mid.x(), mid.y(), heading);
    step_goal.resize(segs.size());
    for (size_t i = 0; i < segs.size(); ++i) {
      if (segs[i].step.type == StepType::kStep) {
        goal.head<2>() += Eigen::Rotation2Dd(goal.z()) *
                          Eigen::Vector2d(segs[i].step.distance_m, segs[i].step.lateral_m);
        goal.z() += segs[i].step.turn_rad;
      }
      step_goal[i] = goal;
    }
    for (size_t i = 0; i < segs.size(); ++i) {
      const pivot_geometry::Segment& sg = segs[i];
      if (sg.step.type == StepType::kStep) {
        const Eigen::Vector3d st = PlanStepTo(step_goal[i], box, sg.start_pose.Floor(), mid, heading);
        mid += Eigen::Rotation2Dd(heading) * st.head<2>();
        heading += st.z();
        continue;
      }
      const int n = std::max(2, static_cast<int>(std::ceil((sg.t_end - sg.t_start) / 0.05)));
      const Eigen::Rotation2Dd inv(-heading);
      for (int k = 0; k <= n; ++k) {
        const BoxPose3 b = pivot_geometry::BoxPoseAt(sg, (sg.t_end - sg.t_start) * k / n);
        for (const Eigen::Vector3d* g : {&gr, &gl}) {
          const Eigen::Vector3d p = b * *g;
          const Eigen::Vector2d local = inv * (p.head<2>() - mid);
          if (local.x() < options_.reach_forward_min || local.x() > options_.reach_forward_max ||
              std::abs(local.y()) > options_.reach_lateral_max || p.z() < options_.reach_height_min ||
              p.z() > options_.reach_height_max) {
            std::ostringstream msg;
            msg << "LoadPlan: step " << sg.index << " (" << pivot_geometry::StepTypeName(sg.step.type)
                << ") takes a hand to (" << local.x() << ", " << local.y() << ", " << p.z()
                << ") m in the robot's mid-feet frame, beyond the arms' reach (ControllerOptions."
                   "reach_*)";
            return fail(msg.str());
          }
        }
      }
      const bool next_is_step = i + 1 < segs.size() && segs[i + 1].step.type == StepType::kStep;
      Eigen::Vector3d st;
      if (options_.auto_step && !sg.end.inclined && !next_is_step &&
          FollowStep(sg.end_pose.Floor(), mid, heading, &st)) {
        KeepBoxClearance(box, sg.end_pose.Floor(), mid, heading, &st);
        mid += Eigen::Rotation2Dd(heading) * st.head<2>();
        heading += st.z();
      }
    }
  }
  box_ = box;
  trajectory_ = std::move(pred.trajectory);
  step_goal_ = std::move(step_goal);
  grasp_r_box_ = box.GraspPoint(true, options_.grasp_height);
  grasp_l_box_ = box.GraspPoint(false, options_.grasp_height);
  grasp_used_[0] = grasp_r_box_;
  grasp_used_[1] = grasp_l_box_;
  hand_box_used_[0] = hand_r_box_;
  hand_box_used_[1] = hand_l_box_;
  worst_estimate_rms_ = 0.0;
  has_plan_ = true;
  if (why != nullptr) why->clear();
  return true;
}

void PivotController::SetStance(const Eigen::Isometry3d& right_sole,
                                const Eigen::Isometry3d& left_sole, double waist_height_target) {
  stance_right_ = right_sole;
  stance_left_ = left_sole;
  start_waist_height_ = waist_height_target;
}

void PivotController::Stance(Eigen::Isometry3d* right_sole, Eigen::Isometry3d* left_sole) const {
  *right_sole = initialised_ ? targets_.right_foot : stance_right_;
  *left_sole = initialised_ ? targets_.left_foot : stance_left_;
}

void PivotController::Reset() {
  // The robot stays where it stands: re-initialisation starts from the current footholds.
  Stance(&stance_right_, &stance_left_);
  start_waist_height_ = std::nan("");
  initialised_ = false;
  box_measured_valid_ = false;
  phase_ = Phase::kIdle;
  start_requested_ = false;
  message_ = "";
  t_phase_ = seq_t_ = 0.0;
  step_segment_ = auto_step_after_ = -1;
  step_rest_pending_ = false;
  steps_done_ = 0;
  settled_ = force_low_ = balance_bad_ = load_bad_ = touchdown_ = 0.0;
  rest_time_ = rest_wait_ = rest_load_ = 0.0;
  vertical_offset_ = 0.0;
  left_trim_ = 0.0;
  load_feedforward_.setZero();
  load_factor_ = 0.0;
}

bool PivotController::LiftsFromRest(int i) const {
  const auto& segs = trajectory_.segments();
  if (i < 0 || i >= static_cast<int>(segs.size())) return false;
  const pivot_geometry::Segment& s = segs[static_cast<std::size_t>(i)];
  return s.step.type == StepType::kIncline && !s.start.inclined;
}

bool PivotController::LandsToRest(int i) const {
  const auto& segs = trajectory_.segments();
  if (i < 0 || i >= static_cast<int>(segs.size())) return false;
  const pivot_geometry::Segment& s = segs[static_cast<std::size_t>(i)];
  if (s.step.type != StepType::kIncline || s.end.inclined) return false;
  if (i + 1 == static_cast<int>(segs.size())) return true;
  const pivot_geometry::Segment& after = segs[static_cast<std::size_t>(i + 1)];
  return !(after.step.type == StepType::kIncline && !after.start.inclined);
}

namespace {
// Where a landing's hold sits: just before its end, so the clock stays in the landing segment.
constexpr double kLoadHoldLead = 1e-6;  // [s]
// What is left of a plan step's sideways part after a pair is walked as another pair only above
// this [m]: less is within what the follow rule tolerates.
constexpr double kStepRestLateral = 0.01;
}  // namespace

double PivotController::DesiredVerticalLoad(double t) const {
  const auto& segs = trajectory_.segments();
  const int idx = trajectory_.SegmentIndexAt(t);
  if (idx < 0) return 0.0;
  const auto& seg = segs[static_cast<std::size_t>(idx)];
  if (seg.step.type == StepType::kStep) return 0.0;
  const BoxPose3 b = trajectory_.PoseAt(t);
  const Eigen::Vector3d up = b.rotation.col(2);
  const double tilt = std::acos(std::clamp(up.z(), -1.0, 1.0));
  // Standing on the vertex needs the moment balance; resting flat needs nothing. Blend over
  // the first degree of tilt (the floor still carries the box through its edge there), or, with
  // load ramps, take the ramp's share.
  const double on_vertex = options_.load_ramp_duration > 0.0
                               ? load_factor_
                               : std::clamp(tilt / (M_PI / 180.0), 0.0, 1.0);
  if (on_vertex <= 0.0) return 0.0;
  const Eigen::Vector3d com = b * Eigen::Vector3d(0.0, 0.0, 0.5 * box_.dz());
  const Eigen::Vector3d grasp = b * (0.5 * (grasp_r_box_ + grasp_l_box_));
  const Eigen::Vector2d to_com = (com - seg.pivot_world).head<2>();
  const double r_c = to_com.norm();
  if (r_c < 1e-6) return 0.0;
  const double r_g = (grasp - seg.pivot_world).head<2>().dot(to_com / r_c);
  if (r_g < 1e-3) return 0.0;
  const double weight = mass_used_ * options_.gravity;
  return on_vertex * options_.vertical_load_share * std::clamp(weight * r_c / r_g, 0.0, weight);
}

void PivotController::ApplyObjectEstimate(const ObjectEstimateInput& e, double dt) {
  const ControllerOptions& o = options_;
  if (e.valid) {
    worst_estimate_rms_ = std::isfinite(e.residual_rms)
        ? std::max(worst_estimate_rms_, e.residual_rms)
        : std::numeric_limits<double>::infinity();
  }
  const bool fits = o.use_object_estimate && e.valid &&
                    worst_estimate_rms_ <= o.estimate_max_residual_rms;
  estimate_mass_used_ = fits && e.mass_observable && std::isfinite(e.mass) &&
                        std::abs(e.mass / o.box_mass - 1.0) <= o.estimate_max_mass_ratio;
  const double target = estimate_mass_used_ ? e.mass : o.box_mass;
  const double step = o.estimate_mass_rate * dt;
  mass_used_ = std::clamp(target, mass_used_ - step, mass_used_ + step);
  // Both hands or neither: the box pose comes from the pair.
  bool grasp_ok = fits;
  for (int h = 0; h < 2 && grasp_ok; ++h) {
    grasp_ok = e.grasp_observable[h] && e.grasp_position[h].allFinite() &&
               e.grasp_rotation[h].allFinite() &&
               e.grasp_position[h].norm() <= o.estimate_max_grasp_shift &&
               e.grasp_rotation[h].norm() <= o.estimate_max_grasp_rotation;
  }
  estimate_grasp_used_ = grasp_ok;
  const Eigen::Vector3d nominal[2] = {grasp_r_box_, grasp_l_box_};
  const Eigen::Matrix3d hand_box[2] = {hand_r_box_, hand_l_box_};
  for (int h = 0; h < 2; ++h) {
    if (!grasp_ok) {
      grasp_used_[h] = nominal[h];
      hand_box_used_[h] = hand_box[h];
      continue;
    }
    grasp_used_[h] = nominal[h] + e.grasp_position[h];
    const double angle = e.grasp_rotation[h].norm();
    // R_BH = R_BG Exp(rotation), the estimator's convention.
    hand_box_used_[h] = angle > 1e-12
        ? Eigen::Matrix3d(hand_box[h] * Eigen::AngleAxisd(angle, e.grasp_rotation[h] / angle))
        : hand_box[h];
  }
}

void PivotController::TrimLeftPress(double f_left) {
  const ControllerOptions& o = options_;
  left_trim_ = std::clamp(left_trim_ + o.left_trim_gain * (f_left - o.impedance.desired_force) * o.dt,
                          -o.max_left_trim, o.max_left_trim);
}

double PivotController::HoldBox(double measured_load, double f_right, double f_left) {
  const ControllerOptions& o = options_;
  const double desired = DesiredVerticalLoad(seq_t_);
  UpdateVerticalOffset(measured_load, desired);
  TrimLeftPress(f_left);
  BoxGrasps(trajectory_.PoseAt(seq_t_), impedance_.Step(f_right), o.left_press_depth - left_trim_);
  return desired;
}

void PivotController::UpdateVerticalOffset(double measured_load, double desired_load) {
  const ControllerOptions& o = options_;
  const double rate = std::clamp(-o.vertical_load_gain * (measured_load - desired_load),
                                 -o.max_vertical_rate, o.max_vertical_rate);
  vertical_offset_ = std::clamp(vertical_offset_ + rate * o.dt, -o.max_vertical_offset,
                                o.max_vertical_offset);
}

void PivotController::Fault(const char* why, ControllerOutputs* out) {
  phase_ = Phase::kFault;
  message_ = why;
  out->q_command = last_command_;
}

void PivotController::BoxGrasps(const BoxPose3& box, double press_right, double press_left) {
  const Eigen::Vector3d n_r = box.rotation * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d n_l = -n_r;
  const Eigen::Vector3d lift = vertical_offset_ * Eigen::Vector3d::UnitZ();
  targets_.right_hand.translation() = box * grasp_r_box_ + press_right * n_r + lift;
  targets_.right_hand.linear() = box.rotation * hand_r_box_;
  targets_.left_hand.translation() = box * grasp_l_box_ + press_left * n_l + lift;
  targets_.left_hand.linear() = box.rotation * hand_l_box_;
}

void PivotController::UpdateSupport() {
  support_.Clear();
  const StepperOptions& so = options_.stepper;
  const bool stepping = phase_ == Phase::kStep;
  if (!stepping || stepper_.targets().right_support)
    support_.AddFoot(targets_.right_foot, so.sole_length, so.sole_width);
  if (!stepping || stepper_.targets().left_support)
    support_.AddFoot(targets_.left_foot, so.sole_length, so.sole_width);
  support_.Build();
}

bool PivotController::FollowStep(const pivot_geometry::FloorPose& box, const Eigen::Vector2d& mid,
                                 double heading, Eigen::Vector3d* step) const {
  const ControllerOptions& o = options_;
  const double yaw_error = std::remainder(box.yaw - heading, 2.0 * M_PI);
  const Eigen::Vector2d b(box.x, box.y);
  auto offset = [&](double h) {  // wanted mid-feet for heading h, in the robot frame now
    return Eigen::Vector2d(Eigen::Rotation2Dd(-heading) *
                           (b - o.follow_distance * Eigen::Vector2d(std::cos(h), std::sin(h)) - mid));
  };
  // A straight waddle swings the box yaw by +-beta: only a larger error makes the robot step,
  // and a step turns only past half of it, so the waddle gives straight steps.
  const Eigen::Vector2d d0 = offset(heading);
  if (std::abs(yaw_error) <= o.step_trigger_yaw && d0.x() <= o.step_trigger_distance &&
      std::abs(d0.y()) <= o.step_trigger_distance)
    return false;
  const bool turn = std::abs(yaw_error) > 0.5 * o.step_trigger_yaw;
  const Eigen::Vector2d d = turn ? offset(box.yaw) : d0;
  const double l = o.stepper.max_step_length, t = o.stepper.max_turn;
  *step = Eigen::Vector3d(std::clamp(d.x(), -l, l), std::clamp(d.y(), -l, l),
                          turn ? std::clamp(yaw_error, -t, t) : 0.0);
  return true;
}

void PivotController::KeepBoxClearance(const pivot_geometry::BoxGeometry& geometry,
                                       const pivot_geometry::FloorPose& box,
                                       const Eigen::Vector2d& mid, double heading,
                                       Eigen::Vector3d* step) const {
  if (options_.min_box_clearance <= 0.0) return;
  const Eigen::Vector2d ahead(std::cos(heading), std::sin(heading));
  // Half the footprint's extent along the heading (support function of its rectangle).
  const double rel = box.yaw - heading;
  const double half =
      0.5 * (std::abs(std::cos(rel)) * geometry.dx() + std::abs(std::sin(rel)) * geometry.dy());
  const double near_side = (Eigen::Vector2d(box.x, box.y) - mid).dot(ahead) - half;
  const double l = options_.stepper.max_step_length;
  step->x() = std::clamp(std::min(step->x(), near_side - options_.min_box_clearance), -l, l);
}

Eigen::Vector3d PivotController::PlanStepTo(const Eigen::Vector3d& goal,
                                            const pivot_geometry::BoxGeometry& geometry,
                                            const pivot_geometry::FloorPose& box,
                                            const Eigen::Vector2d& mid, double heading) const {
  const Eigen::Vector2d d = Eigen::Rotation2Dd(-heading) * (goal.head<2>() - mid);
  const double l = options_.stepper.max_step_length, t = options_.stepper.max_turn;
  // Only towards the side of the foot that swings first does the first swing widen the stance.
  const bool left_first = options_.stepper.left_foot_first;
  const double w_left = left_first ? options_.max_plan_step_lateral : l;
  const double w_right = left_first ? l : options_.max_plan_step_lateral;
  Eigen::Vector3d step(std::clamp(d.x(), -l, l), std::clamp(d.y(), -w_right, w_left),
                       std::clamp(std::remainder(goal.z() - heading, 2.0 * M_PI), -t, t));
  KeepBoxClearance(geometry, box, mid, heading, &step);
  return step;
}

Eigen::Vector3d PivotController::PlanStepFromHere(int segment) const {
  // The plan's step goal, less what follow steps (or earlier pairs) already walked; kept off the
  // box as the hands measure it (or as planned before they do).
  const pivot_geometry::Segment& seg = trajectory_.segments()[static_cast<std::size_t>(segment)];
  const Eigen::Vector2d mid =
      0.5 * (targets_.right_foot.translation() + targets_.left_foot.translation()).head<2>();
  const pivot_geometry::FloorPose at =
      box_measured_valid_ ? box_measured_.Floor() : seg.start_pose.Floor();
  return PlanStepTo(step_goal_[static_cast<std::size_t>(segment)], box_, at, mid, targets_.heading);
}

bool PivotController::StartStep(double forward, double lateral, double turn) {
  const char* why = "";
  if (!stepper_.Start(targets_.right_foot, targets_.left_foot, forward, lateral, turn, &why)) {
    message_ = why;
    return false;
  }
  phase_ = Phase::kStep;
  load_bad_ = touchdown_ = 0.0;
  t_phase_ = 0.0;
  return true;
}

void PivotController::Update(const ControllerInputs& in, ControllerOutputs* out) {
  const ControllerOptions& o = options_;
  const double dt = o.dt;
  // --- Measured configuration.
  const bool finite = std::isfinite(in.t) && in.q_measured.allFinite() &&
                      in.base_pose.matrix().allFinite() && in.wrench_right.allFinite() &&
                      in.wrench_left.allFinite();
  if (finite) {
    q_meas_.head<3>() = in.base_pose.translation();
    const Eigen::Quaterniond qb(in.base_pose.linear());
    q_meas_[3] = qb.w();
    q_meas_[4] = qb.x();
    q_meas_[5] = qb.y();
    q_meas_[6] = qb.z();
    q_meas_.tail<kNumJoints>() = in.q_measured;
    robot_model::ForwardKinematics(model_, q_meas_, &meas_);
  }
  if (!initialised_) {
    if (!finite) {
      out->phase = phase_ = Phase::kFault;
      out->message = message_ = "non-finite first measurement";
      return;
    }
    ik_.Reset(q_meas_);
    targets_.right_foot = ik_.FramePose(ik_.right_foot_frame());
    targets_.left_foot = ik_.FramePose(ik_.left_foot_frame());
    targets_.right_hand = ik_.FramePose(ik_.right_hand_frame());
    targets_.left_hand = ik_.FramePose(ik_.left_hand_frame());
    targets_.track_right_hand = targets_.track_left_hand = true;
    waist0_ = ik_.FramePose(ik_.waist_frame()).translation();
    waist_height_ = waist0_.z();
    waist_height_from_ = std::isfinite(start_waist_height_) ? start_waist_height_ : waist_height_;
    targets_.waist_height = waist_height_from_;
    targets_.heading = Yaw(ik_.FramePose(ik_.waist_frame()).linear());
    UpdateSupport();
    com_nominal_ = support_.Centroid();
    targets_.com_reference = ik_.com().head<2>();
    balance_.Reset();
    last_command_ = q_meas_.tail<kNumJoints>();
    last_t_ = in.t - dt;
    initialised_ = true;
  }
  if (phase_ == Phase::kFault) {
    out->q_command = last_command_;
  } else if (!finite) {
    Fault("non-finite input (joints, base pose or wrench)", out);
  } else if (o.max_input_gap > 0.0 && (in.t <= last_t_ || in.t - last_t_ > o.max_input_gap)) {
    Fault("state stream: time stamp did not advance or jumped by more than max_input_gap", out);
  }
  if (finite) last_t_ = in.t;
  if (has_plan_) ApplyObjectEstimate(in.object_estimate, dt);

  // --- Forces: world force on the robot at each pad; normal force = -F . pad normal.
  const Eigen::Vector3d F_r = meas_.frame_pose[f_rwrist_].linear() * in.wrench_right.head<3>();
  const Eigen::Vector3d F_l = meas_.frame_pose[f_lwrist_].linear() * in.wrench_left.head<3>();
  const Eigen::Isometry3d& pad_r = meas_.frame_pose[ik_.right_hand_frame()];
  const Eigen::Isometry3d& pad_l = meas_.frame_pose[ik_.left_hand_frame()];
  const double f_r = finite ? -F_r.dot(pad_r.linear().col(2)) : 0.0;
  const double f_l = finite ? -F_l.dot(pad_l.linear().col(2)) : 0.0;
  HandForce hands[2];
  hands[0].position = pad_r.translation();
  hands[0].force = -F_r;
  hands[1].position = pad_l.translation();
  hands[1].force = -F_l;
  const StaticBalanceResult sb =
      ComputeStaticBalancePoint(meas_.com, model_.total_mass(), hands, 2, o.gravity);
  const double vertical_load = finite ? hands[0].force.z() + hands[1].force.z() : 0.0;
  double vertical_load_desired = 0.0;
  // Resting: the plan has the box flat here and the floor, not the hands, carries it. The load
  // is low-passed first: held in compliant pads, a box put down bounces on the floor at ~8 Hz
  // and the (20-sample averaged) load swings from -4 N to the full weight within 0.1 s.
  if (finite) rest_load_ += (vertical_load - rest_load_) * std::min(1.0, dt / o.rest_load_time_constant);
  const bool box_resting =
      finite && has_plan_ && DesiredVerticalLoad(seq_t_) <= 0.0 &&
      std::abs(rest_load_) <= o.rest_load_fraction * mass_used_ * o.gravity;

  if (phase_ != Phase::kFault) {
    t_phase_ += dt;
    bool balance_active = true;
    switch (phase_) {
      case Phase::kIdle:
        if (start_requested_ && has_plan_) {
          start_requested_ = false;
          phase_ = Phase::kApproach;
          t_phase_ = 0.0;
          vertical_offset_ = 0.0;
          left_trim_ = 0.0;
          approach_r0_ = ik_.FramePose(ik_.right_hand_frame());
          approach_l0_ = ik_.FramePose(ik_.left_hand_frame());
          targets_.head_pitch = o.head_pitch;
          message_ = "";
        }
        break;
      case Phase::kApproach: {
        BoxGrasps(trajectory_.PoseAt(0.0), -o.approach_gap, -o.approach_gap);
        const double s = MinJerk(t_phase_ / o.approach_duration);
        targets_.waist_height = waist_height_from_ + s * (waist_height_ - waist_height_from_);
        targets_.right_hand = InterpolatePose(approach_r0_, targets_.right_hand, s);
        targets_.left_hand = InterpolatePose(approach_l0_, targets_.left_hand, s);
        if (t_phase_ >= o.approach_duration - 1e-9) {
          phase_ = Phase::kGrasp;
          t_phase_ = 0.0;
          settled_ = 0.0;
          impedance_.set_desired_force(o.impedance.desired_force);
          impedance_.Reset(-o.approach_gap);
        }
        break;
      }
      case Phase::kGrasp: {
        // The left hand closes the gap in 0.3 s, position-controlled; the right runs eq. (2).
        // Closed but not touching (the face is a few millimetres off where the estimated box
        // pose put it, as for the next plan of a goal): its trim presses on until it touches.
        // Touching: only from grasp_trim_delay on (trimming during the first squeeze transient
        // winds it up), for a box the floor holds while the left presses short of f_xd.
        const double s = MinJerk(t_phase_ / 0.3);
        if (t_phase_ >= 0.3 && (f_l < o.min_manipulation_force || t_phase_ >= o.grasp_trim_delay))
          TrimLeftPress(f_l);
        const double left = (1.0 - s) * -o.approach_gap + s * (o.left_press_depth - left_trim_);
        if (f_r > o.min_manipulation_force && f_l > o.min_manipulation_force)
          UpdateVerticalOffset(vertical_load, 0.0);
        BoxGrasps(trajectory_.PoseAt(0.0), impedance_.Step(f_r), left);
        const double f_xd = o.impedance.desired_force, tol = o.grasp_force_tolerance;
        const bool ok =
            (std::abs(f_r - f_xd) < tol && std::abs(f_l - f_xd) < tol) ||
            (t_phase_ >= o.grasp_relaxed_after && std::abs(0.5 * (f_r + f_l) - f_xd) < tol &&
             std::abs(f_r - f_l) < 2.0 * tol);
        settled_ = ok ? settled_ + dt : 0.0;
        if (settled_ >= o.grasp_settle_time) {
          phase_ = Phase::kManipulate;
          t_phase_ = 0.0;
          seq_t_ = 0.0;
          force_low_ = load_bad_ = touchdown_ = 0.0;
        } else if (t_phase_ > o.grasp_timeout) {
          Fault("grasp: forces did not settle to f_xd within grasp_timeout", out);
        }
        break;
      }
      case Phase::kManipulate: {
        const auto& segs = trajectory_.segments();
        const int prev = trajectory_.SegmentIndexAt(seq_t_);
        double t_next = std::min(seq_t_ + dt, trajectory_.duration());
        const bool ramps = o.load_ramp_duration > 0.0;
        const double ramp_rate = ramps ? dt / o.load_ramp_duration : 0.0;
        // Sets the box down: the load ramps towards 0 with the clock held at `landing`'s end.
        auto set_down = [&](const pivot_geometry::Segment& landing) {
          load_factor_ = std::max(0.0, load_factor_ - ramp_rate);
          t_next = landing.t_end - kLoadHoldLead;
        };
        if (ramps && prev >= 0) {
          // The sequence clock holds at a lift's start while the load ramps up, and at the end
          // of a landing before a step or the end of the plan while it ramps down.
          const pivot_geometry::Segment& p = segs[static_cast<std::size_t>(prev)];
          if (LiftsFromRest(prev) && load_factor_ < 1.0 && seq_t_ <= p.t_start + 1e-9) {
            load_factor_ = std::min(1.0, load_factor_ + ramp_rate);
            t_next = seq_t_;
          } else if (LandsToRest(prev) && load_factor_ > 0.0 && t_next >= p.t_end - kLoadHoldLead) {
            set_down(p);
          }
        }
        const int idx = trajectory_.SegmentIndexAt(t_next);
        bool stepping = false;
        const bool step_rest_due = step_rest_pending_ && step_segment_ == idx;
        const bool at_plan_step = idx >= 0 && segs[idx].step.type == StepType::kStep;
        if (at_plan_step && step_rest_due && t_phase_ < o.step_pair_pause) {
          // Between the pairs of a wide plan step: stand until the sideways sway of the last
          // pair's final CoM shift has settled (started at once, the next pair's first shift
          // added to it and the robot fell off its support foot: goal-lateral, seed 4).
          t_next = segs[idx].t_start;
        } else if (at_plan_step && (step_segment_ != idx || step_rest_due)) {
          if (step_segment_ != idx) step_pairs_ = 0;
          step_segment_ = idx;
          step_rest_pending_ = false;
          t_next = segs[idx].t_start;
          const Eigen::Vector3d st = PlanStepFromHere(idx);
          stepping = StartStep(st.x(), st.y(), st.z());
          if (!stepping) Fault(message_, out);
        } else if (o.auto_step && prev >= 0 && auto_step_after_ != prev &&
                   segs[prev].step.type != StepType::kStep && !segs[prev].end.inclined &&
                   ((idx != prev && segs[idx].step.type != StepType::kStep) ||
                    (idx == prev && t_next >= trajectory_.duration() - 1e-9))) {
          // Paper Fig. 2: after a primitive (also the last one) the robot follows the box
          // (unless the plan's next item is a step).
          const Eigen::Vector2d mid =
              0.5 * (targets_.right_foot.translation() + targets_.left_foot.translation()).head<2>();
          Eigen::Vector3d st;
          if (!FollowStep(segs[prev].end_pose.Floor(), mid, targets_.heading, &st)) {
            auto_step_after_ = prev;
          } else if (ramps && load_factor_ > 0.0) {
            // The hands carried the box through this landing towards the next lift: set it
            // down before stepping.
            set_down(segs[prev]);
          } else {
            auto_step_after_ = prev;
            KeepBoxClearance(box_,
                             box_measured_valid_ ? box_measured_.Floor() : segs[prev].end_pose.Floor(),
                             mid, targets_.heading, &st);
            t_next = segs[prev].t_end;
            stepping = StartStep(st.x(), st.y(), st.z());
            if (!stepping) Fault(message_, out);
          }
        }
        seq_t_ = t_next;
        if (o.balance_feedforward) {
          // With load ramps the look-ahead stays in the segment: the next one may be a step
          // (no load) while the ramp down at this one's end is still to come.
          double t_ahead = seq_t_ + o.balance_feedforward_lead;
          const int cur = trajectory_.SegmentIndexAt(seq_t_);
          if (o.load_ramp_duration > 0.0 && cur >= 0)
            t_ahead = std::min(t_ahead, segs[static_cast<std::size_t>(cur)].t_end - kLoadHoldLead);
          const double ahead = DesiredVerticalLoad(t_ahead);
          const Eigen::Vector2d hand_mid =
              0.5 * (targets_.right_hand.translation() + targets_.left_hand.translation()).head<2>();
          load_feedforward_ = -ahead * (hand_mid - com_nominal_) / (model_.total_mass() * o.gravity);
        }
        vertical_load_desired = HoldBox(vertical_load, f_r, f_l);
        if (phase_ == Phase::kFault) break;
        force_low_ = (f_r < o.min_manipulation_force || f_l < o.min_manipulation_force)
                         ? force_low_ + dt : 0.0;
        if (force_low_ > o.force_loss_time) {
          Fault("manipulation: contact force lost (below min_manipulation_force)", out);
          break;
        }
        load_bad_ = o.load_error_fault > 0.0 &&
                            std::abs(vertical_load - vertical_load_desired) >
                                o.load_error_fault * mass_used_ * o.gravity
                        ? load_bad_ + dt
                        : 0.0;
        if (load_bad_ > o.load_error_fault_time) {
          // At most 95 characters: ControlStatus.message is a string<96>.
          Fault("manipulation: the hands' vertical load is far off the plan's (box caught or out of "
                "the grasp)",
                out);
          break;
        }
        const int now = trajectory_.SegmentIndexAt(seq_t_);
        touchdown_ = o.touchdown_load_fraction > 0.0 && now >= 0 &&
                             segs[static_cast<std::size_t>(now)].step.type == StepType::kRotate &&
                             vertical_load_desired > 0.0 &&
                             vertical_load < o.touchdown_load_fraction * vertical_load_desired
                         ? touchdown_ + dt
                         : 0.0;
        if (touchdown_ > o.touchdown_fault_time) {
          Fault("manipulation: the box touched the floor mid-rotation (the hands' lift fell away)",
                out);
          break;
        }
        if (!stepping && seq_t_ >= trajectory_.duration() - 1e-9) {
          rest_wait_ += dt;
          rest_time_ = box_resting ? rest_time_ + dt : 0.0;
          if (rest_time_ >= o.rest_settle_time || rest_wait_ >= o.max_rest_wait) {
            if (rest_time_ < o.rest_settle_time)
              message_ = "released with the box not resting (hands still carry its weight)";
            phase_ = Phase::kRelease;
            t_phase_ = 0.0;
            release_r0_ = targets_.right_hand;
            release_l0_ = targets_.left_hand;
          }
        }
        break;
      }
      case Phase::kStep: {
        balance_active = false;
        const StepperTargets& st = stepper_.Update(ik_.com());
        targets_.right_foot = st.right_foot;
        targets_.left_foot = st.left_foot;
        targets_.heading = st.heading;
        vertical_load_desired = HoldBox(vertical_load, f_r, f_l);
        if (st.phase == StepPhase::kFailed) {
          Fault("step: CoM did not reach the support foot (liftoff refused)", out);
          break;
        }
        if (st.phase == StepPhase::kDone) {
          const auto& segs = trajectory_.segments();
          ++step_pairs_;
          // A plan step wider than max_plan_step_lateral: another pair walks what is left of
          // its sideways part (a few pairs at most: the stepper bounds what each one walks).
          step_rest_pending_ = false;
          if (step_segment_ >= 0 && segs[step_segment_].step.type == StepType::kStep &&
              seq_t_ <= segs[step_segment_].t_start + 1e-9 && step_pairs_ < 4) {
            const Eigen::Vector3d rest = PlanStepFromHere(step_segment_);
            // The next pair starts from a standing robot (see the step segment's start).
            step_rest_pending_ = std::abs(rest.y()) > kStepRestLateral;
          }
          if (!step_rest_pending_) {
            ++steps_done_;  // per step item (or follow step), not per pair
            if (step_segment_ >= 0 && segs[step_segment_].step.type == StepType::kStep &&
                seq_t_ <= segs[step_segment_].t_start + 1e-9) {
              seq_t_ = segs[step_segment_].t_end;
            }
          }
          phase_ = Phase::kManipulate;
          t_phase_ = 0.0;
          UpdateSupport();
          com_nominal_ = support_.Centroid();
        }
        break;
      }
      case Phase::kRelease: {
        const double s = MinJerk(t_phase_ / o.release_duration);
        const Eigen::Vector3d n_r = release_r0_.linear().col(2);  // pad normals (press direction)
        const Eigen::Vector3d n_l = release_l0_.linear().col(2);
        targets_.right_hand = release_r0_;
        targets_.left_hand = release_l0_;
        const double back_r = s * (o.approach_gap + std::max(0.0, impedance_.position()));
        const double back_l = s * (o.approach_gap + std::max(0.0, o.left_press_depth - left_trim_));
        targets_.right_hand.translation() -= back_r * n_r;
        targets_.left_hand.translation() -= back_l * n_l;
        if (t_phase_ >= o.release_duration - 1e-9) {
          phase_ = Phase::kDone;
          message_ = "sequence done";
        }
        break;
      }
      default:
        break;
    }

    // --- Support polygon, balance (p_s of eqs. (5)-(6) to the support centre), CoM reference.
    UpdateSupport();
    if (phase_ == Phase::kStep) {
      targets_.com_reference = stepper_.targets().com_reference + balance_.offset();
    } else {
      if (balance_active && sb.valid && phase_ != Phase::kFault) {
        const StaticBalanceResult sr =
            o.balance_lateral_on_reference_com
                ? ComputeStaticBalancePoint(ik_.com(), model_.total_mass(), hands, 2, o.gravity)
                : StaticBalanceResult();
        if (sr.valid) {
          balance_.Update(Eigen::Vector2d(sb.p_s.x(), sr.p_s.y()), com_nominal_);
        } else {
          balance_.Update(sb.p_s, com_nominal_);
        }
      }
      if (phase_ != Phase::kManipulate) load_feedforward_.setZero();
      targets_.com_reference = com_nominal_ + balance_.offset() + load_feedforward_;
    }
    const double margin = sb.valid ? support_.Margin(sb.p_s) : -1.0;
    balance_bad_ = margin < 0.0 ? balance_bad_ + dt : 0.0;
    if (phase_ != Phase::kFault && balance_bad_ > o.balance_fault_time)
      Fault("balance: static balancing point outside the support polygon", out);

    if (phase_ != Phase::kFault) {
      targets_.waist_orientation_scale =
          phase_ == Phase::kStep ? o.step_waist_orientation_scale : 1.0;
      const WholeBodyIkSummary s = ik_.Step(targets_);
      if (!s.ok) {
        Fault("whole-body IK: non-finite targets or solve", out);
      } else {
        last_command_ = ik_.q().tail<kNumJoints>();
        out->ik_hand_error = std::max(s.right_hand_position_error, s.left_hand_position_error);
      }
    }
  }

  // --- The box through the hands, while both pads hold it (see ControllerOutputs).
  if (finite && (phase_ == Phase::kManipulate || phase_ == Phase::kStep)) {
    // Up axis from the pads' orientation (x along the box's vertical edges), heading from the
    // line between them. (The plan's tilt instead gave 1-4 cm larger errors in Bullet: the
    // box does not sit in the hands exactly as planned, and the pads see how it does.)
    // While the box rests flat on the floor it is level whatever the pads say: a tilt the pads
    // show then is the box turned in the grasp (about the line between the pads), and levelling
    // puts the box origin back under the grasp instead of up to 4 cm away (0.62 m x 4 deg).
    // The box's up axis in each pad frame is R_BH^T e_z (the pad x axis at the nominal grasp),
    // and the grasp points are the estimated ones once the estimator determines them.
    const Eigen::Vector3d z =
        box_resting ? Eigen::Vector3d::UnitZ().eval()
                    : (pad_r.linear() * hand_box_used_[0].row(2).transpose() +
                       pad_l.linear() * hand_box_used_[1].row(2).transpose()).normalized();
    const Eigen::Vector3d d = pad_l.translation() - pad_r.translation();
    const Eigen::Vector3d y = (d - d.dot(z) * z).normalized();
    box_measured_.rotation.col(0) = y.cross(z);
    box_measured_.rotation.col(1) = y;
    box_measured_.rotation.col(2) = z;
    box_measured_.translation = 0.5 * (pad_r.translation() + pad_l.translation()) -
                                box_measured_.rotation * (0.5 * (grasp_used_[0] + grasp_used_[1]));
    box_measured_valid_ = box_measured_.rotation.allFinite() && box_measured_.translation.allFinite();
  }
  out->box_measured_valid = box_measured_valid_;
  out->box_measured = box_measured_;
  out->estimate_mass_used = estimate_mass_used_;
  out->estimate_grasp_used = estimate_grasp_used_;
  out->box_mass_used = mass_used_;

  // --- Status.
  out->q_command = last_command_;
  out->phase = phase_;
  out->message = message_;
  out->segment_index = phase_ == Phase::kIdle || phase_ == Phase::kApproach || phase_ == Phase::kGrasp
                           ? -1 : trajectory_.SegmentIndexAt(seq_t_);
  out->sequence_time = seq_t_;
  out->steps_done = steps_done_;
  out->step_phase = stepper_.phase();
  out->right_force = f_r;
  out->vertical_load = vertical_load;
  out->vertical_load_desired = vertical_load_desired;
  out->vertical_offset = vertical_offset_;
  out->left_force = f_l;
  out->impedance_position = impedance_.position();
  out->p_s = sb.p_s;
  out->p_s_desired = com_nominal_;
  out->balance_margin = sb.valid ? support_.Margin(sb.p_s) : -1.0;
  out->com = meas_.com;
  out->com_margin = support_.Margin(meas_.com.head<2>());
  out->com_reference = targets_.com_reference;
  out->waist_offset = balance_.offset();
  out->waist_shift = ik_.FramePose(ik_.waist_frame()).translation() - waist0_;
  out->right_hand_target = targets_.right_hand.translation();
  out->left_hand_target = targets_.left_hand.translation();
  out->right_hand_error = (pad_r.translation() - targets_.right_hand.translation()).norm();
  out->left_hand_error = (pad_l.translation() - targets_.left_hand.translation()).norm();
  out->right_hand_rotation_error =
      robot_model::RotationError(targets_.right_hand.linear(), pad_r.linear()).norm();
  out->left_hand_rotation_error =
      robot_model::RotationError(targets_.left_hand.linear(), pad_l.linear()).norm();
  out->box_planned = has_plan_ ? trajectory_.PoseAt(seq_t_) : BoxPose3();
  out->box_estimate_error =
      in.box_estimate_valid && in.box_estimate.matrix().allFinite()
          ? (in.box_estimate.translation() - out->box_planned.translation).norm() : 0.0;
}

}  // namespace pivot::control
