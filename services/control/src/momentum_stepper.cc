#include "pivot/control/momentum_stepper.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "pivot/control/pose_interpolation.h"
#include "pivot/pivot_geometry/pivot_motion.h"

namespace pivot::control {

namespace {
double Yaw(const Eigen::Isometry3d& x) {
  const Eigen::Vector3d a = x.linear().col(0);
  return std::atan2(a.y(), a.x());
}
Eigen::Isometry3d Planar(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0.0);
  return t;
}
}  // namespace

const char* StepPhaseName(StepPhase p) {
  switch (p) {
    case StepPhase::kIdle: return "idle";
    case StepPhase::kShiftToFirstSupport: return "shift_to_first_support";
    case StepPhase::kSwingFirst: return "swing_first";
    case StepPhase::kShiftToSecondSupport: return "shift_to_second_support";
    case StepPhase::kSwingSecond: return "swing_second";
    case StepPhase::kShiftToCentre: return "shift_to_centre";
    case StepPhase::kDone: return "done";
    case StepPhase::kFailed: return "failed";
  }
  return "?";
}

bool StepperOptions::IsValid(std::string* why) const {
  std::ostringstream err;
  auto pos = [&](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0.0)) err << "StepperOptions." << name << " must be > 0; ";
  };
  pos(max_step_length, "max_step_length");
  pos(max_turn, "max_turn");
  pos(first_shift_duration, "first_shift_duration");
  pos(swing_duration, "swing_duration");
  pos(middle_shift_duration, "middle_shift_duration");
  pos(final_shift_duration, "final_shift_duration");
  pos(sole_length, "sole_length");
  pos(sole_width, "sole_width");
  pos(dt, "dt");
  if (!(std::isfinite(step_length) && std::abs(step_length) <= max_step_length))
    err << "StepperOptions.step_length must be finite and within max_step_length; ";
  if (!(std::isfinite(swing_height) && swing_height >= 0.0 && swing_height < 0.2))
    err << "StepperOptions.swing_height must be in [0, 0.2); ";
  if (!(std::isfinite(liftoff_margin) && liftoff_margin >= 0.0 && liftoff_margin < 0.5 * sole_width))
    err << "StepperOptions.liftoff_margin must be in [0, sole_width/2); ";
  if (!(std::isfinite(max_liftoff_wait) && max_liftoff_wait >= 0.0))
    err << "StepperOptions.max_liftoff_wait must be >= 0; ";
  if (why != nullptr) *why = err.str();
  return err.str().empty();
}

MomentumStepper::MomentumStepper(const StepperOptions& options) : options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  start_r_ = start_l_ = end_r_ = end_l_ = Eigen::Isometry3d::Identity();
}

double MomentumStepper::nominal_duration() const {
  const StepperOptions& o = options_;
  return o.first_shift_duration + 2.0 * o.swing_duration + o.middle_shift_duration +
         o.final_shift_duration;
}

bool MomentumStepper::Start(const Eigen::Isometry3d& right_sole, const Eigen::Isometry3d& left_sole,
                            double forward, double lateral, double turn, const char** why) {
  auto fail = [&](const char* w) {
    if (why != nullptr) *why = w;
    return false;
  };
  if (!right_sole.matrix().allFinite() || !left_sole.matrix().allFinite())
    return fail("step: non-finite foot pose");
  if (!std::isfinite(forward) || !std::isfinite(lateral) || !std::isfinite(turn))
    return fail("step: non-finite distance or turn");
  if (std::abs(forward) > options_.max_step_length || std::abs(lateral) > options_.max_step_length)
    return fail("step: distance beyond StepperOptions.max_step_length");
  if (std::abs(turn) > options_.max_turn) return fail("step: turn beyond StepperOptions.max_turn");
  start_r_ = right_sole;
  start_l_ = left_sole;
  // Mid-feet frame: mean position, mean heading.
  const double yr = Yaw(right_sole), yl = Yaw(left_sole);
  const double heading = yr + 0.5 * pivot_geometry::WrapAngle(yl - yr);
  const Eigen::Vector3d mid = 0.5 * (right_sole.translation() + left_sole.translation());
  const Eigen::Isometry3d mid0 = Planar(mid.x(), mid.y(), heading);
  const Eigen::Isometry3d mid1 = mid0 * Planar(forward, lateral, turn);
  end_r_ = mid1 * (mid0.inverse() * right_sole);
  end_l_ = mid1 * (mid0.inverse() * left_sole);
  heading_start_ = heading;
  heading_end_ = heading + turn;
  targets_.right_foot = start_r_;
  targets_.left_foot = start_l_;
  targets_.heading = heading;
  targets_.right_support = targets_.left_support = true;
  Enter(StepPhase::kShiftToFirstSupport);
  // The reference starts where the CoM reference was left (mid-feet if unknown).
  com_from_ = mid.head<2>();
  com_to_ = SoleCentre(options_.left_foot_first ? start_r_ : start_l_);
  targets_.com_reference = com_from_;
  if (why != nullptr) *why = "";
  return true;
}

