#pragma once
// Pivot-sequence planner core: chooses pivot primitives (incline - rotate - incline back, on
// alternate near vertices, like a walking gait of the box) and robot steps that take a resting
// box from one floor pose to another, in the rigid-body prediction of pivot_motion.h.
//
// Model. One primitive on vertex v with angle beta is the planar rotation of the resting box by
// beta about the vertical through v (the incline angle does not change the end pose, see
// pivot_motion.h). Rotations about the two near vertices make the box a nonholonomic "walker"
// whose axle is its near edge: its near-edge midpoint m can go forward and turn, but not
// sideways at first order. The planner therefore
//   1. builds a turn - walk - turn initial guess for m (turn in place to face the target's m,
//      walk straight with a symmetric waddle, turn to the target yaw) and a turn-only guess,
//      for both starting vertices and a few primitive counts;
//   2. solves the 3 end-pose equations for all betas at once (bounded Levenberg-Marquardt,
//      exact Jacobian: d pose_end / d beta_i is a rotation about vertex i), keeps the feasible
//      solution with the shortest execution time, removes primitives below min_rotate_rad and
//      re-solves;
//   3. inserts robot `step` items whenever, after a primitive, the footprint centre has moved
//      more than D from where it was at the robot's last step (paper §3, Fig. 2) or the box yaw
//      is more than step_trigger_yaw_rad off the robot's heading. The steps put the robot's
//      mid-feet point back at robot_offset behind the box centre; the robot's heading turns to
//      the box yaw only when they differ by more than half the yaw trigger (so the sway of a
//      straight waddle gives straight steps).
// Targets behind the near face are refused (the near-vertex gait only walks forward). A goal in
// place with a turn beyond the yaw tolerance is also tried as near - far - near
// (far_vertex_turns): the far vertex diagonal to a near one drifts the box the other way, so the
// box turns on the spot.
//
// Plain C++ and Eigen: no DDS, no allocation contracts (planning is not on the control loop).

#include <cmath>  // M_PI in option defaults
#include <string>
#include <vector>

#include "pivot/pivot_geometry/box_geometry.h"
#include "pivot/pivot_geometry/pivot_motion.h"

namespace pivot::pivot_geometry {

struct PlannerOptions {
  // |alpha| of every incline (Table 2: 5 deg). Valid (0, 15 deg].
  double incline_angle_rad = 5.0 * M_PI / 180.0;
  // |alpha| of an incline onto a far vertex (turns in place, far_vertex_turns). It tilts the box
  // away from the robot, the grasp points 0.62 sin(alpha) further out: at 5 deg the arms ran
  // out of reach in Bullet. Default 3 deg. Valid (0, 15 deg].
  double far_incline_angle_rad = 3.0 * M_PI / 180.0;
  // Turns in place (the target centre within position_tolerance_m of the box's) of more than
  // yaw_tolerance_rad up to 2 max_rotate_rad also try near - far - near primitives (a quarter, a
  // half and a quarter of the turn about a near vertex and the far vertex diagonal to it), which
  // turn the box in place; near vertices alone drift it sideways by dx/2 times the turn. Default
  // on.
  bool far_vertex_turns = true;
  // Largest |beta| of one primitive (Table 2: 15 deg). Valid (0, 30 deg].
  double max_rotate_rad = 15.0 * M_PI / 180.0;
  // Primitives with |beta| below this are dropped when the rest can still reach the target.
  // Default 1 deg. Valid [0, max_rotate_rad).
  double min_rotate_rad = 1.0 * M_PI / 180.0;
  // Timing of the generated items (Table 2: incline 1 s, 15 deg rotation in 3 s).
  double incline_duration_s = 1.0;
  double rotate_rate_rad_s = 5.0 * M_PI / 180.0;
  double min_rotate_duration_s = 1.0;
  // Robot stepping, checked after each primitive (Fig. 2). D of the paper: step when the
  // footprint centre (the CoM projection) is more than this from where it was at the robot's
  // last step. Default 0.05 m.
  double step_trigger_distance_m = 0.05;
  // Also step when the box yaw is more than this off the robot's heading, so a turn in place
  // does not leave the arms twisted. Default 20 deg.
  double step_trigger_yaw_rad = 20.0 * M_PI / 180.0;
  double max_step_length_m = 0.10;              // per step item, forward and lateral
  double max_step_turn_rad = 20.0 * M_PI / 180.0;  // per step item
  double step_duration_s = 2.0;                 // per step item (one foot, then the other)
  // Robot mid-feet point relative to the box centre, in the robot's heading frame, at the start
  // and after every step (the robot faces the near face). Only used to express step items;
  // default 0.45 m behind the box centre.
  double robot_offset_x_m = -0.45;
  double robot_offset_y_m = 0.0;
  // What the prediction must reach (the goal's tolerances). Defaults as the operator API.
  double position_tolerance_m = 0.02;
  double yaw_tolerance_rad = 0.05;
  // Goals farther than this (footprint centre distance) are refused as too far. Default 5 m.
  double max_goal_distance_m = 5.0;
  // Targets whose near-edge midpoint lies more than this angle off the box's forward direction
  // are refused as behind the box. Default 100 deg (a pure sideways move is 90 deg).
  double max_goal_bearing_rad = 100.0 * M_PI / 180.0;
  // Search limits.
  int max_primitives = 400;
  int max_iterations = 100;  // Levenberg-Marquardt iterations per candidate

  bool IsValid(std::string* why) const;
};

enum class PlanStatus {
  kOk,
  kInvalidInput,    // non-finite pose, bad box
  kInvalidOptions,  // PlannerOptions::IsValid failed
  kBehind,          // target behind the near face / beyond max_goal_bearing_rad
  kTooFar,          // beyond max_goal_distance_m or needs more than max_primitives
  kNoSolution,      // no candidate reached the tolerances within the angle bounds
};
const char* PlanStatusName(PlanStatus s);

struct PlanSummary {
  int primitives = 0;             // incline-rotate-incline triples
  int robot_steps = 0;
  double duration_s = 0.0;        // nominal execution time of all items
  double position_error_m = 0.0;  // predicted final vs target
  double yaw_error_rad = 0.0;
  double total_abs_rotation_rad = 0.0;
  double max_abs_rotation_rad = 0.0;
  int candidates_tried = 0;
  int solver_iterations = 0;      // summed over candidates
};

struct Plan {
  bool ok = false;
  PlanStatus status = PlanStatus::kNoSolution;
  std::string reason;             // empty when ok; a sentence a person understands otherwise
  std::vector<PivotStep> steps;   // feed to PredictSequence / the controller, in order
  FloorPose initial, target;
  FloorPose predicted_final;      // PredictSequence(steps).final_pose
  PlanSummary summary;
};

// Appends the step items that take the robot's mid-feet stance from `from` to `to` (world frame,
// yaw = heading), split evenly into as few items as keep each within max_step_length_m (forward
// and lateral) and max_step_turn_rad; each item is expressed in the heading frame at its start.
// Returns the number appended (at least 1).
int AppendRobotSteps(const FloorPose& from, const FloorPose& to, const PlannerOptions& options,
                     std::vector<PivotStep>* out);

// Plans a pivot sequence for `box` resting at `initial` to rest at `target` (world frame).
// Never throws for bad inputs: returns ok = false with status and reason.
Plan PlanPivotSequence(const BoxGeometry& box, const FloorPose& initial, const FloorPose& target,
                       const PlannerOptions& options = PlannerOptions());

}  // namespace pivot::pivot_geometry
