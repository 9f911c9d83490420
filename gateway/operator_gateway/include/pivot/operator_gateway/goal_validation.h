#pragma once
// Validation of operator goals (DESIGN §3): everything a MoveBoxGoal can get wrong, each with a
// sentence a person understands. Plain C++: no DDS types (the gateway converts its messages).
//
// The reachable floor area, documented here because operators depend on it: a target is
// reachable when
//   * its footprint centre lies within ValidationOptions::max_goal_distance_m (default 3 m) of
//     where the robot stands now (its mid-feet point), and
//   * the pivot planner (pivot_planner.h) finds a sequence to it from the current estimated box
//     pose: in particular the target must not put the box's near face behind where it is now
//     (the near-vertex gait walks the box forward only) nor more than the planner's bearing limit
//     (100 deg) off the box's forward direction.
// Nothing else is out of bounds (there is no map of obstacles).

#include <functional>
#include <string>

#include "pivot/pivot_geometry/box_geometry.h"
#include "pivot/pivot_geometry/pivot_planner.h"

namespace pivot::operator_gateway {

namespace pg = pivot::pivot_geometry;

// Operator API tolerance defaults: a 0 tolerance in a goal means these.
inline constexpr double kDefaultPositionTolerance = 0.02;  // m
inline constexpr double kDefaultYawTolerance = 0.05;       // rad
inline constexpr std::size_t kMaxGoalIdLength = 64;        // string<64> of the IDL

// A MoveBoxGoal, DDS-free.
struct GoalRequest {
  std::string goal_id;
  pg::FloorPose target;
  double position_tolerance = 0.0;  // 0 -> kDefaultPositionTolerance
  double yaw_tolerance = 0.0;       // 0 -> kDefaultYawTolerance
};

// What the gateway knows of the box and the grasp (flags of operator_gateway).
struct GatewayModel {
  pg::BoxGeometry box{0.2, 0.35, 1.2};  // the paper's box (DESIGN §5)
  double box_mass = 3.0;                // kg
  double grasp_height = 0.62;           // m above the bottom face
  double grasp_force = 25.0;            // N
  bool IsValid(std::string* why) const;
};

struct ValidationOptions {
  // Reachable floor area: target footprint centre within this of the robot's stance. 3 m.
  double max_goal_distance_m = 3.0;
  // Tolerances larger than these make no sense for a box on a floor; such goals are refused
  // (they would succeed at once and hide a unit mistake such as degrees for radians).
  double max_position_tolerance_m = 0.5;
  double max_yaw_tolerance_rad = 3.14159265358979323846;
  // Planner settings (its tolerances are overwritten by the goal's).
  pg::PlannerOptions planner;
  bool IsValid(std::string* why) const;
};

// The situation a goal is judged in.
struct ValidationContext {
  pg::FloorPose box_pose;  // latest estimated box pose
  pg::FloorPose robot;     // robot mid-feet point and heading
  // True when the id was used by an earlier goal (accepted or rejected). May be empty (no ids
  // used).
  std::function<bool(const std::string&)> id_used;
};

struct ValidationResult {
  bool ok = false;
  std::string reason;               // empty when ok
  double position_tolerance = 0.0;  // effective (0 replaced by the default)
  double yaw_tolerance = 0.0;
  pg::Plan plan;                    // the planner's answer when the geometric checks passed
};

// Never throws. Checks, in this order: id (empty, too long, already used), finite numbers,
// tolerance signs and bounds, distance from the robot, then the planner.
ValidationResult ValidateGoal(const GoalRequest& goal, const GatewayModel& model,
                              const ValidationContext& context,
                              const ValidationOptions& options = ValidationOptions());

// Planner options for a goal: `base` with the goal's effective tolerances.
pg::PlannerOptions PlannerOptionsFor(const pg::PlannerOptions& base, double position_tolerance,
                                     double yaw_tolerance);

}  // namespace pivot::operator_gateway
