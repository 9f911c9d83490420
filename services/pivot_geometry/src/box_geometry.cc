#include "pivot/pivot_geometry/box_geometry.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pivot::pivot_geometry {

const char* VertexName(Vertex v) {
  switch (v) {
    case Vertex::kNearRight: return "near_right";
    case Vertex::kNearLeft: return "near_left";
    case Vertex::kFarRight: return "far_right";
    case Vertex::kFarLeft: return "far_left";
  }
  return "unknown";
}

bool ParseVertex(std::string_view name, Vertex* v) {
  static constexpr Vertex kAll[] = {Vertex::kNearRight, Vertex::kNearLeft, Vertex::kFarRight,
                                    Vertex::kFarLeft};
  for (Vertex c : kAll) {
    if (name == VertexName(c)) {
      if (v != nullptr) *v = c;
      return true;
    }
  }
  return false;
}

double WrapAngle(double a) {
  if (!std::isfinite(a)) return a;
  a = std::remainder(a, 2.0 * M_PI);  // in [-pi, pi]
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

Eigen::Isometry3d BoxPose3::ToIsometry() const {
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.linear() = rotation;
  iso.translation() = translation;
  return iso;
}

FloorPose BoxPose3::Floor() const {
  const Eigen::Vector3d ex = rotation.col(0);
  return FloorPose{translation.x(), translation.y(), std::atan2(ex.y(), ex.x())};
}

BoxPose3 BoxPose3::FromFloor(const FloorPose& f) {
  BoxPose3 p;
  p.rotation = Eigen::AngleAxisd(f.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation = Eigen::Vector3d(f.x, f.y, 0.0);
  return p;
}

bool BoxGeometry::Validate(double dx, double dy, double dz, std::string* why) {
  const char* names[] = {"dx (depth)", "dy (width)", "dz (height)"};
  const double values[] = {dx, dy, dz};
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(values[i]) || values[i] <= 0.0) {
      if (why != nullptr) {
        std::ostringstream os;
        os << "box size " << names[i] << " must be finite and > 0, got " << values[i];
        *why = os.str();
      }
      return false;
    }
  }
  return true;
}

BoxGeometry::BoxGeometry(double dx, double dy, double dz) : dx_(dx), dy_(dy), dz_(dz) {
  std::string why;
  if (!Validate(dx, dy, dz, &why)) throw std::invalid_argument(why);
}

Eigen::Vector3d BoxGeometry::BottomVertex(Vertex v) const {
  const double hx = 0.5 * dx_, hy = 0.5 * dy_;
  switch (v) {
    case Vertex::kNearRight: return Eigen::Vector3d(-hx, -hy, 0.0);
    case Vertex::kNearLeft: return Eigen::Vector3d(-hx, hy, 0.0);
    case Vertex::kFarRight: return Eigen::Vector3d(hx, -hy, 0.0);
    case Vertex::kFarLeft: return Eigen::Vector3d(hx, hy, 0.0);
  }
  return Eigen::Vector3d::Zero();
}

std::array<Eigen::Vector3d, 8> BoxGeometry::Corners() const {
  std::array<Eigen::Vector3d, 8> c;
  const Vertex order[] = {Vertex::kNearRight, Vertex::kNearLeft, Vertex::kFarRight,
                          Vertex::kFarLeft};
  for (int i = 0; i < 4; ++i) {
    c[i] = BottomVertex(order[i]);
    c[i + 4] = c[i] + Eigen::Vector3d(0.0, 0.0, dz_);
  }
  return c;
}

Eigen::Vector3d BoxGeometry::GraspPoint(bool right, double height) const {
  return Eigen::Vector3d(0.0, right ? -0.5 * dy_ : 0.5 * dy_, height);
}

Eigen::Matrix3d GraspPadRotation(bool right) {
  Eigen::Matrix3d r;
  if (right) {
    r << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  } else {
    r << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  }
  return r;
}

}  // namespace pivot::pivot_geometry
