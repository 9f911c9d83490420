#include <gtest/gtest.h>

#include <cmath>

#include "pivot/operator_gateway/plan_cycle.h"

namespace og = pivot::operator_gateway;
namespace pg = pivot::pivot_geometry;

namespace {
const pg::BoxGeometry kBox(0.2, 0.35, 1.2);

std::vector<pg::PivotStep> Items(const std::string& pattern) {
  std::vector<pg::PivotStep> v;
  bool up = true;
  for (char c : pattern) {
    // Inclines alternate up and back, as the planner emits them.
    if (c == 'I') {
      v.push_back(pg::PivotStep::Incline(pg::Vertex::kNearRight, pg::PaperInclineAxis(pg::Vertex::kNearRight),
                                         up ? 0.087 : -0.087, 1.0));
      up = !up;
    }
    if (c == 'R') v.push_back(pg::PivotStep::Rotate(pg::Vertex::kNearRight, -0.2, 3.0));
    if (c == 'S') v.push_back(pg::PivotStep::RobotStep(0.05, 2.0));
  }
  return v;
}

pg::PlannerOptions Options() {
  pg::PlannerOptions o;
  o.robot_offset_x_m = -0.38;
  return o;
}
}  // namespace

TEST(PlanCycle, FirstCycleLength) {
  EXPECT_EQ(og::FirstCycleLength(Items("")), 0u);
  EXPECT_EQ(og::FirstCycleLength(Items("IRI")), 3u);
  EXPECT_EQ(og::FirstCycleLength(Items("IRIS")), 4u);
  EXPECT_EQ(og::FirstCycleLength(Items("IRIIRIIRI")), 6u);
  EXPECT_EQ(og::FirstCycleLength(Items("IRIIRISSIRI")), 8u);
  EXPECT_EQ(og::FirstCycleLength(Items("IRISIRISIRI")), 8u);  // a step between is included
  EXPECT_EQ(og::FirstCycleLength(Items("IRIIRIIRI"), 1), 3u);
  EXPECT_EQ(og::FirstCycleLength(Items("IRIIRIIRI"), 3), 9u);
}

TEST(PlanCycle, PrimitivesOf) {
  const auto p = og::PrimitivesOf(Items("IRISIRI"));
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].first_item, 0);
  EXPECT_EQ(p[1].first_item, 4);
  EXPECT_DOUBLE_EQ(p[0].beta_rad, -0.2);
}

TEST(PlanCycle, FirstCycleOfAHalfMetreGoal) {
  const pg::FloorPose start{0.38, 0.0, 0.0}, target{0.88, 0.0, 0.0};
  const pg::Plan plan = pg::PlanPivotSequence(kBox, start, target, Options());
  ASSERT_TRUE(plan.ok) << plan.reason;
  const og::Cycle c = og::MakeCycle(kBox, plan, og::Stance{0.0, 0.0, 0.0}, Options());
  EXPECT_EQ(c.primitives, 2);
  // The cycle is a valid sequence and its prediction is the rigid-body one.
  const auto pred = pg::PredictSequence(kBox, start, c.items);
  ASSERT_TRUE(pred.ok) << pred.error;
  EXPECT_NEAR(pred.final_pose.x, c.predicted_final.x, 1e-9);
  EXPECT_NEAR(pred.final_pose.y, c.predicted_final.y, 1e-9);
  EXPECT_NEAR(pred.final_pose.yaw, c.predicted_final.yaw, 1e-9);
  EXPECT_GT(c.predicted_final.x, start.x + 0.02);  // the waddle moves the box forward
  EXPECT_EQ(pred.robot_steps, c.robot_steps);
  // The plan's first two primitives, unchanged.
  const auto prims = og::PrimitivesOf(plan.steps);
  const auto cyc = og::PrimitivesOf(c.items);
  ASSERT_EQ(cyc.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(cyc[i].vertex, prims[i].vertex);
    EXPECT_DOUBLE_EQ(cyc[i].beta_rad, prims[i].beta_rad);
  }
}

