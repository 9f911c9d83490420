// Scenario -> PivotPlan / MoveBoxGoal: values pass through (bad ones too, for the controller and
// the operator gateway to refuse), omitted axes filled, message limits reported.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "pivot/scenario/plan_message.h"

namespace pivot::scenario {
namespace {

TEST(PlanMessage, SequenceScenarioBecomesAPivotPlan) {
  const ScenarioSpec spec = ParseScenario(R"(box: {size: [0.25, 0.4, 1.0], mass: 4, pose: [0.4, 0.1, 0.2]}
grasp: {height: 0.5, force: 20}
sequence:
  - {type: incline, angle_deg: 5, duration: 1, vertex: near_left}
  - {type: rotate, angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1.5, vertex: near_left}
  - {type: step, distance: 0.05}
)", "p.yaml");
  pivot::control::PivotPlan plan;
  std::string why = "stale";
  ASSERT_TRUE(ToPivotPlan(spec, "scenario-p", &plan, &why)) << why;
  EXPECT_TRUE(why.empty());
  EXPECT_EQ(plan.plan_id().to_string(), "scenario-p");
  EXPECT_DOUBLE_EQ(plan.box_size()[0], 0.25);
  EXPECT_DOUBLE_EQ(plan.box_size()[2], 1.0);
  EXPECT_DOUBLE_EQ(plan.box_mass(), 4.0);
  EXPECT_DOUBLE_EQ(plan.box_pose()[1], 0.1);
  EXPECT_DOUBLE_EQ(plan.box_pose()[2], 0.2);
  EXPECT_DOUBLE_EQ(plan.grasp_height(), 0.5);
  EXPECT_DOUBLE_EQ(plan.grasp_force(), 20.0);
  ASSERT_EQ(plan.items().size(), 4u);
  const auto& i0 = plan.items()[0];
  EXPECT_EQ(i0.type(), pivot::control::ITEM_INCLINE);
  EXPECT_EQ(i0.vertex().to_string(), "near_left");
  EXPECT_NEAR(i0.angle_rad(), 5.0 * M_PI / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(i0.axis()[0], 3.0);  // the paper's a2 = (3, 1, 0) at near_left
  EXPECT_DOUBLE_EQ(i0.axis()[1], 1.0);
  EXPECT_DOUBLE_EQ(i0.duration_s(), 1.0);
  const auto& i1 = plan.items()[1];
  EXPECT_EQ(i1.type(), pivot::control::ITEM_ROTATE);
  EXPECT_DOUBLE_EQ(i1.axis()[2], 1.0);
  EXPECT_DOUBLE_EQ(i1.duration_s(), 3.0);
  EXPECT_DOUBLE_EQ(plan.items()[2].duration_s(), 1.5);
  const auto& i3 = plan.items()[3];
  EXPECT_EQ(i3.type(), pivot::control::ITEM_STEP);
  EXPECT_DOUBLE_EQ(i3.distance_m(), 0.05);
  EXPECT_DOUBLE_EQ(i3.duration_s(), 0.0);
  EXPECT_DOUBLE_EQ(i3.lateral_m(), 0.0);
}

TEST(PlanMessage, MalformedContentPassesThrough) {
  const ScenarioSpec spec = ParseScenario(R"(sequence:
  - {type: incline, angle_deg: .nan, duration: 1, vertex: middle}
  - {type: rotate, angle_deg: .inf, duration: -1, vertex: a_vertex_name_longer_than_sixteen}
)", "bad.yaml");
  pivot::control::PivotPlan plan;
  ASSERT_TRUE(ToPivotPlan(spec, "bad", &plan, nullptr));
  ASSERT_EQ(plan.items().size(), 2u);
  EXPECT_TRUE(std::isnan(plan.items()[0].angle_rad()));
  EXPECT_EQ(plan.items()[0].vertex().to_string(), "middle");
  EXPECT_DOUBLE_EQ(plan.items()[0].axis()[0], 0.0);  // no paper axis for an unknown vertex
  EXPECT_TRUE(std::isinf(plan.items()[1].angle_rad()));
  EXPECT_DOUBLE_EQ(plan.items()[1].duration_s(), -1.0);
  EXPECT_EQ(plan.items()[1].vertex().to_string(), "a_vertex_name_lo");
}

TEST(PlanMessage, MessageLimits) {
  std::string text = "sequence:\n";
  for (int i = 0; i < 65; ++i) text += "  - {type: step, distance: 0.01}\n";
  const ScenarioSpec spec = ParseScenario(text, "long.yaml");
  pivot::control::PivotPlan plan;
  std::string why;
  EXPECT_FALSE(ToPivotPlan(spec, "long", &plan, &why));
  EXPECT_EQ(why, "long.yaml: sequence has 65 items; a plan message holds at most 64");
  EXPECT_FALSE(ToPivotPlan(ParseScenario("sequence: []", "e.yaml"), std::string(65, 'x'), &plan, &why));
  EXPECT_NE(why.find("longer than 64"), std::string::npos);
}

TEST(PlanMessage, GoalsBecomeMoveBoxGoals) {
  const ScenarioSpec spec = ParseScenario(
      "goals:\n  - {target: [0.6, -0.1, 0.3], position_tolerance: 0.03}\n  - {target: [.nan, 0, 0], "
      "yaw_tolerance: -1}\n",
      "g.yaml");
  pivot::api::MoveBoxGoal g;
  std::string why;
  ASSERT_TRUE(ToMoveBoxGoal(spec.goals[0], "g0", &g, &why)) << why;
  EXPECT_EQ(g.goal_id().to_string(), "g0");
  EXPECT_DOUBLE_EQ(g.target().x(), 0.6);
  EXPECT_DOUBLE_EQ(g.target().y(), -0.1);
  EXPECT_DOUBLE_EQ(g.target().yaw(), 0.3);
  EXPECT_DOUBLE_EQ(g.position_tolerance(), 0.03);
  EXPECT_DOUBLE_EQ(g.yaw_tolerance(), 0.0);
  ASSERT_TRUE(ToMoveBoxGoal(spec.goals[1], "g1", &g, &why));
  EXPECT_TRUE(std::isnan(g.target().x()));
  EXPECT_DOUBLE_EQ(g.yaw_tolerance(), -1.0);
  EXPECT_FALSE(ToMoveBoxGoal(spec.goals[0], "", &g, &why));
  EXPECT_EQ(why, "goal id is empty");
}

}  // namespace
}  // namespace pivot::scenario
