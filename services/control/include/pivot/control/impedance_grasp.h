// Force regulation of the grasp by impedance control on a position-controlled hand (paper §4.1).
//
// Continuous law, eq. (1):   m x_H'' + c x_H' = f_xd - f_x
// Discretised exactly as eq. (2), with sampling period dt:
//   x(t+dt) - x(t) = dt^2/m * ( f_xd - f_x(t) - c * (x(t) - x(t-dt)) / dt ) + x(t) - x(t-dt)
// x_H is the hand position along the grasp normal, positive INTO the object (towards the other
// hand), relative to the nominal contact point on the box face; f_x is the measured normal
// contact force (>= 0 when pressing; use the 20-sample average of ForceAverager). The result is
// added to the geometric hand target: p_target = p_face + x_H * n_press. Only the right hand runs
// this law; the left hand is position-controlled (paper §5), so the pair cannot oscillate
// against each other.
#pragma once

#include <string>

namespace pivot::control {

struct ImpedanceOptions {
  double mass = 10.0;           // m [kg], paper §5. > 0
  double damping = 300.0;       // c [N s/m], paper §5. >= 0
  double desired_force = 25.0;  // f_xd [N], paper §5. finite
  double dt = 0.005;            // sampling period [s] (200 Hz). > 0
  // Bounds on x_H [m] (anti-windup: when a bound is hit the velocity state is zeroed there).
  // Defaults: at most 10 cm back from the face, at most 5 cm into it (a pad compresses ~1 cm).
  double min_position = -0.10;
  double max_position = 0.05;
  bool IsValid(std::string* why) const;
};

class ImpedanceGrasp {
 public:
  // Throws std::invalid_argument with the reason when options are invalid.
  explicit ImpedanceGrasp(const ImpedanceOptions& options = ImpedanceOptions());

  // Restarts at rest at x_H = x0 (clamped to the bounds): x(t) = x(t - dt) = x0.
  void Reset(double x0);
  // One sample of eq. (2) with the measured normal force; returns the new x_H. A non-finite
  // force leaves the state unchanged (holds position) and returns the current x_H.
  double Step(double measured_force);

  // Changes f_xd from the next Step on (release ramps it down).
  void set_desired_force(double f) { desired_force_ = f; }
  double desired_force() const { return desired_force_; }
  double position() const { return x_; }
  double velocity() const { return (x_ - x_prev_) / options_.dt; }
  const ImpedanceOptions& options() const { return options_; }

 private:
  ImpedanceOptions options_;
  double desired_force_ = 25.0;
  double x_ = 0.0;       // x(t)
  double x_prev_ = 0.0;  // x(t - dt)
};

}  // namespace pivot::control
