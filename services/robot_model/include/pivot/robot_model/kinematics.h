// Per-cycle kinematics and centroidal quantities on a preallocated workspace.
//
// Usage per control cycle:
//   ForwardKinematics(model, q, &data);          // must come first
//   const Eigen::Isometry3d& X = FramePose(model, data, frame);
//   FrameJacobian(model, data, frame, &J);       // 6x36, world axes
//   ComJacobian(model, data, &Jc);               // 3x36
//   CentroidalMomentumMatrix(model, data, &A);   // 6x36
// None of these allocates on the heap (tested with a counting global operator new). They do not
// check q for NaN; the quaternion in q is normalised internally, so q need not be exactly unit.
#pragma once

#include <vector>

#include "pivot/robot_model/model.h"

namespace pivot::robot_model {

// Workspace for one Model; all storage is sized at construction. Results of the last
// ForwardKinematics call are readable here (world frame).
class Data {
 public:
  explicit Data(const Model& model);

  ConfigVector q;                               // configuration of the last ForwardKinematics
  std::vector<Eigen::Isometry3d> body_pose;     // per body
  std::vector<Eigen::Isometry3d> frame_pose;    // per frame
  std::vector<Eigen::Vector3d> body_com;        // per body, world
  std::vector<Eigen::Vector3d> joint_axis;      // per body (moving joint axis), world
  std::vector<double> subtree_mass;             // per body
  std::vector<Eigen::Vector3d> subtree_com;     // per body, world
  std::vector<Eigen::Matrix3d> subtree_inertia; // per body: about the subtree CoM, world axes
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  double mass = 0.0;
};

// Base orientation quaternion of q (normalised).
Eigen::Quaterniond BaseOrientation(const ConfigVector& q);

// q_out = q "plus" v*dt: base position += v_lin*dt, base rotation = exp(omega*dt) * R (omega in
// world axes), joints += qdot*dt. q_out may alias q.
void Integrate(const ConfigVector& q, const VelocityVector& v, double dt, ConfigVector* q_out);

// Configuration with the given joint angles and the base placed so that the mean of the two sole
// frames is at the world origin in x and y, soles at z = 0 and the base upright (identity
// orientation). With Model::HalfSitting() this is the standard starting pose.
ConfigVector StandingConfiguration(const Model& model, const JointVector& joints);

// Rotation vector of R_target R^T (world axes): the angular velocity that closes the error. Its
// norm is the angle between the two orientations. Allocation-free.
Eigen::Vector3d RotationError(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current);

// Computes every body pose, frame pose, body CoM, subtree mass/CoM/inertia and the total CoM.
void ForwardKinematics(const Model& model, const ConfigVector& q, Data* data);

// World pose of a frame after ForwardKinematics.
const Eigen::Isometry3d& FramePose(const Model& model, const Data& data, int frame);

// Jacobian of a frame: rows 0-2 linear velocity of the frame origin, rows 3-5 angular velocity,
// world axes, w.r.t. v. Columns of joints not supporting the frame are zero.
void FrameJacobian(const Model& model, const Data& data, int frame, Matrix6x36* J);

// Whole-body centre of mass (world) after ForwardKinematics.
const Eigen::Vector3d& CenterOfMass(const Model& model, const Data& data);

// d(CoM)/dt = J v.
void ComJacobian(const Model& model, const Data& data, Matrix3x36* J);

// h = A v: rows 0-2 linear momentum, rows 3-5 angular momentum about the CoM, world axes.
void CentroidalMomentumMatrix(const Model& model, const Data& data, Matrix6x36* A);

}  // namespace pivot::robot_model
