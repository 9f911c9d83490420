// PivotPlan (idl/control.idl) -> the controller's plan, with reasons a person understands for
// everything a plan message can get wrong before the geometry checks of LoadPlan.
#pragma once

#include <string>
#include <vector>

#include <pivot_idl/control.h>

#include "pivot/control_loop/control_loop.h"
#include "pivot/pivot_geometry/pivot_motion.h"

namespace pivot::pivot_control {

struct DecodedPlan {
  pivot_geometry::BoxGeometry box{0.2, 0.35, 1.2};
  pivot_geometry::FloorPose initial;
  std::vector<pivot_geometry::PivotStep> steps;
  double grasp_height = 0.62;
  double grasp_force = 25.0;
  double box_mass = 3.0;
};

// False with a reason naming the field or item for non-finite numbers, non-positive sizes,
// unknown vertices and item types, an empty plan.
bool DecodePlan(const pivot::control::PivotPlan& plan, DecodedPlan* out, std::string* why);

// Controller options for a plan: `base` with the plan's grasp height, squeeze force and mass.
control_loop::ControlLoopOptions OptionsForPlan(const control_loop::ControlLoopOptions& base,
                                                const DecodedPlan& plan);

}  // namespace pivot::pivot_control
