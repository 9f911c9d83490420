#pragma once
// A physically consistent synthetic pivot run as the estimator's inputs see it, through the
// robot's kinematics (tests only: unit tests and the cross-process publisher).
//
// The box follows a pivot sequence exactly (pivot_geometry: Table 2, then the same with the
// rotations mirrored so the box comes back, alternating per cycle). The robot holds it with
// both hands at known (truth) grasp offsets; each sample's joint angles and waist pose come
// from a whole-body IK (feet fixed on the floor, both hand contact frames at their grasp poses,
// warm-started from the previous sample), so forward kinematics of (base pose, q) gives exactly
// the hand poses. Hand forces: a squeeze along the line between the contacts plus, while
// pivoting, the minimum-norm hand forces that satisfy the box's moment balance about the
// vertex nu (paper eqs. (3)-(4), with the box's own inertial terms); at rest the hands lift
// a little and the floor carries the rest. The wrist sensors then read minus those forces in
// their own frames (torque about the sensor origin), plus seeded Gaussian noise.

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "pivot/pivot_estimator/sample_adapter.h"
#include "pivot/pivot_geometry/pivot_motion.h"
#include "pivot/robot_model/ik.h"

namespace pivot::pivot_estimator::synthetic {

struct RunConfig {
  // The plan the controller would run: paper box, nominal mass deliberately not the truth.
  PlanInfo plan;
  double mass = 3.0;                                   // truth [kg]
  Eigen::Vector3d com = Eigen::Vector3d(0.02, -0.015, 0.6);  // truth, box frame [m]
  std::array<estimation::GraspOffset, 2> grasp;        // truth (set by the constructor)
  pivot_geometry::FloorPose initial{0.33, 0.0, 0.0};
  int cycles = 1;            // pivot cycles (Table 2, mirrored Table 2, ...)
  double grasp_s = 1.0;      // PHASE_GRASP, squeeze ramping up over its first 60 %
  double rest_before_s = 0.5;  // PHASE_MANIPULATE, box resting, before the first primitive
  double rest_between_s = 0.5; // between cycles
  double rest_after_s = 1.0;
  double squeeze_n = 25.0;
  double rest_lift_n = 3.0;  // upward force of each hand while the box rests
  // Include the box's inertial forces in the balance (physically consistent; the default).
  // Off: quasi-static hand forces (the static moment balance about nu).
  bool dynamics = true;
  double force_std_n = 1.0;  // wrist force noise per axis [N]
  double torque_std_nm = 0.02;
  std::uint32_t seed = 1;
  std::uint64_t first_step = 0;
  double dt = 0.005;
  RunConfig();
};

// Table 2 for odd cycles, Table 2 with the rotation angles negated for even ones.
std::vector<pivot_geometry::PivotStep> CycleSteps(int cycles, double rest_between_s);

struct SyntheticSample {
  StateInput state;
  StatusInput status;
  Eigen::Isometry3d box = Eigen::Isometry3d::Identity();  // truth box pose
  std::array<Eigen::Vector3d, 2> force = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  // on the box, world (truth)
  std::array<Eigen::Isometry3d, 2> hand = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};  // FK contact poses
  bool holding = false;
};

class RunSynthesizer {
 public:
  // Throws std::runtime_error if the sequence is invalid or the first grasp is unreachable.
  RunSynthesizer(const robot_model::Model& model, const RunConfig& config);

  int num_samples() const { return num_samples_; }
  int index() const { return index_; }
  // Produces sample index() and advances; false after the last. Throws std::runtime_error if the
  // IK cannot follow the box or the floor would have to pull the box down.
  bool Next(SyntheticSample* out);

  // Step and stamp at which the first primitive starts / the last one ends.
  std::uint64_t pivot_start_step() const;
  std::uint64_t pivot_end_step() const;
  // Step at which cycle c (0-based) ends (its last primitive done).
  std::uint64_t cycle_end_step(int cycle) const;
  const RunConfig& config() const { return config_; }
  const pivot_geometry::BoxTrajectory& trajectory() const { return trajectory_; }

 private:
  const robot_model::Model& model_;
  RunConfig config_;
  estimation::EstimationModel est_model_;
  pivot_geometry::BoxTrajectory trajectory_;
  std::vector<int> cycle_last_segment_;
  int num_samples_ = 0;
  int index_ = 0;
  double seq_start_ = 0.0;  // local time of the first primitive
  robot_model::ConfigVector q_;
  robot_model::IkWorkspace ws_;
  robot_model::IkOptions ik_;
  std::vector<robot_model::IkTarget> targets_;
  int f_contact_[2], f_sensor_[2];
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace pivot::pivot_estimator::synthetic