TEST(PlanCycle, StepsStartFromTheMeasuredStance) {
  // A box 0.25 m ahead of its nominal stand-off: the robot lags behind and must step up to it.
  const pg::FloorPose start{0.63, 0.0, 0.0}, target{1.13, 0.0, 0.0};
  const pg::Plan plan = pg::PlanPivotSequence(kBox, start, target, Options());
  ASSERT_TRUE(plan.ok) << plan.reason;
  const og::Cycle c = og::MakeCycle(kBox, plan, og::Stance{0.0, 0.0, 0.0}, Options());
  ASSERT_GT(c.robot_steps, 0);
  double forward = 0.0;
  for (const auto& s : c.items) {
    if (s.type == pg::StepType::kStep) {
      EXPECT_LE(std::abs(s.distance_m), Options().max_step_length_m + 1e-12);
      forward += s.distance_m;
    }
  }
  // The robot ends within the step trigger distance D of its stand-off behind the box's
  // predicted centre (it stepped up to it after the first primitive).
  EXPECT_LE(std::abs(c.robot_after.x - (c.predicted_final.x - 0.38)), Options().step_trigger_distance_m);
  EXPECT_GT(c.robot_after.x, 0.2);
  EXPECT_NEAR(forward, c.robot_after.x, 1e-9);
}

TEST(PlanCycle, ATurnedBoxTurnsTheRobot) {
  const pg::FloorPose start{0.38, 0.0, 0.0}, target{0.40, 0.0, 0.6};
  const pg::Plan plan = pg::PlanPivotSequence(kBox, start, target, Options());
  ASSERT_TRUE(plan.ok) << plan.reason;
  const og::Cycle c = og::MakeCycle(kBox, plan, og::Stance{0.0, 0.0, 0.0}, Options(), 4);
  double turn = 0.0;
  for (const auto& s : c.items) {
    if (s.type == pg::StepType::kStep) turn += s.turn_rad;
  }
  EXPECT_NEAR(turn, c.robot_after.yaw, 1e-9);
  if (std::abs(c.predicted_final.yaw) > Options().step_trigger_yaw_rad) {
    EXPECT_NEAR(c.robot_after.yaw, c.predicted_final.yaw, 1e-9);
  }
}

// A robot a few degrees off the box (less than half the yaw trigger): the cycles of a walk keep
// its heading (the waddle's sway is no reason to turn), the one that ends the plan turns it
// square to the box.
TEST(PlanCycle, TheCycleThatEndsThePlanSquaresTheRobotUpToTheBox) {
  const pg::FloorPose start{0.38, 0.0, 0.0}, target{0.88, 0.0, 0.0};
  const pg::Plan plan = pg::PlanPivotSequence(kBox, start, target, Options());
  ASSERT_TRUE(plan.ok) << plan.reason;
  const double off = 0.3 * Options().step_trigger_yaw_rad;
  const og::Stance robot{0.0, 0.0, off};
  const og::Cycle first = og::MakeCycle(kBox, plan, robot, Options());
  ASSERT_GT(first.robot_steps, 0);
  ASSERT_LT(first.primitives, static_cast<int>(og::PrimitivesOf(plan.steps).size()));
  EXPECT_NEAR(first.robot_after.yaw, off, 1e-12);
  const og::Cycle whole = og::MakeCycle(kBox, plan, robot, Options(), 1000);
  ASSERT_GT(whole.robot_steps, 0);
  EXPECT_NEAR(whole.robot_after.yaw, whole.predicted_final.yaw, 1e-9);
}

TEST(PlanCycle, RefusesAPlanThatIsNotOk) {
  pg::Plan bad;
  EXPECT_THROW(og::MakeCycle(kBox, bad, og::Stance{}, Options()), std::invalid_argument);
}

TEST(PlanCycle, StepsOnlyAfterTheCyclesLastPrimitiveUnlessAskedForEach) {
  // A turn in place about the near vertices: the first primitive sways the box more than half
  // the yaw trigger (near - far - near's first quarter turn does not).
  const pg::FloorPose start{0.38, 0.0, 0.0}, target{0.38, 0.0, 0.5236};
  pg::PlannerOptions near_only = Options();
  near_only.far_vertex_turns = false;
  const pg::Plan plan = pg::PlanPivotSequence(kBox, start, target, near_only);
  ASSERT_TRUE(plan.ok) << plan.reason;
  auto last_rotate = [](const std::vector<pg::PivotStep>& items) {
    int last = -1;
    for (int i = 0; i < static_cast<int>(items.size()); ++i)
      if (items[static_cast<std::size_t>(i)].type == pg::StepType::kRotate) last = i;
    return last;
  };
  const og::Cycle end_only = og::MakeCycle(kBox, plan, og::Stance{}, Options());
  const int lr = last_rotate(end_only.items);
  for (int i = 0; i < lr; ++i) EXPECT_NE(end_only.items[static_cast<std::size_t>(i)].type, pg::StepType::kStep) << i;
  const og::Cycle each = og::MakeCycle(kBox, plan, og::Stance{}, Options(), 2, /*step_each=*/true);
  bool step_between = false;
  for (int i = 0; i < last_rotate(each.items); ++i)
    step_between = step_between || each.items[static_cast<std::size_t>(i)].type == pg::StepType::kStep;
  EXPECT_TRUE(step_between);  // the planner's rule steps after the first sway
  EXPECT_NEAR(end_only.predicted_final.yaw, each.predicted_final.yaw, 1e-12);
}

