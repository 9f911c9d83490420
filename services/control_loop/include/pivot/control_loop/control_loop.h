// ControlLoop: the robot-I/O side of the 200 Hz pivoting loop, without DDS.
//
// It turns one robot sample (encoders, wrist F/T, IMU) into the PivotController's inputs —
// 20-sample force averages (paper §5), leg-odometry base pose — runs one controller cycle and
// returns the joint targets and a status record. The pivot_control process adapts it to topics;
// the physics closed-loop test and benchmark drive it directly against the Bullet backend, so
// the same code runs in both.
//
//   ControlLoop loop(model, options);          // allocates
//   loop.LoadPlan(box, pose, steps, &why);     // allocates; not concurrently with Step
//   loop.Start();
//   every 5 ms: loop.Step(sample, &targets, &status);   // real-time
//
// Real-time contract of Step(): no heap allocation, no locks, no blocking, no exceptions
// (control_loop_alloc_test counts allocations over a whole physics run). Safety: a sample whose
// step does not follow the previous one, or whose values are not finite, reaches the controller,
// whose deadman and input checks latch the safe hold (kFault).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pivot/control/force_averager.h"
#include "pivot/control/pivot_controller.h"
#include "pivot/pivot_geometry/pivot_motion.h"
#include "pivot/robot_model/model.h"
#include "pivot/sim/robot_backend.h"

namespace pivot::control_loop {

struct ControlLoopOptions {
  control::ControllerOptions controller;  // paper defaults
  control::ForceAveragerOptions force_average;  // 20 samples (paper §5)
  bool IsValid(std::string* why) const;
};

// Contact state of the box in the current primitive (for the estimator and the status topic).
enum class ContactState { kResting = 0, kInclining = 1, kRotating = 2 };

// Everything the status topic carries, as plain C++.
struct LoopStatus {
  std::uint64_t step = 0;
  double stamp = 0.0;
  control::ControllerOutputs out;
  control::Vector6d wrench_right_raw = control::Vector6d::Zero();  // sensor frame, on the robot
  control::Vector6d wrench_left_raw = control::Vector6d::Zero();
  control::Vector6d wrench_right_avg = control::Vector6d::Zero();
  control::Vector6d wrench_left_avg = control::Vector6d::Zero();
  Eigen::Isometry3d base_estimate = Eigen::Isometry3d::Identity();
  // The controller's footholds (PivotController::Stance): where a next plan starts from.
  Eigen::Isometry3d right_sole = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d left_sole = Eigen::Isometry3d::Identity();
  // ... and its waist height target (PivotController::SetStance says why) [m].
  double waist_height_target = std::nan("");
  int segment_count = 0;
  int vertex = -1;  // pivot_geometry::Vertex of the running primitive, -1 when resting
  ContactState contact = ContactState::kResting;
  double step_time_us = 0.0;  // wall time of this Step()
};

class ControlLoop {
 public:
  // Throws std::invalid_argument for invalid options. `model` must outlive the loop.
  ControlLoop(const robot_model::Model& model, const ControlLoopOptions& options);

  bool LoadPlan(const pivot_geometry::BoxGeometry& box, const pivot_geometry::FloorPose& initial,
                const std::vector<pivot_geometry::PivotStep>& steps, std::string* why) {
    return controller_.LoadPlan(box, initial, steps, why);
  }
  void Start() { controller_.Start(); }
  // Back to idle (force averages cleared, reference robot re-initialised).
  void Reset();

  // The object estimate the following Steps run on (ControllerInputs::object_estimate); a
  // value copy, real-time. Until set: none (the plan's nominal values).
  void SetObjectEstimate(const control::ObjectEstimateInput& e) { in_.object_estimate = e; }

  // One cycle. Real-time (see the file comment).
  void Step(const sim::RobotSample& sample, sim::JointTargets* targets, LoopStatus* status);

  const control::PivotController& controller() const { return controller_; }
  control::PivotController& controller() { return controller_; }

 private:
  ControlLoopOptions options_;
  control::PivotController controller_;
  control::ForceAverager avg_right_, avg_left_;
  control::ControllerInputs in_;
};

}  // namespace pivot::control_loop
