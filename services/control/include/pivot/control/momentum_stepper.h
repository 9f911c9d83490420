// Stepping with the hands kept on the box by resolved momentum control (paper §4.4, Fig. 12).
//
// A step pair moves the mid-feet frame by (forward, lateral, turn) in the robot's heading frame,
// one foot then the other (paper: 50 mm, CoM first over the right foot, left foot moves, then the
// same for the right foot). Phases:
//   kShiftToFirstSupport  CoM reference p~_g min-jerk to the first support sole centre
//   kSwingFirst           the other foot lifts (swing_height, bell profile), moves, lands (min-jerk)
//   kShiftToSecondSupport p~_g to the landed foot
//   kSwingSecond          the first support foot swings
//   kShiftToCentre        p~_g to the new mid-feet point
//   kDone
// The whole-body IK turns p~_g into the momentum P = k M (p~_g - p_g). A foot lifts only once the
// CoM (of the reference robot) is inside the single-support sole with `liftoff_margin`; if that
// takes longer than `max_liftoff_wait` after the shift the stepper reports a failure instead of
// lifting. Durations are chosen so the cart-table ZMP (p_g - z/g p_g'') of the min-jerk shifts
// stays inside the support: shifting 0.12 m in 1.6 s peaks at ~0.27 m/s^2 (ZMP 1.8 cm behind).
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pivot/control/support_polygon.h"

namespace pivot::control {

struct StepperOptions {
  double step_length = 0.05;     // default forward distance of a step pair [m] (paper §5)
  double max_step_length = 0.12; // |forward|, |lateral| bound per pair [m]
  double max_turn = 0.35;        // |turn| bound per pair [rad]
  double swing_height = 0.025;   // foot clearance at mid-swing [m] (2-3 cm)
  double first_shift_duration = 1.2;   // [s]
  double swing_duration = 0.8;         // [s] per foot
  double middle_shift_duration = 1.6;  // [s] (twice the distance of the first shift)
  double final_shift_duration = 1.2;   // [s]
  double liftoff_margin = 0.02;  // CoM inside the support sole by this much before lifting [m]
  double max_liftoff_wait = 1.0; // [s] beyond the shift duration, then failure
  double sole_length = 0.2172;   // [m] (DESIGN §4)
  double sole_width = 0.138;     // [m]
  bool left_foot_first = true;   // paper: CoM on the right foot, the left foot moves first
  double dt = 0.005;             // [s]
  bool IsValid(std::string* why) const;
};

enum class StepPhase {
  kIdle,
  kShiftToFirstSupport,
  kSwingFirst,
  kShiftToSecondSupport,
  kSwingSecond,
  kShiftToCentre,
  kDone,
  kFailed,
};
const char* StepPhaseName(StepPhase p);

struct StepperTargets {
  Eigen::Vector2d com_reference = Eigen::Vector2d::Zero();  // p~_g
  Eigen::Isometry3d right_foot = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d left_foot = Eigen::Isometry3d::Identity();
  double heading = 0.0;              // mid-feet yaw (interpolated while turning)
  bool right_support = true;         // foot on the floor
  bool left_support = true;
  StepPhase phase = StepPhase::kIdle;
};

class MomentumStepper {
 public:
  explicit MomentumStepper(const StepperOptions& options = StepperOptions());  // throws

  // Plans a step pair from the current sole poses (flat on the floor). Returns false with a
  // reason (static string) for non-finite or too large steps; nothing changes then.
  bool Start(const Eigen::Isometry3d& right_sole, const Eigen::Isometry3d& left_sole,
             double forward, double lateral, double turn, const char** why);
  // One control step given the CoM of the reference robot; returns the targets of this step.
  const StepperTargets& Update(const Eigen::Vector3d& com);

  bool active() const { return phase_ != StepPhase::kIdle && phase_ != StepPhase::kDone &&
                               phase_ != StepPhase::kFailed; }
  StepPhase phase() const { return targets_.phase; }
  const StepperTargets& targets() const { return targets_; }
  // Support polygon of the feet on the floor at the last Update.
  const SupportPolygon& support() const { return support_; }
  // Nominal duration of a pair (without liftoff waits).
  double nominal_duration() const;
  const Eigen::Isometry3d& final_right_foot() const { return end_r_; }
  const Eigen::Isometry3d& final_left_foot() const { return end_l_; }
  const StepperOptions& options() const { return options_; }

 private:
  void Enter(StepPhase p);
  Eigen::Vector2d SoleCentre(const Eigen::Isometry3d& x) const { return x.translation().head<2>(); }
  Eigen::Isometry3d SwingPose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) const;

  StepperOptions options_;
  StepPhase phase_ = StepPhase::kIdle;
  double t_phase_ = 0.0;
  Eigen::Isometry3d start_r_, start_l_, end_r_, end_l_;
  double heading_start_ = 0.0, heading_end_ = 0.0;
  Eigen::Vector2d com_from_ = Eigen::Vector2d::Zero(), com_to_ = Eigen::Vector2d::Zero();
  StepperTargets targets_;
  SupportPolygon support_;
};

}  // namespace pivot::control
