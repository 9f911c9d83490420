#pragma once
// The robot as the console page draws it: every body's joint origin in the world (links as
// parent -> child segments), the two sole rectangles and the CoM, by forward kinematics of the
// robot model from the joint encoders (RobotState.q) and the controller's waist estimate
// (ControlStatus.base_position / base_orientation) — what the controller itself knows, never
// the simulator's ground truth.
#include <array>
#include <string>

#include "pivot/robot_model/kinematics.h"
#include "pivot/robot_model/model.h"

namespace pivot::console {

/// Topic name of the synthesized channel (JSON, for the page only).
inline constexpr const char* kRobotViewTopic = "pivot/console/robot_view";

/// JSON schema of the channel's samples.
std::string RobotViewJsonSchema();

class RobotView {
 public:
  /// `model` must outlive this. Throws std::runtime_error if the model has no "r_sole" /
  /// "l_sole" box collision shapes.
  explicit RobotView(const pivot::robot_model::Model& model);

  /// {"stamp": s, "links": [[x0,y0,z0,x1,y1,z1], ...], "feet": [[[x,y,z] x4], [...]],
  ///  "com": [x,y,z]}; links from the parent body's joint origin to the child's, world frame.
  /// `base_orientation` is (w, x, y, z).
  std::string Json(const std::array<double, 30>& joints, const std::array<double, 3>& base_position,
                   const std::array<double, 4>& base_orientation, double stamp);

 private:
  const pivot::robot_model::Model& model_;
  pivot::robot_model::Data data_;
  std::array<int, 2> sole_shape_{{-1, -1}};
};

}  // namespace pivot::console
