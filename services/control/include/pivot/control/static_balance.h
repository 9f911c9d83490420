// Whole-body balancing by the static balancing point (paper §4.3, Harada et al. 2005).
//
// p_s = [x_s, y_s, 0] is the floor point through which gravity and the hand reactions act on the
// robot in quasi-static motion (the ZMP when nothing accelerates). Eqs. (5)-(6):
//   x_s - x_bar = -sum_i ( z_pi f_pi^x - (x_pi - x_s) f_pi^z ) / (M_R g)
//   y_s - y_bar = -sum_i ( z_pi f_pi^y - (y_pi - y_s) f_pi^z ) / (M_R g)
// with f_pi the force the hand i applies TO THE OBJECT (the robot feels -f_pi at p_pi) and
// p_bar = robot CoM. Note the sign of the f^z term: the paper prints "+ (x_pi - x_s) f^z", but
// the moment balance about p_s (r x F with r = p_pi - p_s, F = -f_pi) gives the minus written
// here; with the printed sign pressing down on the box would move p_s towards the box, which is
// backwards. The x_s on the right-hand side is solved for exactly (the equations are linear):
//   x_s = ( M_R g x_bar - sum z_pi f^x + sum x_pi f^z ) / ( M_R g + sum f^z ).
// The test checks this against a direct cross-product moment computation.
//
// The balance controller moves the waist (through the CoM target, which the paper uses as its
// approximation of the waist motion) so that p_s sits at the support polygon centre p_d.
#pragma once

#include <string>

#include <Eigen/Core>

namespace pivot::control {

struct HandForce {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // p_pi, world [m]
  Eigen::Vector3d force = Eigen::Vector3d::Zero();     // f_pi, applied by the hand to the object, world [N]
};

struct StaticBalanceResult {
  Eigen::Vector2d p_s = Eigen::Vector2d::Zero();  // static balancing point (x_s, y_s) [m]
  double normal_load = 0.0;  // vertical floor reaction on the robot, M_R g + sum f^z [N]
  bool valid = false;        // false when the load is <= 0 or an input is not finite
};

// Eqs. (5)-(6) for n hands (n = 2 in the paper). gravity > 0 [m/s^2].
StaticBalanceResult ComputeStaticBalancePoint(const Eigen::Vector3d& com, double robot_mass,
                                              const HandForce* hands, int num_hands,
                                              double gravity = 9.81);

struct BalanceOptions {
  // Integral gain [1/s] of the waist shift: offset' = gain * (p_d - p_s). Since p_s moves ~1:1
  // with the CoM, the loop converges with time constant ~1/gain. Default 4 (0.25 s), slow next
  // to the 100 ms force averaging and fast next to the seconds-long pivot primitives.
  double gain = 4.0;
  double max_offset = 0.08;  // |offset| bound per axis [m]; the paper needs ~0.015 m
  double max_rate = 0.05;    // |offset'| bound per axis [m/s], keeps the waist motion quasi-static
  double dt = 0.005;         // [s]
  bool IsValid(std::string* why) const;
};

// Integral waist-shift controller: returns the horizontal CoM (waist) offset that, added to the
// support centre, is the CoM target of the whole-body IK.
class WaistShiftController {
 public:
  explicit WaistShiftController(const BalanceOptions& options = BalanceOptions());  // throws
  void Reset(const Eigen::Vector2d& offset = Eigen::Vector2d::Zero()) { offset_ = offset; }
  // One control step. Non-finite inputs hold the offset.
  const Eigen::Vector2d& Update(const Eigen::Vector2d& p_s, const Eigen::Vector2d& p_desired);
  const Eigen::Vector2d& offset() const { return offset_; }
  const BalanceOptions& options() const { return options_; }

 private:
  BalanceOptions options_;
  Eigen::Vector2d offset_ = Eigen::Vector2d::Zero();
};

}  // namespace pivot::control
