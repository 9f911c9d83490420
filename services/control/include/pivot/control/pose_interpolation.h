// A pose the fraction s of the way from a to b: position along the straight line, orientation
// by slerp (s in [0, 1]; the callers shape s, e.g. with pivot_geometry::MinJerk). Used for the
// hands' approach (PivotController, ArmReachEvaluator) and the swing foot (MomentumStepper).
#pragma once

#include <Eigen/Geometry>

namespace pivot::control {

inline Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.translation() = (1.0 - s) * a.translation() + s * b.translation();
  x.linear() = Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  return x;
}

}  // namespace pivot::control
