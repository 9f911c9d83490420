#pragma once
// Box geometry and poses for pivoting (paper §3, Fig. 3; DESIGN §5).
//
// Conventions (used by every file of this library):
//  * World frame: origin at the robot's initial mid-feet point on the floor, x forward, z up,
//    floor is the plane z = 0.
//  * Box frame: origin at the centre of the box's bottom face, x forward (depth dx),
//    y to the box's left (width dy), z up (height dz). A resting box has its box frame on the
//    floor with only a yaw about z.
//  * Bottom vertices are named as seen by the robot standing behind the box, facing +x:
//    "near" = the -x face (the face towards the robot), "far" = +x,
//    "right" = -y, "left" = +y. So near_right = (-dx/2, -dy/2, 0) in the box frame.
//  * FloorPose {x, y, yaw}: world position of the footprint centre (box frame origin) and the
//    heading of the box x axis; this is the operator API's Pose2D.

#include <array>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pivot::pivot_geometry {

// The four bottom vertices a box can pivot on.
enum class Vertex { kNearRight, kNearLeft, kFarRight, kFarLeft };

// "near_right", "near_left", "far_right", "far_left" (the scenario-file spelling).
const char* VertexName(Vertex v);
// Parses the scenario-file spelling; returns false (and leaves *v alone) on anything else.
bool ParseVertex(std::string_view name, Vertex* v);

// Planar pose of a resting box: footprint centre and heading (world frame; metres, radians).
struct FloorPose {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

// Wraps an angle to (-pi, pi].
double WrapAngle(double a);

// Full 3D pose of the box frame in the world: p_world = rotation * p_box + translation.
struct BoxPose3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& p_box) const {
    return rotation * p_box + translation;
  }
  Eigen::Isometry3d ToIsometry() const;
  // Projection on the floor: x, y of the box frame origin, yaw = heading of the box x axis
  // projected on the floor (exact for a resting box, the usual "yaw" for a tilted one).
  FloorPose Floor() const;
  static BoxPose3 FromFloor(const FloorPose& f);
};

// Immutable box model. Sizes in metres, all strictly positive and finite.
class BoxGeometry {
 public:
  // Throws std::invalid_argument naming the bad dimension.
  BoxGeometry(double dx, double dy, double dz);

  // Checks dimensions without throwing; `why` (may be null) gets the reason.
  static bool Validate(double dx, double dy, double dz, std::string* why);

  double dx() const { return dx_; }  // depth, along box x
  double dy() const { return dy_; }  // width, along box y
  double dz() const { return dz_; }  // height, along box z

  // Bottom vertex in the box frame (z = 0).
  Eigen::Vector3d BottomVertex(Vertex v) const;
  // All 8 corners in the box frame: the 4 bottom vertices in Vertex order, then the 4 top ones
  // in the same order.
  std::array<Eigen::Vector3d, 8> Corners() const;
  // Geometric centre (the CoM of a uniform box) in the box frame.
  Eigen::Vector3d Centre() const { return Eigen::Vector3d(0.0, 0.0, 0.5 * dz_); }
  // Hand contact points of the paper's grasp (§5): on the side faces (right = -y, left = +y),
  // at mid-depth, at `height` above the bottom face. Box frame.
  Eigen::Vector3d GraspPoint(bool right, double height) const;

 private:
  double dx_, dy_, dz_;
};

// Orientation of a hand pad frame (r_hand_contact / l_hand_contact) holding the box by the
// paper's grasp, in the box frame: the pad normal (z) into the box through its side face (right
// pad +y, left pad -y), the pad's x along the box's vertical edges. The controller's grasp
// targets, its arm-reach evaluator and the estimator's nominal grasp all use this one.
Eigen::Matrix3d GraspPadRotation(bool right);

}  // namespace pivot::pivot_geometry