void MomentumStepper::Enter(StepPhase p) {
  phase_ = p;
  t_phase_ = 0.0;
  targets_.phase = p;
}

Eigen::Isometry3d MomentumStepper::SwingPose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                                             double tau) const {
  const double s = pivot_geometry::MinJerk(tau);
  tau = std::clamp(tau, 0.0, 1.0);
  // Bell 64 tau^3 (1 - tau)^3: 1 at mid-swing, zero value, velocity and acceleration at the ends.
  const double bell = 64.0 * std::pow(tau * (1.0 - tau), 3);
  Eigen::Isometry3d x = InterpolatePose(a, b, s);
  x.translation().z() += options_.swing_height * bell;
  return x;
}

const StepperTargets& MomentumStepper::Update(const Eigen::Vector3d& com) {
  const StepperOptions& o = options_;
  if (!active()) return targets_;
  t_phase_ += o.dt;
  const bool lf = o.left_foot_first;
  auto shift = [&](double duration) {
    const double s = pivot_geometry::MinJerk(t_phase_ / duration);
    targets_.com_reference = (1.0 - s) * com_from_ + s * com_to_;
    return t_phase_ >= duration - 1e-9;
  };
  // Support polygon of the feet on the floor now.
  support_.Clear();
  if (targets_.right_support) support_.AddFoot(targets_.right_foot, o.sole_length, o.sole_width);
  if (targets_.left_support) support_.AddFoot(targets_.left_foot, o.sole_length, o.sole_width);
  support_.Build();

  // Liftoff check against the sole that will carry the robot alone.
  auto ready_to_lift = [&](const Eigen::Isometry3d& stance) {
    SupportPolygon single;
    single.Clear();
    single.AddFoot(stance, o.sole_length, o.sole_width);
    single.Build();
    return single.Margin(com.head<2>()) >= o.liftoff_margin;
  };

  switch (phase_) {
    case StepPhase::kShiftToFirstSupport:
    case StepPhase::kShiftToSecondSupport: {
      const bool first = phase_ == StepPhase::kShiftToFirstSupport;
      const double dur = first ? o.first_shift_duration : o.middle_shift_duration;
      if (shift(dur)) {
        // Stance foot of the coming swing.
        const Eigen::Isometry3d& stance =
            first ? (lf ? targets_.right_foot : targets_.left_foot)
                  : (lf ? targets_.left_foot : targets_.right_foot);
        if (ready_to_lift(stance)) {
          Enter(first ? StepPhase::kSwingFirst : StepPhase::kSwingSecond);
          const bool swing_left = first == lf;
          (swing_left ? targets_.left_support : targets_.right_support) = false;
        } else if (t_phase_ > dur + o.max_liftoff_wait) {
          Enter(StepPhase::kFailed);
        }
      }
      break;
    }
    case StepPhase::kSwingFirst:
    case StepPhase::kSwingSecond: {
      const bool first = phase_ == StepPhase::kSwingFirst;
      const bool swing_left = first == lf;
      const double tau = t_phase_ / o.swing_duration;
      if (swing_left) {
        targets_.left_foot = SwingPose(start_l_, end_l_, tau);
      } else {
        targets_.right_foot = SwingPose(start_r_, end_r_, tau);
      }
      // Heading follows the feet: half the turn per swing.
      const double s = pivot_geometry::MinJerk(tau);
      const double base = first ? 0.0 : 0.5;
      targets_.heading = heading_start_ + (base + 0.5 * s) * (heading_end_ - heading_start_);
      if (tau >= 1.0 - 1e-9) {
        if (swing_left) {
          targets_.left_foot = end_l_;
          targets_.left_support = true;
        } else {
          targets_.right_foot = end_r_;
          targets_.right_support = true;
        }
        com_from_ = targets_.com_reference;
        if (first) {
          com_to_ = SoleCentre(swing_left ? end_l_ : end_r_);
          Enter(StepPhase::kShiftToSecondSupport);
        } else {
          com_to_ = 0.5 * (SoleCentre(end_r_) + SoleCentre(end_l_));
          Enter(StepPhase::kShiftToCentre);
        }
      }
      break;
    }
    case StepPhase::kShiftToCentre:
      if (shift(o.final_shift_duration)) {
        targets_.heading = heading_end_;
        Enter(StepPhase::kDone);
      }
      break;
    default:
      break;
  }
  return targets_;
}

}  // namespace pivot::control
