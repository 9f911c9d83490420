#include "pivot/console/robot_view.h"

#include <stdexcept>

#include <nlohmann/json.hpp>

namespace pivot::console {

namespace rm = pivot::robot_model;
using nlohmann::json;

std::string RobotViewJsonSchema() {
  return R"({"type":"object","properties":{"stamp":{"type":"number"},)"
         R"("links":{"type":"array","items":{"type":"array","items":{"type":"number"},"minItems":6,"maxItems":6}},)"
         R"("feet":{"type":"array","items":{"type":"array","items":{"type":"array","items":{"type":"number"}}}},)"
         R"("com":{"type":"array","items":{"type":"number"}}}})";
}

RobotView::RobotView(const rm::Model& model) : model_(model), data_(model) {
  const char* names[2] = {"r_sole", "l_sole"};
  for (int side = 0; side < 2; ++side) {
    for (size_t i = 0; i < model.collision_shapes().size(); ++i) {
      const auto& s = model.collision_shapes()[i];
      if (s.name == names[side] && s.type == rm::CollisionShape::Type::kBox) sole_shape_[side] = static_cast<int>(i);
    }
    if (sole_shape_[side] < 0) {
      throw std::runtime_error(model.urdf_path() + ": no box collision named '" + names[side] + "'");
    }
  }
}

std::string RobotView::Json(const std::array<double, 30>& joints, const std::array<double, 3>& base_position,
                            const std::array<double, 4>& base_orientation, double stamp) {
  rm::ConfigVector q;
  for (int i = 0; i < 3; ++i) q[i] = base_position[i];
  for (int i = 0; i < 4; ++i) q[3 + i] = base_orientation[i];
  for (int i = 0; i < rm::kNumJoints; ++i) q[7 + i] = joints[i];
  rm::ForwardKinematics(model_, q, &data_);
  json links = json::array();
  for (int b = 0; b < model_.num_bodies(); ++b) {
    const int p = model_.bodies()[b].parent;
    if (p < 0) continue;
    const Eigen::Vector3d a = data_.body_pose[p].translation();
    const Eigen::Vector3d c = data_.body_pose[b].translation();
    links.push_back({a.x(), a.y(), a.z(), c.x(), c.y(), c.z()});
  }
  json feet = json::array();
  for (int shape : sole_shape_) {
    const auto& s = model_.collision_shapes()[shape];
    const Eigen::Isometry3d X = data_.body_pose[s.body] * s.placement;
    json corners = json::array();
    for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
      const Eigen::Vector3d w = X * Eigen::Vector3d(sx * s.size.x() / 2, sy * s.size.y() / 2, -s.size.z() / 2);
      corners.push_back({w.x(), w.y(), w.z()});
    }
    feet.push_back(corners);
  }
  const Eigen::Vector3d com = data_.com;
  return json{{"stamp", stamp}, {"links", links}, {"feet", feet}, {"com", {com.x(), com.y(), com.z()}}}.dump();
}

}  // namespace pivot::console
