// Damped-least-squares inverse kinematics on the floating-base model.
//
// Each iteration linearises all targets at the current q and solves
//   min_dv  sum_k w_k |J_k dv - e_k|^2 + damping^2 |dv|^2
// over the free velocity columns (base unless fixed, joints not locked and not pinned at a limit
// in the direction of the step), limits the step, integrates it (Integrate), clamps joints to their
// limits, and repeats until every target is within tolerance. It does not allocate: IkWorkspace
// holds every buffer and the normal equations are 36x36 whatever the number of targets.
#pragma once

#include <bitset>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "pivot/robot_model/kinematics.h"

namespace pivot::robot_model {

struct IkTarget {
  enum class Orientation {
    kNone,  // position only
    kFull,  // frame rotation = `rotation`
    kAxis,  // frame axis `local_axis` (frame coordinates) points along `world_axis`
  };
  int frame = -1;                                       // Model::FrameIndex
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   // world position of the frame origin
  Orientation orientation = Orientation::kNone;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();      // for kFull
  Eigen::Vector3d local_axis = Eigen::Vector3d::UnitZ();       // for kAxis, unit
  Eigen::Vector3d world_axis = Eigen::Vector3d::UnitZ();       // for kAxis, unit
  double position_weight = 1.0;
  double orientation_weight = 1.0;  // rad are weighed against m with this factor

  // Convenience constructors.
  static IkTarget Position(int frame, const Eigen::Vector3d& p);
  static IkTarget Pose(int frame, const Eigen::Isometry3d& pose);
  static IkTarget PositionAxis(int frame, const Eigen::Vector3d& p, const Eigen::Vector3d& local,
                               const Eigen::Vector3d& world);
};

struct IkOptions {
  int max_iterations = 200;
  double damping = 1e-2;               // lambda: H = J^T W J + lambda^2 I (regularises the step;
                                       // does not bias the converged solution)
  double position_tolerance = 1e-5;    // m, per target
  double orientation_tolerance = 1e-5; // rad (kFull) or |axis error| (kAxis), per target
  double max_step = 0.2;               // largest |dv| component per iteration (rad or m)
  bool fixed_base = false;             // base columns locked (base pose of q_inout kept)
  std::bitset<kNumJoints> locked;      // joints kept at their q_inout value
  bool clamp_to_limits = true;         // joints kept inside [lower, upper]

  bool IsValid(std::string* why) const;  // false (and why) for non-positive tolerances etc.
};

struct IkSummary {
  bool converged = false;
  int iterations = 0;
  double max_position_error = 0.0;     // m, over targets, at the returned q
  double max_orientation_error = 0.0;  // rad or axis-error norm, at the returned q
  const char* message = "";            // why it stopped when not converged (static string)
};

class IkWorkspace {
 public:
  explicit IkWorkspace(const Model& model);

  Data data;
  Matrix6x36 J;
  Eigen::Matrix<double, kNv, kNv> H;       // normal matrix of the free problem
  Eigen::Matrix<double, kNv, kNv> H_work;  // H with pinned columns removed
  ConfigVector q_best;
  VelocityVector g;
  VelocityVector dv;
  Eigen::LLT<Eigen::Matrix<double, kNv, kNv>> llt;
};

// Solves from q_inout (the initial guess) and writes the result back, also when not converged
// (then the best iterate found is returned). Targets must name valid frames; invalid input gives
// converged = false and a message, q_inout unchanged.
IkSummary SolveIk(const Model& model, const std::vector<IkTarget>& targets,
                  const IkOptions& options, ConfigVector* q_inout, IkWorkspace* workspace);

// One DLS iteration (exposed for benchmarking and for callers that run IK incrementally, one
// step per control cycle). Returns max(position error, orientation error) over the targets at
// the q before the step. Targets are not validated here (SolveIk does that).
double IkIteration(const Model& model, const std::vector<IkTarget>& targets,
                   const IkOptions& options, ConfigVector* q, IkWorkspace* workspace);

}  // namespace pivot::robot_model
