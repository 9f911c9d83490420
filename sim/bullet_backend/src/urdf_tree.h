// Internal: the URDF folded into rigid bodies (fixed-joint children merged into their movable
// parent), in plain Eigen. The Bullet multibody is built from this; it also serves the frame
// lookups of the backend.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pivot/sim/robot_backend.h"

namespace pivot {
namespace sim {
namespace internal {

struct Shape {
  enum class Type { kBox, kCylinder, kSphere };
  Type type = Type::kBox;
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();  // in the body frame
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box extents; cylinder (r, len, 0); sphere r
  int link = -1;                                   // UrdfTree::links index it was declared on
  std::string name;
};

struct TreeBody {
  std::string link_name;  // URDF link whose frame is the body frame
  int parent = -1;        // body index; parent < own index; -1 for the base
  int joint = -1;         // HRP-2 joint index (kJointNames); -1 for the base
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();  // joint frame in parent body
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();              // unit, body frame
  double lower = 0, upper = 0, velocity = 0, effort = 0;
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       // body frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   // about com, body axes
  std::vector<Shape> shapes;
};

struct TreeLink {
  std::string name;
  int parent_link = -1;
  int body = -1;
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();  // link frame in its body frame
};

struct UrdfTree {
  std::vector<TreeBody> bodies;  // 0 = floating base
  std::vector<TreeLink> links;   // every URDF link
  std::array<int, kNumJoints> joint_body{};  // body moved by joint j
  double total_mass = 0.0;

  int FindLink(const std::string& name) const;
  // True if link `l` is `ancestor` or below it in the URDF tree.
  bool LinkBelow(int l, int ancestor) const;
  // Body poses for joint angles q with the base body at `base` (Eigen FK, no Bullet).
  void BodyPoses(const Eigen::Isometry3d& base, const std::array<double, kNumJoints>& q,
                 std::vector<Eigen::Isometry3d>* poses) const;
};

// Parses and folds. Returns false with a message naming the file and the problem.
bool LoadUrdfTree(const std::string& path, UrdfTree* tree, std::string* error);

}  // namespace internal
}  // namespace sim
}  // namespace pivot
