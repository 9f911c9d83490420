// Shared helpers for the robot_model tests.
#pragma once

#include <random>

#include <Eigen/Geometry>

#include "pivot/robot_model/kinematics.h"

namespace pivot::robot_model::testing {

// Random configuration: base anywhere within 1 m, any orientation, joints uniform in limits.
inline ConfigVector RandomConfiguration(const Model& model, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  ConfigVector q;
  q.head<3>() = Eigen::Vector3d(u(*rng), u(*rng), u(*rng) + 0.7);
  Eigen::Quaterniond r(n(*rng), n(*rng), n(*rng), n(*rng));
  r.normalize();
  q[3] = r.w();
  q[4] = r.x();
  q[5] = r.y();
  q[6] = r.z();
  for (int j = 0; j < kNumJoints; ++j) {
    const double t = 0.5 * (u(*rng) + 1.0);
    q[7 + j] = model.lower_limits()[j] + t * (model.upper_limits()[j] - model.lower_limits()[j]);
  }
  return q;
}

inline VelocityVector RandomVelocity(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VelocityVector v;
  for (int i = 0; i < kNv; ++i) v[i] = u(*rng);
  return v;
}

// Rotation vector w with exp(w) = Ra * Rb^T.
inline Eigen::Vector3d RotationDifference(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb) {
  const Eigen::AngleAxisd aa(Ra * Rb.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace pivot::robot_model::testing
