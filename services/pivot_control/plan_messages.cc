#include "plan_messages.h"

#include <cmath>
#include <sstream>

namespace pivot::pivot_control {
namespace {
bool Finite3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
}  // namespace

bool DecodePlan(const pivot::control::PivotPlan& plan, DecodedPlan* out, std::string* why) {
  std::ostringstream err;
  const auto& s = plan.box_size();
  if (!Finite3(s) || s[0] <= 0 || s[1] <= 0 || s[2] <= 0) {
    err << "box_size must be three finite positive lengths";
  } else if (!Finite3(plan.box_pose())) {
    err << "box_pose must be finite";
  } else if (!(std::isfinite(plan.box_mass()) && plan.box_mass() > 0)) {
    err << "box_mass must be finite and > 0";
  } else if (!(std::isfinite(plan.grasp_height()) && plan.grasp_height() > 0 &&
               plan.grasp_height() < s[2])) {
    err << "grasp_height must be inside the box height (0, " << s[2] << ") m";
  } else if (!(std::isfinite(plan.grasp_force()) && plan.grasp_force() > 0 &&
               plan.grasp_force() <= 80)) {
    err << "grasp_force must be in (0, 80] N";
  } else if (plan.items().empty()) {
    err << "the plan has no items";
  }
  if (err.tellp() == 0) {
    out->box = pivot_geometry::BoxGeometry(s[0], s[1], s[2]);
    out->initial = {plan.box_pose()[0], plan.box_pose()[1], plan.box_pose()[2]};
    out->grasp_height = plan.grasp_height();
    out->grasp_force = plan.grasp_force();
    out->box_mass = plan.box_mass();
    out->steps.clear();
    for (std::size_t i = 0; i < plan.items().size() && err.tellp() == 0; ++i) {
      const auto& it = plan.items()[i];
      const std::array<double, 3>& a = it.axis();
      const bool numbers = Finite3(a) && std::isfinite(it.angle_rad()) &&
                           std::isfinite(it.duration_s()) && std::isfinite(it.distance_m()) &&
                           std::isfinite(it.lateral_m()) && std::isfinite(it.turn_rad());
      if (!numbers) {
        err << "item " << i << ": non-finite number";
        break;
      }
      pivot_geometry::PivotStep step;
      switch (it.type()) {
        case pivot::control::ITEM_INCLINE:
        case pivot::control::ITEM_ROTATE: {
          pivot_geometry::Vertex v;
          if (!pivot_geometry::ParseVertex(it.vertex().to_string(), &v)) {
            err << "item " << i << ": unknown vertex '" << it.vertex().to_string()
                << "' (near_right, near_left, far_right or far_left)";
            break;
          }
          const Eigen::Vector3d axis(a[0], a[1], a[2]);
          step = it.type() == pivot::control::ITEM_INCLINE
                     ? pivot_geometry::PivotStep::Incline(v, axis, it.angle_rad(), it.duration_s())
                     : pivot_geometry::PivotStep::Rotate(v, it.angle_rad(), it.duration_s());
          if (it.type() == pivot::control::ITEM_ROTATE && axis.norm() > 0) step.axis = axis;
          break;
        }
        case pivot::control::ITEM_STEP:
          step = pivot_geometry::PivotStep::RobotStep(it.distance_m(), it.duration_s(),
                                                      it.lateral_m(), it.turn_rad());
          break;
        default:
          err << "item " << i << ": unknown item type";
      }
      out->steps.push_back(step);
    }
  }
  if (err.tellp() != 0) {
    if (why) *why = err.str();
    return false;
  }
  return true;
}

control_loop::ControlLoopOptions OptionsForPlan(const control_loop::ControlLoopOptions& base,
                                                const DecodedPlan& plan) {
  control_loop::ControlLoopOptions o = base;
  o.controller.grasp_height = plan.grasp_height;
  o.controller.impedance.desired_force = plan.grasp_force;
  o.controller.box_mass = plan.box_mass;
  // The left hand is position-controlled: pressed in by the pad compression at f_xd
  // (5000 N/m pads: 5 mm at the paper's 25 N) so that it squeezes as much as the right.
  o.controller.left_press_depth = base.controller.left_press_depth * plan.grasp_force / 25.0;
  return o;
}

}  // namespace pivot::pivot_control
