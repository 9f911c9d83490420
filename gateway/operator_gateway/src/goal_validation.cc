#include "pivot/operator_gateway/goal_validation.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "format_reason.h"

namespace pivot::operator_gateway {

namespace {

using internal::Fmt;

// The id as text a person can read in a reason (control characters shown as '?').
std::string Printable(const std::string& id) {
  std::string s = id.substr(0, kMaxGoalIdLength);
  for (char& ch : s) {
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';
  }
  return s;
}

}  // namespace

bool GatewayModel::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!std::isfinite(box_mass) || box_mass <= 0.0) return fail("box mass must be finite and > 0 kg");
  if (!std::isfinite(grasp_height) || grasp_height <= 0.0 || grasp_height >= box.dz())
    return fail("grasp height must lie between the box's bottom and top faces");
  if (!std::isfinite(grasp_force) || grasp_force <= 0.0) return fail("grasp force must be finite and > 0 N");
  if (why) why->clear();
  return true;
}

bool ValidationOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(max_goal_distance_m > 0.0) || !std::isfinite(max_goal_distance_m))
    return fail("max_goal_distance_m must be finite and > 0");
  if (!(max_position_tolerance_m >= kDefaultPositionTolerance) || !std::isfinite(max_position_tolerance_m))
    return fail("max_position_tolerance_m must be finite and >= 0.02");
  if (!(max_yaw_tolerance_rad >= kDefaultYawTolerance) || !std::isfinite(max_yaw_tolerance_rad))
    return fail("max_yaw_tolerance_rad must be finite and >= 0.05");
  return planner.IsValid(why);
}

pg::PlannerOptions PlannerOptionsFor(const pg::PlannerOptions& base, double position_tolerance,
                                     double yaw_tolerance) {
  pg::PlannerOptions o = base;
  o.position_tolerance_m = position_tolerance;
  o.yaw_tolerance_rad = yaw_tolerance;
  return o;
}

ValidationResult ValidateGoal(const GoalRequest& goal, const GatewayModel& model,
                              const ValidationContext& context, const ValidationOptions& options) {
  ValidationResult r;
  auto reject = [&r](std::string reason) {
    r.ok = false;
    r.reason = std::move(reason);
    return r;
  };
  // Identity first: a reason must be able to name the goal.
  if (goal.goal_id.empty()) return reject("the goal id is empty; give every goal a unique id");
  if (goal.goal_id.size() > kMaxGoalIdLength)
    return reject("the goal id is longer than 64 characters");
  if (context.id_used && context.id_used(goal.goal_id))
    return reject("goal id '" + Printable(goal.goal_id) +
                  "' was already used by an earlier goal; every goal needs a new id");
  // Numbers.
  const struct {
    const char* name;
    double value;
  } fields[] = {{"target x", goal.target.x},
                {"target y", goal.target.y},
                {"target yaw", goal.target.yaw},
                {"position tolerance", goal.position_tolerance},
                {"yaw tolerance", goal.yaw_tolerance}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.value))
      return reject(std::string("the ") + f.name + " is not a finite number (" +
                    (std::isnan(f.value) ? "NaN" : "infinite") + ")");
  }
  if (goal.position_tolerance < 0.0)
    return reject(Fmt("the position tolerance is negative (%g m); give 0 for the default 0.02 m "
                      "or a positive distance",
                      goal.position_tolerance));
  if (goal.yaw_tolerance < 0.0)
    return reject(Fmt("the yaw tolerance is negative (%g rad); give 0 for the default 0.05 rad "
                      "or a positive angle",
                      goal.yaw_tolerance));
  r.position_tolerance = goal.position_tolerance == 0.0 ? kDefaultPositionTolerance : goal.position_tolerance;
  r.yaw_tolerance = goal.yaw_tolerance == 0.0 ? kDefaultYawTolerance : goal.yaw_tolerance;
  if (r.position_tolerance > options.max_position_tolerance_m)
    return reject(Fmt("the position tolerance %g m is larger than %g m; a tolerance that large "
                      "accepts almost any pose (metres, not millimetres?)",
                      r.position_tolerance, options.max_position_tolerance_m));
  if (r.yaw_tolerance > options.max_yaw_tolerance_rad)
    return reject(Fmt("the yaw tolerance %g rad is larger than %g rad (radians, not degrees?)",
                      r.yaw_tolerance, options.max_yaw_tolerance_rad));
  if (std::abs(goal.target.yaw) > 100.0)
    return reject(Fmt("the target yaw %g rad is not a plausible angle (radians, not degrees?)",
                      goal.target.yaw));
  // Reachable floor area.
  const double d = std::hypot(goal.target.x - context.robot.x, goal.target.y - context.robot.y);
  if (!(d <= options.max_goal_distance_m))
    return reject(Fmt("the target (%.3g, %.3g) is %.3g m from where the robot stands; goals must "
                      "lie within ",
                      goal.target.x, goal.target.y, d) +
                  Fmt("%g m of the robot (the reachable floor area)", options.max_goal_distance_m));
  // The planner: behind the box, too far for its primitive budget, no solution.
  pg::FloorPose target = goal.target;
  target.yaw = pg::WrapAngle(target.yaw);
  // Yaw is compared modulo 2 pi by the planner; keep the operator's value for the record.
  r.plan = pg::PlanPivotSequence(model.box, context.box_pose, target,
                                 PlannerOptionsFor(options.planner, r.position_tolerance, r.yaw_tolerance));
  if (!r.plan.ok) {
    std::ostringstream os;
    os << "no pivot plan reaches the target: " << r.plan.reason;
    return reject(os.str());
  }
  r.ok = true;
  r.reason.clear();
  return r;
}

}  // namespace pivot::operator_gateway
