#pragma once
// Robot state + controller status of one 5 ms step -> one estimation::Sample.
//
// Plain C++ (no DDS types): the pivot_estimator process copies the IDL messages
// (pivot::robot::RobotState, pivot::control::ControlStatus) into StateInput / StatusInput.
//
// What the adapter does, per step k (state k and status k of the same `step`):
//  * q = [status.base_position, status.base_orientation (w, x, y, z), state.q (HRP-2 order)],
//    forward kinematics of the shared robot model; the hand contact poses are the world poses
//    of the frames `r_hand_contact` / `l_hand_contact`.
//  * Wrist wrenches: the sensor reports the force f_s and torque t_s (about the sensor origin)
//    that the hand's environment exerts ON THE ROBOT, in the sensor frame `r_wrist_ft` /
//    `l_wrist_ft`, the distal hand mass already compensated. The estimator wants the wrench the
//    hand exerts ON THE BOX, in the world, with the torque about the contact point p_c:
//        f   = -R_WS f_s
//        tau = -R_WS t_s + (p_s - p_c) x f
//  * Phase: see MapPhase.
// Non-finite inputs are passed through (they give non-finite measurements, which
// estimation::Estimator::AddSample rejects with a reason); the adapter never throws per sample.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pivot/estimation/model.h"
#include "pivot/estimation/sample.h"
#include "pivot/robot_model/kinematics.h"

namespace pivot::pivot_estimator {

// The fields of pivot::robot::RobotState the estimator uses.
struct StateInput {
  std::uint64_t step = 0;
  double stamp = 0.0;  // mesh clock [s]
  robot_model::JointVector q = robot_model::JointVector::Zero();  // HRP-2 order [rad]
  // Wrist F/T, index 0 right (r_wrist_ft), 1 left (l_wrist_ft): on the robot, sensor axes,
  // torque about the sensor origin [N, N m].
  std::array<Eigen::Vector3d, 2> wrist_force = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> wrist_torque = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

// pivot::control::ControlPhase, same order and values as the IDL enum.
enum class ControllerPhase : int {
  kIdle = 0,
  kApproach = 1,
  kGrasp = 2,
  kManipulate = 3,
  kStep = 4,
  kRelease = 5,
  kDone = 6,
  kFault = 7,
};

// The fields of pivot::control::ControlStatus the estimator uses.
struct StatusInput {
  std::uint64_t step = 0;  // the RobotState step this status answers
  double stamp = 0.0;
  ControllerPhase phase = ControllerPhase::kIdle;
  std::string plan_id;     // plan being run, empty before the first
  // pivot_geometry::Vertex index of the vertex the box pivots on (0 near_right, 1 near_left,
  // 2 far_right, 3 far_left), -1 when resting.
  int vertex = -1;
  int contact_state = 0;   // 0 resting, 1 inclining / inclined, 2 rotating
  double normal_force_right = 0.0;  // averaged squeeze components [N]
  double normal_force_left = 0.0;
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();  // waist, world [m]
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();
};

struct AdapterOptions {
  // In PHASE_GRASP a sample counts only once both averaged normal forces exceed this (the
  // impedance grasp is still closing before). Default 10 N.
  double min_grasp_force_n = 10.0;
  bool IsValid(std::string* why) const;
};

// How a step's controller status maps onto the estimator's contact phases.
struct PhaseMapping {
  bool holding = false;  // the hands hold the box: the sample goes to the estimator
  estimation::Phase phase = estimation::Phase::kUnknown;
  std::optional<pivot_geometry::Vertex> vertex;  // set for kInclined / kRotating with a valid vertex
};

// Holding: PHASE_MANIPULATE or PHASE_STEP, or PHASE_GRASP once both normal forces exceed
// options.min_grasp_force_n; never in any other phase. While holding, contact_state 0 ->
// kResting, 1 -> kInclined, 2 -> kRotating, anything else -> kUnknown (used for the grasp
// consistency only). For 1 and 2 the vertex is status.vertex if it is 0..3; otherwise it is
// left empty and the estimator infers the lowest bottom vertex.
PhaseMapping MapPhase(const StatusInput& status, const AdapterOptions& options);

// Orientation of each hand contact frame in the box frame at the nominal grasp (R_BG of
// estimation::EstimationModel::nominal_grasp_rotation): the controller's pad orientation
// (services/control PivotController): pad x along box +z, pad z (outward pad normal) into the
// box, +y_box for the right hand on the -y face and -y_box for the left hand on the +y face.
Eigen::Matrix3d NominalHandRotationInBox(estimation::Hand hand);

// The box of a plan (pivot::control::PivotPlan) as the estimator needs it.
struct PlanInfo {
  std::string plan_id;
  std::array<double, 3> box_size = {0.2, 0.35, 1.2};  // depth x, width y, height z [m]
  double box_mass = 3.0;       // nominal mass [kg], the prior's mean
  double grasp_height = 0.62;  // contact height above the bottom face [m]
};

// EstimationModel of a plan: its box, nominal mass, grasp height, nominal CoM at the geometric
// centre, and NominalHandRotationInBox for both hands. Check it with IsValid.
estimation::EstimationModel ModelForPlan(const PlanInfo& plan);

class SampleAdapter {
 public:
  // `model` must outlive the adapter. Throws std::invalid_argument if the model lacks one of
  // the frames r_hand_contact, l_hand_contact, r_wrist_ft, l_wrist_ft.
  explicit SampleAdapter(const robot_model::Model& model);

  // Fills `out` from a state and status of the same step (not checked here: the joiner pairs
  // them) and the phase mapping. t = state.stamp. Allocation-free.
  void Convert(const StateInput& state, const StatusInput& status, const PhaseMapping& mapping,
               estimation::Sample* out);

  // Forward kinematics of the last Convert (for tests and diagnostics).
  const robot_model::Data& data() const { return data_; }

 private:
  const robot_model::Model& model_;
  robot_model::Data data_;
  robot_model::ConfigVector q_;
  std::array<int, 2> contact_frame_;
  std::array<int, 2> sensor_frame_;
};

}  // namespace pivot::pivot_estimator
