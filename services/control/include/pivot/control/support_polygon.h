// Convex support polygon of one or two flat feet on the floor (allocation-free, <= 8 vertices).
#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pivot::control {

class SupportPolygon {
 public:
  static constexpr int kMaxVertices = 8;

  // Starts an empty polygon.
  void Clear();
  // Adds the 4 corners of a rectangular sole (centre and yaw of `sole`, size in its own x/y).
  // At most two feet; a third call is ignored (returns false).
  bool AddFoot(const Eigen::Isometry3d& sole, double length_x, double width_y);
  // Convex hull of the corners added (counter-clockwise). Call after the AddFoot calls.
  void Build();

  int size() const { return n_; }
  const Eigen::Vector2d& vertex(int i) const { return hull_[i]; }
  // Signed distance of p to the polygon boundary: > 0 inside (distance to the nearest edge),
  // < 0 outside (minus the largest distance outside an edge line, exact enough near the edge).
  double Margin(const Eigen::Vector2d& p) const;
  bool Contains(const Eigen::Vector2d& p) const { return Margin(p) >= 0.0; }
  // Area centroid (the "centre of the support polygon" of paper §4.3).
  Eigen::Vector2d Centroid() const;

 private:
  std::array<Eigen::Vector2d, kMaxVertices> points_;
  std::array<Eigen::Vector2d, kMaxVertices + 1> hull_;
  int num_points_ = 0;
  int feet_ = 0;
  int n_ = 0;
};

}  // namespace pivot::control
