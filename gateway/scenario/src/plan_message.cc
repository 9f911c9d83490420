#include "pivot/scenario/plan_message.h"

#include <cmath>

namespace pivot::scenario {

namespace {
constexpr size_t kMaxItems = 64;  // sequence<PlanItem, 64> in idl/control.idl
constexpr size_t kMaxId = 64;     // string<64>

bool Fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}
}  // namespace

bool ToPivotPlan(const ScenarioSpec& spec, const std::string& plan_id,
                 pivot::control::PivotPlan* out, std::string* why) {
  namespace pg = pivot_geometry;
  if (plan_id.size() > kMaxId) {
    return Fail(why, "plan id '" + plan_id + "' is longer than 64 characters");
  }
  if (spec.sequence.size() > kMaxItems) {
    return Fail(why, spec.source + ": sequence has " + std::to_string(spec.sequence.size()) +
                         " items; a plan message holds at most 64");
  }
  pivot::control::PivotPlan plan;
  plan.plan_id(plan_id);
  plan.box_size({spec.box.size[0], spec.box.size[1], spec.box.size[2]});
  plan.box_mass(spec.box.mass);
  plan.box_pose({spec.box.pose[0], spec.box.pose[1], spec.box.pose[2]});
  plan.grasp_height(spec.grasp.height);
  plan.grasp_force(spec.grasp.force);
  for (const SequenceItem& item : spec.sequence) {
    pivot::control::PlanItem p;
    p.duration_s(item.duration_s);
    if (item.type == SequenceItem::Type::kStep) {
      p.type(pivot::control::ITEM_STEP);
      p.distance_m(item.distance_m);
    } else {
      p.type(item.type == SequenceItem::Type::kIncline ? pivot::control::ITEM_INCLINE
                                                       : pivot::control::ITEM_ROTATE);
      p.vertex(item.vertex);
      p.angle_rad(item.angle_deg * M_PI / 180.0);
      std::array<double, 3> axis{0.0, 0.0, 0.0};
      pg::Vertex v;
      if (item.axis) {
        axis = *item.axis;
      } else if (item.type == SequenceItem::Type::kRotate) {
        axis = {0.0, 0.0, 1.0};
      } else if (pg::ParseVertex(item.vertex, &v)) {
        const Eigen::Vector3d a = pg::PaperInclineAxis(v);
        axis = {a.x(), a.y(), a.z()};
      }
      p.axis(axis);
    }
    plan.items().push_back(p);
  }
  *out = plan;
  if (why) why->clear();
  return true;
}

bool ToMoveBoxGoal(const GoalSpec& goal, const std::string& goal_id, pivot::api::MoveBoxGoal* out,
                   std::string* why) {
  if (goal_id.empty()) return Fail(why, "goal id is empty");
  if (goal_id.size() > kMaxId) return Fail(why, "goal id '" + goal_id + "' is longer than 64 characters");
  pivot::api::MoveBoxGoal g;
  g.goal_id(goal_id);
  g.target().x(goal.target[0]);
  g.target().y(goal.target[1]);
  g.target().yaw(goal.target[2]);
  g.position_tolerance(goal.position_tolerance);
  g.yaw_tolerance(goal.yaw_tolerance);
  *out = g;
  if (why) why->clear();
  return true;
}

}  // namespace pivot::scenario
