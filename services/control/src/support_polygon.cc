#include "pivot/control/support_polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pivot::control {

namespace {
double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
}  // namespace

void SupportPolygon::Clear() {
  num_points_ = 0;
  feet_ = 0;
  n_ = 0;
}

bool SupportPolygon::AddFoot(const Eigen::Isometry3d& sole, double length_x, double width_y) {
  if (feet_ >= 2) return false;
  ++feet_;
  // Heading of the sole x axis projected on the floor.
  const Eigen::Vector3d ax = sole.linear().col(0);
  const double yaw = std::atan2(ax.y(), ax.x());
  const Eigen::Rotation2Dd r(yaw);
  const Eigen::Vector2d c = sole.translation().head<2>();
  const double hx = 0.5 * length_x, hy = 0.5 * width_y;
  const double sx[4] = {hx, -hx, -hx, hx};
  const double sy[4] = {hy, hy, -hy, -hy};
  for (int i = 0; i < 4; ++i) points_[num_points_++] = c + r * Eigen::Vector2d(sx[i], sy[i]);
  return true;
}

void SupportPolygon::Build() {
  // Andrew's monotone chain.
  // Insertion sort by (x, y) on <= 8 points.
  std::array<Eigen::Vector2d, kMaxVertices> p = points_;
  const int m = std::min(num_points_, static_cast<int>(kMaxVertices));
  for (int i = 1; i < m; ++i) {
    const Eigen::Vector2d key = p[i];
    int j = i - 1;
    while (j >= 0 && (p[j].x() > key.x() || (p[j].x() == key.x() && p[j].y() > key.y()))) {
      p[j + 1] = p[j];
      --j;
    }
    p[j + 1] = key;
  }
  std::array<Eigen::Vector2d, 2 * kMaxVertices> h;
  int k = 0;
  for (int i = 0; i < m; ++i) {
    while (k >= 2 && Cross(h[k - 2], h[k - 1], p[i]) <= 0.0) --k;
    h[k++] = p[i];
  }
  for (int i = m - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && Cross(h[k - 2], h[k - 1], p[i]) <= 0.0) --k;
    h[k++] = p[i];
  }
  n_ = std::max(0, k - 1);
  n_ = std::min(n_, kMaxVertices);
  for (int i = 0; i < n_; ++i) hull_[i] = h[i];
  if (n_ > 0) hull_[n_] = hull_[0];
}

double SupportPolygon::Margin(const Eigen::Vector2d& q) const {
  if (n_ < 3) return -std::numeric_limits<double>::infinity();
  double inside = std::numeric_limits<double>::infinity();
  double outside = 0.0;
  for (int i = 0; i < n_; ++i) {
    const Eigen::Vector2d e = hull_[i + 1] - hull_[i];
    const double len = e.norm();
    // Counter-clockwise: inside is to the left of each edge.
    const double d = (e.x() * (q.y() - hull_[i].y()) - e.y() * (q.x() - hull_[i].x())) / len;
    inside = std::min(inside, d);
    outside = std::min(outside, d);
  }
  return inside >= 0.0 ? inside : outside;
}

Eigen::Vector2d SupportPolygon::Centroid() const {
  if (n_ == 0) return Eigen::Vector2d::Zero();
  double area = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i = 0; i < n_; ++i) {
    const double a = hull_[i].x() * hull_[i + 1].y() - hull_[i + 1].x() * hull_[i].y();
    area += a;
    c += a * (hull_[i] + hull_[i + 1]);
  }
  if (std::abs(area) < 1e-15) return hull_[0];
  return c / (3.0 * area);
}

}  // namespace pivot::control
