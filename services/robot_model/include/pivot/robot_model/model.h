// Immutable kinematic/inertial model of the HRP-2-like robot, loaded from URDF (urdfdom).
//
// Conventions (helper_briefs/frames.md, shared by every library of the project):
//  - 30 actuated revolute joints in HRP-2 order (kJointNames); all zero = standing straight.
//  - q (37) = [base position (world, 3), base orientation quaternion (w, x, y, z) (4), 30 joints].
//  - v (36) = [base origin linear velocity (world, 3), base angular velocity (world, 3), 30 rates].
//  - The floating base is the URDF root link, which must be `waist`.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pivot::robot_model {

inline constexpr int kNumJoints = 30;
inline constexpr int kNq = 7 + kNumJoints;  // 37
inline constexpr int kNv = 6 + kNumJoints;  // 36

using ConfigVector = Eigen::Matrix<double, kNq, 1>;
using VelocityVector = Eigen::Matrix<double, kNv, 1>;
using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
using Matrix6x36 = Eigen::Matrix<double, 6, kNv>;
using Matrix3x36 = Eigen::Matrix<double, 3, kNv>;

// Joint names in HRP-2 order; index i here is joint i, q[7 + i] and v[6 + i].
extern const std::array<const char*, kNumJoints> kJointNames;

struct JointLimits {
  double lower = 0.0;     // rad
  double upper = 0.0;     // rad
  double velocity = 0.0;  // rad/s
  double effort = 0.0;    // N m
};

// A rigid body: the root (`waist`) or the child link of one actuated joint, with the masses of
// any fixed-joint children merged into it.
struct Body {
  std::string name;
  int parent = -1;              // body index; -1 for the root; parent < own index
  int joint = -1;               // joint index (HRP-2 order) moving this body; -1 for the root
  Eigen::Isometry3d placement;  // joint frame in the parent body frame at q_joint = 0
  Eigen::Vector3d axis;         // unit joint axis in this body's frame
  double mass = 0.0;
  Eigen::Vector3d com;          // centre of mass in the body frame
  Eigen::Matrix3d inertia;      // rotational inertia about the CoM, body axes
};

// A named frame rigidly attached to a body: every URDF link is one (a body's own link has the
// identity placement).
struct Frame {
  std::string name;
  int body = -1;
  Eigen::Isometry3d placement;  // frame in the body frame
};

// A collision solid (visual = collision in this project), placed in its body frame.
struct CollisionShape {
  enum class Type { kBox, kCylinder, kSphere };
  std::string link;  // URDF link it was declared on
  std::string name;  // URDF collision name attribute, may be empty (e.g. "r_hand_pad")
  int body = -1;
  Type type = Type::kBox;
  Eigen::Isometry3d placement;  // shape centre / axes in the body frame (cylinder axis = z)
  Eigen::Vector3d size;         // box: full extents; cylinder: (radius, length, 0); sphere: (r,0,0)
};

class Model {
 public:
  // Parses a URDF file. Throws std::runtime_error naming the file and the problem when the file
  // is missing or malformed, the root is not `waist`, an actuated joint is not one of
  // kJointNames / is missing / is not revolute, or the actuated joints are not declared in the
  // file in HRP-2 order.
  static Model FromUrdf(const std::string& urdf_path);

  const std::string& urdf_path() const { return urdf_path_; }
  const std::vector<Body>& bodies() const { return bodies_; }
  const std::vector<Frame>& frames() const { return frames_; }
  const std::vector<CollisionShape>& collision_shapes() const { return shapes_; }
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  int num_frames() const { return static_cast<int>(frames_.size()); }

  const std::string& joint_name(int joint) const { return joint_names_.at(joint); }
  const std::array<std::string, kNumJoints>& joint_names() const { return joint_names_; }
  const JointLimits& limits(int joint) const { return limits_.at(joint); }
  const JointVector& lower_limits() const { return lower_; }
  const JointVector& upper_limits() const { return upper_; }
  const JointVector& velocity_limits() const { return velocity_; }
  const JointVector& effort_limits() const { return effort_; }
  int joint_body(int joint) const { return joint_body_.at(joint); }

  // Index of a frame (= URDF link name); throws std::out_of_range naming it if unknown.
  int FrameIndex(const std::string& name) const;
  // Same, but -1 when unknown.
  int FindFrame(const std::string& name) const;
  // Joint index (HRP-2 order) of a joint name; throws std::out_of_range if unknown.
  int JointIndex(const std::string& name) const;

  // The HRP-2 half-sitting joint angles (frames.md), HRP-2 order.
  static JointVector HalfSitting();
  double total_mass() const { return total_mass_; }

  // True when `ancestor` is `body` or lies on the path from `body` to the root.
  bool IsAncestor(int ancestor, int body) const {
    return ((support_mask_[body] >> ancestor) & 1ULL) != 0;
  }

 private:
  Model() = default;

  std::string urdf_path_;
  std::vector<Body> bodies_;
  std::vector<Frame> frames_;
  std::vector<CollisionShape> shapes_;
  std::vector<unsigned long long> support_mask_;  // bit b set when body b supports this body
  std::array<std::string, kNumJoints> joint_names_;
  std::array<JointLimits, kNumJoints> limits_;
  std::array<int, kNumJoints> joint_body_{};
  JointVector lower_, upper_, velocity_, effort_;
  double total_mass_ = 0.0;
};

// Convenience for Model::FromUrdf.
Model LoadModel(const std::string& urdf_path);

// Path of the project's robot model: $PIVOT_SOURCE_DIR/sim/models/hrp2.urdf when that variable is
// set, else the source tree this library was configured from.
std::string DefaultUrdfPath();

}  // namespace pivot::robot_model
