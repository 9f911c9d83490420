#pragma once
// Plan slicing for the closed loop: the executive sends the controller only the first pivot
// cycle of a full plan, then replans from the pose the box really reached.
//
// A cycle is the first `max_primitives` (default 2: one right and one left pivot, a full waddle)
// incline-rotate-incline triples of the plan, and the robot steps that follow them. The planner
// places its steps assuming the robot stands at its nominal offset behind the box with the box's
// heading; in the closed loop it stands wherever the last cycle left it, so RestepCycle re-derives
// the steps from the robot's measured stance with the planner's own rule (pivot_planner.h, 3.).

#include <string>
#include <vector>

#include "pivot/pivot_geometry/box_geometry.h"
#include "pivot/pivot_geometry/pivot_motion.h"
#include "pivot/pivot_geometry/pivot_planner.h"

namespace pivot::operator_gateway {

namespace pg = pivot::pivot_geometry;

// One pivot primitive of a plan: the contact vertex and the rotation beta.
struct Primitive {
  pg::Vertex vertex = pg::Vertex::kNearRight;
  double beta_rad = 0.0;
  int first_item = 0;  // index of its first incline in the item list
};

// Primitives of an item list (incline, rotate, incline triples; step items skipped).
std::vector<Primitive> PrimitivesOf(const std::vector<pg::PivotStep>& items);

// How far the box's heading leaves the range between yaw_a and yaw_b (either order, the
// shorter way round) along the plan, starting from plan.initial.yaw [rad, >= 0]. The heading
// of a primitive is the middle of the yaw range it sweeps: a waddle's yaw sways by beta, its
// heading stays.
double YawExcursion(const pg::Plan& plan, double yaw_a, double yaw_b);

// Primitives of the plan's next cycle: 1 when its heading leaves the goal's yaw range (from
// goal_start_yaw to target_yaw) by more than off_axis_yaw_rad (ExecutiveOptions), else
// `primitives`.
int CyclePrimitives(const pg::Plan& plan, double goal_start_yaw, double target_yaw, int primitives,
                    double off_axis_yaw_rad);

// Number of items in the first cycle of `items`: up to and including the last item of the
// `max_primitives`-th primitive, plus the step items directly after it. 0 for an empty list.
// Step items before/between those primitives are included.
std::size_t FirstCycleLength(const std::vector<pg::PivotStep>& items, int max_primitives = 2);

// Robot stance on the floor: mid-feet point and heading (world frame).
struct Stance {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

struct Cycle {
  std::vector<pg::PivotStep> items;  // what goes into the PivotPlan
  int primitives = 0;
  int robot_steps = 0;
  pg::FloorPose predicted_final;     // rigid-body prediction of the box after the cycle
  Stance robot_after;                // where the steps put the robot
};

// The first cycle of `plan`, its steps re-derived from `robot` (measured): after the cycle's last
// primitive (after each one with `step_each`) the robot steps when its stance target (box centre + robot offset, in the
// robot's heading frame, heading turned to the box yaw only when it is more than half the yaw
// trigger off, or always in the cycle that ends the plan) is more than the step trigger
// distance away or the box yaw is more than the yaw trigger off the robot's heading; each step
// item within the planner's step length/turn limits. Throws std::invalid_argument when `plan`
// is not ok.
// With `pre_stance`, the robot first steps from `robot` to it (the box resting), then the
// primitives and steps follow from there.
Cycle MakeCycle(const pg::BoxGeometry& box, const pg::Plan& plan, const Stance& robot,
                const pg::PlannerOptions& options, int max_primitives = 2, bool step_each = false,
                const Stance* pre_stance = nullptr);

// The box's floor pose in the robot's mid-feet frame (x forward, y left).
pg::FloorPose BoxInStance(const pg::FloorPose& box, const Stance& robot);

// The incline / rotate items of the plan's first cycle (as FirstCycleLength), step items left out.
std::vector<pg::PivotStep> CycleManipulation(const pg::Plan& plan, int max_primitives);

// Stances the robot may step to before a cycle for its arms' sake: at the robot's present
// distance behind the box centre, centred on it, heading turned by 0, +-turn_rad and
// +-2 turn_rad from the robot's heading (ExecutiveOptions::arm_reach).
std::vector<Stance> ReachStances(const pg::FloorPose& box, const Stance& robot, double turn_rad);

}  // namespace pivot::operator_gateway
