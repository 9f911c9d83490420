#pragma once
// One 5 ms measurement sample for the estimator.
//
// Wrench convention (chosen here, documented in README.md): each hand's wrench is what the hand
// exerts ON THE BOX, expressed in the WORLD frame, with the torque taken about the hand's
// contact point `position`. The adapter converts the wrist F/T reading (sensor frame, force on
// the sensor) to this: rotate by the sensor's world orientation, flip the sign, subtract the
// hand's own weight/inertia beyond the sensor, and shift the torque from the sensor origin to the
// contact point (tau_c = tau_s + (p_s - p_c) x f). Hand poses come from kinematics.

#include <array>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pivot/estimation/model.h"

namespace pivot::estimation {

// Contact state of the box, as the controller knows it (its current primitive).
enum class Phase {
  kResting,   // bottom face flat on the floor (before/after primitives, robot steps)
  kInclined,  // inclining / inclining back about a horizontal axis through vertex nu
  kRotating,  // rotating about the vertical through nu, standing on nu only
  kFree,      // lifted: no floor contact at all
  kUnknown,   // transition / unknown contact: only the rigid-grasp consistency is used
};
const char* PhaseName(Phase p);  // "resting", "inclined", "rotating", "free", "unknown"

struct HandMeasurement {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();            // contact point, world, m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // R_WH (unit within 1e-3)
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // on the box, world, N
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // on the box about `position`, world, N m
};

struct Sample {
  double t = 0.0;                   // seconds (mesh clock); strictly increasing
  Phase phase = Phase::kUnknown;
  // Pivot vertex nu during kInclined / kRotating. Empty: the estimator takes the bottom vertex
  // that is lowest in the current box-pose estimate.
  std::optional<Vertex> vertex;
  std::array<HandMeasurement, 2> hand;  // indexed by Hand
};

}  // namespace pivot::estimation