// The heading a plan takes the box along, against the goal's start and target yaw: a straight
// waddle sways by beta but keeps its heading (its half primitives at the ends head beta/4
// off); a move to the side heads off; the two-primitive turn in place stays between its yaws.
TEST(PlanCycle, YawExcursionIsTheHeadingOutsideTheGoalsYawRange) {
  const pg::FloorPose start{0.38, 0.0, 0.0};
  const pg::Plan ahead = pg::PlanPivotSequence(kBox, start, {0.88, 0.0, 0.0}, Options());
  ASSERT_TRUE(ahead.ok) << ahead.reason;
  EXPECT_LT(og::YawExcursion(ahead, 0.0, 0.0), 5.0 * M_PI / 180.0);
  const pg::Plan side = pg::PlanPivotSequence(kBox, start, {0.68, 0.15, 0.0}, Options());
  ASSERT_TRUE(side.ok) << side.reason;
  EXPECT_GT(og::YawExcursion(side, 0.0, 0.0), 20.0 * M_PI / 180.0);
  pg::PlannerOptions wide = Options();
  wide.position_tolerance_m = 0.06;  // goal-turn-in-place's
  const pg::Plan turn = pg::PlanPivotSequence(kBox, start, {0.38, 0.0, 0.5236}, wide);
  ASSERT_TRUE(turn.ok) << turn.reason;
  EXPECT_LT(og::YawExcursion(turn, 0.0, 0.5236), 1e-9);
  EXPECT_LT(og::YawExcursion(turn, 0.5236, 0.0), 1e-9);  // either order
  // Measured from the goal's start: a replan of a turned box is off-axis from its first step.
  const pg::Plan back = pg::PlanPivotSequence(kBox, {0.6, 0.15, 0.4}, {0.68, 0.15, 0.0}, Options());
  ASSERT_TRUE(back.ok) << back.reason;
  EXPECT_GT(og::YawExcursion(back, 0.0, 0.0), 0.2);
}

// Stepping to another stance before the cycle: the steps come first and reach that stance, the
// cycle's own steps then follow from there; ReachStances keep the robot's distance behind the
// box and centre it, turned in turn_rad steps.
TEST(PlanCycle, APreStanceIsSteppedToBeforeTheFirstPrimitive) {
  const pg::FloorPose start{0.38, 0.0, 0.0}, target{0.88, 0.0, 0.0};
  const pg::Plan plan = pg::PlanPivotSequence(kBox, start, target, Options());
  ASSERT_TRUE(plan.ok) << plan.reason;
  const og::Stance robot{0.0, 0.0, 0.0};
  const std::vector<og::Stance> stances = og::ReachStances(start, robot, 0.1);
  ASSERT_EQ(stances.size(), 5u);
  for (const og::Stance& s : stances) {
    const pg::FloorPose b = og::BoxInStance(start, s);
    EXPECT_NEAR(b.x, 0.38, 1e-12);
    EXPECT_NEAR(b.y, 0.0, 1e-12);
  }
  EXPECT_NEAR(stances[1].yaw, -0.1, 1e-12);
  EXPECT_NEAR(stances[4].yaw, 0.2, 1e-12);

  const og::Stance pre = stances[1];
  const og::Cycle plain = og::MakeCycle(kBox, plan, robot, Options());
  const og::Cycle first = og::MakeCycle(kBox, plan, robot, Options(), 2, false, &pre);
  ASSERT_FALSE(first.items.empty());
  EXPECT_EQ(first.items[0].type, pg::StepType::kStep);
  EXPECT_GT(first.robot_steps, plain.robot_steps);
  EXPECT_EQ(first.primitives, plain.primitives);
  EXPECT_NEAR(first.predicted_final.x, plain.predicted_final.x, 1e-12);  // the box's plan is kept
  double turn = 0.0;
  std::size_t i = 0;
  for (; i < first.items.size() && first.items[i].type == pg::StepType::kStep; ++i) turn += first.items[i].turn_rad;
  EXPECT_NEAR(turn, -0.1, 1e-9);
  EXPECT_EQ(first.items[i].type, pg::StepType::kIncline);

  const std::vector<pg::PivotStep> manip = og::CycleManipulation(plan, 2);
  EXPECT_EQ(manip.size(), 6u);  // two primitives of three items, no steps
  for (const pg::PivotStep& s : manip) EXPECT_NE(s.type, pg::StepType::kStep);
}
