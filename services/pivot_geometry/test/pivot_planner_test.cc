#include <array>
#include <cmath>

#include <gtest/gtest.h>

#include "pivot/pivot_geometry/pivot_motion.h"
#include "pivot/pivot_geometry/pivot_planner.h"

namespace pivot::pivot_geometry {
namespace {

constexpr double kDeg = M_PI / 180.0;

BoxGeometry PaperBox() { return BoxGeometry(0.2, 0.35, 1.2); }

FloorPose Compose(const FloorPose& a, double dx, double dy, double dyaw) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return FloorPose{a.x + c * dx - s * dy, a.y + s * dx + c * dy, WrapAngle(a.yaw + dyaw)};
}

// Checks a plan independently of the planner's internals: re-predicts it, checks the bounds,
// the primitive structure and the stepping rule.
void CheckPlan(const BoxGeometry& box, const Plan& plan, const PlannerOptions& o) {
  ASSERT_TRUE(plan.ok) << plan.reason;
  EXPECT_EQ(plan.status, PlanStatus::kOk);
  const SequencePrediction pred = PredictSequence(box, plan.initial, plan.steps);
  ASSERT_TRUE(pred.ok) << pred.error;
  EXPECT_NEAR(pred.final_pose.x, plan.predicted_final.x, 1e-12);
  EXPECT_NEAR(pred.final_pose.y, plan.predicted_final.y, 1e-12);
  const double pos_err =
      std::hypot(pred.final_pose.x - plan.target.x, pred.final_pose.y - plan.target.y);
  const double yaw_err = std::abs(WrapAngle(pred.final_pose.yaw - plan.target.yaw));
  EXPECT_LE(pos_err, 0.02);
  EXPECT_LE(yaw_err, 0.05);
  // The planner aims well inside the tolerance (10 %), not at its edge.
  EXPECT_LE(pos_err, 0.1 * o.position_tolerance_m);
  EXPECT_LE(yaw_err, 0.1 * o.yaw_tolerance_rad);

  // Structure: incline, rotate, incline back on near vertices; bounded angles; steps only
  // between primitives and only once the box moved more than D since the last step.
  const auto& segs = pred.trajectory.segments();
  // Robot stance, integrated from the step items alone.
  Eigen::Vector2d robot(plan.initial.x + std::cos(plan.initial.yaw) * o.robot_offset_x_m -
                            std::sin(plan.initial.yaw) * o.robot_offset_y_m,
                        plan.initial.y + std::sin(plan.initial.yaw) * o.robot_offset_x_m +
                            std::cos(plan.initial.yaw) * o.robot_offset_y_m);
  double robot_yaw = plan.initial.yaw;
  FloorPose at_last_step = plan.initial;
  // The paper's displacement (footprint centre) since the last step, or the box yaw off the
  // robot's heading.
  auto needs_step = [&](const FloorPose& now) {
    return std::hypot(now.x - at_last_step.x, now.y - at_last_step.y) >
               o.step_trigger_distance_m ||
           std::abs(WrapAngle(now.yaw - robot_yaw)) > o.step_trigger_yaw_rad;
  };
  int primitives = 0;
  bool prev_was_step = false;
  bool far_vertex = false;
  for (size_t i = 0; i < segs.size();) {
    const PivotStep& s = segs[i].step;
    if (s.type == StepType::kStep) {
      // A run of step items starts only after the box moved more than D.
      if (!prev_was_step) {
        EXPECT_TRUE(needs_step(segs[i].start.rest));
      }
      EXPECT_LE(std::abs(s.distance_m), o.max_step_length_m + 1e-12);
      EXPECT_LE(std::abs(s.lateral_m), o.max_step_length_m + 1e-12);
      EXPECT_LE(std::abs(s.turn_rad), o.max_step_turn_rad + 1e-12);
      at_last_step = segs[i].start.rest;
      robot += Eigen::Rotation2Dd(robot_yaw) * Eigen::Vector2d(s.distance_m, s.lateral_m);
      robot_yaw += s.turn_rad;
      prev_was_step = true;
      ++i;
      continue;
    }
    prev_was_step = false;
    ASSERT_LE(i + 3, segs.size());
    const Vertex v = s.vertex;
    // Far vertices only in the step-free turns in place (far_vertex_turns).
    const bool far = v == Vertex::kFarRight || v == Vertex::kFarLeft;
    if (far) far_vertex = true;
    EXPECT_TRUE(!far || o.far_vertex_turns);
    EXPECT_EQ(segs[i].step.type, StepType::kIncline);
    EXPECT_EQ(segs[i + 1].step.type, StepType::kRotate);
    EXPECT_EQ(segs[i + 2].step.type, StepType::kIncline);
    EXPECT_EQ(segs[i + 1].step.vertex, v);
    EXPECT_EQ(segs[i + 2].step.vertex, v);
    const double alpha = far ? o.far_incline_angle_rad : o.incline_angle_rad;
    EXPECT_NEAR(std::abs(segs[i].step.angle_rad), alpha, 1e-12);
    EXPECT_LE(std::abs(segs[i + 1].step.angle_rad), o.max_rotate_rad + 1e-12);
    EXPECT_GE(std::abs(segs[i + 1].step.angle_rad), o.min_rotate_rad * 0.999);
    ++primitives;
    i += 3;
  }
  EXPECT_EQ(primitives, plan.summary.primitives);
  EXPECT_EQ(pred.robot_steps, plan.summary.robot_steps);
  if (far_vertex) {
    // A turn in place has no step items: the controller's follow step turns the robot after it.
    EXPECT_EQ(plan.summary.robot_steps, 0);
    EXPECT_NEAR(plan.summary.duration_s, pred.trajectory.duration(), 1e-9);
    return;
  }
  // At the end the box has not run away from the robot by more than D.
  EXPECT_FALSE(needs_step(pred.final_pose));
  // The robot is still behind the box, about robot_offset away, facing it.
  const Eigen::Vector2d to_box =
      Eigen::Rotation2Dd(-robot_yaw) *
      (Eigen::Vector2d(pred.final_pose.x, pred.final_pose.y) - robot);
  EXPECT_NEAR(to_box.x(), -o.robot_offset_x_m, 0.1);
  EXPECT_NEAR(to_box.y(), -o.robot_offset_y_m, 0.1);
  EXPECT_LE(std::abs(WrapAngle(pred.final_pose.yaw - robot_yaw)), o.step_trigger_yaw_rad + 1e-9);
  EXPECT_NEAR(plan.summary.duration_s, pred.trajectory.duration(), 1e-9);
}

struct Goal {
  FloorPose start;
  double dx, dy, dyaw;  // relative to start, in the start box frame
};

void PrintTo(const Goal& g, std::ostream* os) {
  *os << "start (" << g.start.x << ", " << g.start.y << ", " << g.start.yaw << ") move (" << g.dx
      << ", " << g.dy << ", " << g.dyaw << ")";
}

class PlannerReaches : public ::testing::TestWithParam<Goal> {};

TEST_P(PlannerReaches, WithinTolerance) {
  const BoxGeometry box = PaperBox();
  const Goal g = GetParam();
  const FloorPose target = Compose(g.start, g.dx, g.dy, g.dyaw);
  const PlannerOptions o;
  const Plan plan = PlanPivotSequence(box, g.start, target, o);
  CheckPlan(box, plan, o);
  if (std::hypot(g.dx, g.dy) >= 0.2) {
    EXPECT_GE(plan.summary.robot_steps, 1);
  }
}

INSTANTIATE_TEST_SUITE_P(
    PivotGeometryPlanner, PlannerReaches,
    ::testing::Values(Goal{FloorPose{0.4, 0.0, 0.0}, 0.3, 0.0, 0.0},
                      Goal{FloorPose{0.4, 0.0, 0.0}, 0.2, 0.05, 0.2},
                      Goal{FloorPose{0.4, 0.0, 0.0}, 0.0, 0.0, 0.5},
                      Goal{FloorPose{0.4, 0.0, 0.0}, 0.0, 0.0, -0.5},
                      Goal{FloorPose{0.4, 0.0, 0.0}, 0.0906, -0.0119, 0.0},
                      Goal{FloorPose{0.4, 0.0, 0.0}, 1.0, 0.0, 0.0},
                      Goal{FloorPose{0.4, 0.0, 0.0}, 0.5, -0.2, -0.4},
                      Goal{FloorPose{0.4, 0.0, 0.0}, 0.0, 0.3, 0.0},
                      Goal{FloorPose{0.4, 0.0, 0.0}, 0.05, 0.0, 0.0},
                      Goal{FloorPose{0.4, 0.0, 0.0}, 0.4, 0.0, 3.0},
                      Goal{FloorPose{1.0, -0.5, 2.0}, 0.6, 0.1, -0.3},
                      Goal{FloorPose{-0.3, 0.2, -2.9}, 0.3, -0.05, 0.8}));

TEST(PivotGeometryPlanner, Table2LikeGoalUsesFewPrimitives) {
  const BoxGeometry box = PaperBox();
  const FloorPose start{0.4, 0.0, 0.0};
  const Plan plan = PlanPivotSequence(box, start, Compose(start, 0.0906, -0.0119, 0.0));
  ASSERT_TRUE(plan.ok) << plan.reason;
  EXPECT_LE(plan.summary.primitives, 3);
}

TEST(PivotGeometryPlanner, OtherBoxSizes) {
  const PlannerOptions o;
  for (const BoxGeometry& box : {BoxGeometry(0.6, 0.4, 0.8), BoxGeometry(0.3, 0.8, 1.0)}) {
    const FloorPose start{0.5, 0.1, -0.2};
    using Move = std::array<double, 3>;
    for (const Move& m : {Move{0.8, 0.0, 0.0}, Move{0.3, -0.3, 0.6}, Move{0.0, 0.0, -1.0}}) {
      SCOPED_TRACE(::testing::Message() << "box " << box.dx() << "x" << box.dy() << " move "
                                        << m[0] << "," << m[1] << "," << m[2]);
      CheckPlan(box, PlanPivotSequence(box, start, Compose(start, m[0], m[1], m[2]), o), o);
    }
  }
}

// A turn in place drifts the box sideways by half its depth times the turn (first order), so
// with a tolerance wider than that the planner takes the two-primitive turn: first about the
// near vertex whose rotation moves the box away from the robot, no step items (the
// controller's follow step moves the robot). With the default 2 cm it does not.
TEST(PivotGeometryPlanner, TurnInPlaceWithAWideToleranceIsTwoPrimitivesAwayFromTheRobot) {
  const BoxGeometry box = PaperBox();
  const FloorPose start{0.38, 0.0, 0.0};
  for (const double turn : {30.0 * kDeg, -30.0 * kDeg, 20.0 * kDeg}) {
    SCOPED_TRACE(::testing::Message() << "turn " << turn / kDeg << " deg");
    PlannerOptions o;
    o.position_tolerance_m = 0.06;
    const Plan plan = PlanPivotSequence(box, start, Compose(start, 0.0, 0.0, turn), o);
    ASSERT_TRUE(plan.ok) << plan.reason;
    EXPECT_EQ(plan.summary.primitives, 2);
    EXPECT_EQ(plan.summary.robot_steps, 0);
    ASSERT_EQ(plan.steps.size(), 6u);
    const Vertex away = turn > 0.0 ? Vertex::kNearLeft : Vertex::kNearRight;
    EXPECT_EQ(plan.steps[1].type, StepType::kRotate);
    EXPECT_EQ(plan.steps[1].vertex, away);
    const Vertex other = away == Vertex::kNearLeft ? Vertex::kNearRight : Vertex::kNearLeft;
    EXPECT_EQ(plan.steps[4].vertex, other);
    EXPECT_GT(plan.steps[1].angle_rad * turn, 0.0);
    EXPECT_GT(plan.steps[4].angle_rad * turn, 0.0);
    const SequencePrediction pred = PredictSequence(box, start, plan.steps);
    ASSERT_TRUE(pred.ok) << pred.error;
    const double drift = std::hypot(pred.final_pose.x - start.x, pred.final_pose.y - start.y);
    // All but 18 mm of the tolerance, and the drift is the physics: about dx/2 * turn.
    EXPECT_LE(drift, 0.06 - 0.018 + 1e-9);
    EXPECT_NEAR(drift, 0.5 * box.dx() * std::abs(turn), 0.015);
    EXPECT_LE(std::abs(WrapAngle(pred.final_pose.yaw - turn)), 0.05);
  }
  const Plan tight = PlanPivotSequence(box, start, Compose(start, 0.0, 0.0, 30.0 * kDeg));
  ASSERT_TRUE(tight.ok) << tight.reason;
  EXPECT_GT(tight.summary.primitives, 2);
}

// With the default 2 cm a turn in place is near - far - near: a quarter of the turn about the
// near vertex that moves the box away from the robot, half about the far vertex diagonal to it
// (whose drift cancels the near ones'), a quarter about the near one again; the far incline is
// far_incline_angle_rad and lifts the box onto that vertex. Without far_vertex_turns the planner
// falls back to a longer near-vertex manoeuvre.
TEST(PivotGeometryPlanner, TurnInPlaceWithTheDefaultToleranceIsNearFarNear) {
  const BoxGeometry box = PaperBox();
  const FloorPose start{0.38, 0.0, 0.0};
  for (const double turn : {30.0 * kDeg, -30.0 * kDeg, 20.0 * kDeg, -12.0 * kDeg, 6.0 * kDeg, -4.0 * kDeg}) {
    SCOPED_TRACE(::testing::Message() << "turn " << turn / kDeg << " deg");
    const PlannerOptions o;
    const FloorPose target = Compose(start, 0.0, 0.0, turn);
    const Plan plan = PlanPivotSequence(box, start, target, o);
    CheckPlan(box, plan, o);
    ASSERT_EQ(plan.summary.primitives, 3);
    ASSERT_EQ(plan.steps.size(), 9u);
    const Vertex near = turn > 0.0 ? Vertex::kNearLeft : Vertex::kNearRight;
    const Vertex far = turn > 0.0 ? Vertex::kFarRight : Vertex::kFarLeft;
    EXPECT_EQ(plan.steps[1].vertex, near);
    EXPECT_EQ(plan.steps[4].vertex, far);
    EXPECT_EQ(plan.steps[7].vertex, near);
    for (int k : {1, 4, 7}) EXPECT_GT(plan.steps[static_cast<size_t>(k)].angle_rad * turn, 0.0);
    EXPECT_NEAR(plan.steps[4].angle_rad, 0.5 * turn, 0.1 * std::abs(turn));
    EXPECT_NEAR(std::abs(plan.steps[3].angle_rad), o.far_incline_angle_rad, 1e-12);
    EXPECT_EQ(LiftingSign(box, far, plan.steps[3].axis) * plan.steps[3].angle_rad > 0.0, true);
    EXPECT_LE(plan.summary.position_error_m, 0.1 * o.position_tolerance_m);
    EXPECT_LE(plan.summary.yaw_error_rad, 0.1 * o.yaw_tolerance_rad);

    PlannerOptions near_only;
    near_only.far_vertex_turns = false;
    const Plan fallback = PlanPivotSequence(box, start, target, near_only);
    ASSERT_TRUE(fallback.ok) << fallback.reason;
    for (const PivotStep& st : fallback.steps) {
      EXPECT_TRUE(st.type == StepType::kStep || st.vertex == Vertex::kNearRight ||
                  st.vertex == Vertex::kNearLeft);
    }
    EXPECT_GT(fallback.summary.duration_s, plan.summary.duration_s);
  }
}

// The closed loop's last replan of a walk: the box already within the position tolerance of
// the target but 8 deg off its yaw (goal-lateral, noise seed 3). Near vertices alone would walk
// it forward past the target (that run's next replan was then refused as behind the box); near
// - far - near turns it where it stands.
TEST(PivotGeometryPlanner, SmallTurnLeftAtTheEndOfAWalkIsNearFarNear) {
  const BoxGeometry box = PaperBox();
  const FloorPose start{0.695, 0.144, 0.139};
  const FloorPose target{0.68, 0.15, 0.0};
  const PlannerOptions o;
  const Plan plan = PlanPivotSequence(box, start, target, o);
  CheckPlan(box, plan, o);
  bool far = false;
  for (const PivotStep& st : plan.steps) {
    far = far || st.vertex == Vertex::kFarLeft || st.vertex == Vertex::kFarRight;
  }
  EXPECT_TRUE(far);
  EXPECT_LE(plan.summary.position_error_m, 0.1 * o.position_tolerance_m);
  EXPECT_LE(plan.summary.yaw_error_rad, 0.1 * o.yaw_tolerance_rad);
}

TEST(PivotGeometryPlanner, TrivialGoalNeedsNoSteps) {
  const BoxGeometry box = PaperBox();
  const FloorPose start{0.4, 0.1, 0.2};
  const Plan plan = PlanPivotSequence(box, start, Compose(start, 0.001, 0.0, 0.001));
  ASSERT_TRUE(plan.ok) << plan.reason;
  EXPECT_TRUE(plan.steps.empty());
}

TEST(PivotGeometryPlanner, TighterAngleBoundsStillReach) {
  const BoxGeometry box = PaperBox();
  PlannerOptions o;
  o.max_rotate_rad = 8.0 * kDeg;
  o.incline_angle_rad = 8.0 * kDeg;
  const FloorPose start{0.4, 0.0, 0.0};
  const Plan plan = PlanPivotSequence(box, start, Compose(start, 0.3, 0.1, 0.3), o);
  CheckPlan(box, plan, o);
}

// The closed loop's last cycle of goal-lateral (Bullet, 24 Dec): the box 2 cm past the target
// and 6.7 deg to turn back. A turn about the trailing near vertex (near_left for a clockwise
// turn) takes the near face back; the near-vertex gait cannot walk back, so it is that one
// primitive.
TEST(PivotGeometryPlanner, AFinishingTurnMayTakeTheNearFaceBack) {
  const BoxGeometry box = PaperBox();
  const FloorPose start{0.701, 0.157, 0.117}, target{0.68, 0.15, 0.0};
  const Plan plan = PlanPivotSequence(box, start, target, PlannerOptions());
  ASSERT_TRUE(plan.ok) << plan.reason;
  EXPECT_EQ(plan.summary.primitives, 1);
  const SequencePrediction pred = PredictSequence(box, start, plan.steps);
  ASSERT_TRUE(pred.ok) << pred.error;
  for (const PivotStep& s : plan.steps) {
    if (s.type == StepType::kRotate) {
      EXPECT_EQ(s.vertex, Vertex::kNearLeft);
    }
  }
  EXPECT_LE(std::hypot(pred.final_pose.x - target.x, pred.final_pose.y - target.y), 0.5 * 0.02);
  EXPECT_LE(std::abs(pred.final_pose.yaw - target.yaw), 0.5 * 0.05);
  // As far back without the turn is a backward walk: refused.
  const Plan back = PlanPivotSequence(box, start, FloorPose{0.68, 0.15, 0.117}, PlannerOptions());
  EXPECT_FALSE(back.ok);
  EXPECT_EQ(back.status, PlanStatus::kBehind) << back.reason;
}

TEST(PivotGeometryPlanner, RefusesBadInputsWithReasons) {
  const BoxGeometry box = PaperBox();
  const FloorPose start{0.4, 0.0, 0.0};
  struct Case {
    const char* what;
    FloorPose initial, target;
    PlannerOptions options;
    PlanStatus status;
  };
  PlannerOptions bad_options;
  bad_options.max_rotate_rad = -1.0;
  PlannerOptions nan_options;
  nan_options.position_tolerance_m = std::nan("");
  PlannerOptions few;
  few.max_primitives = 3;
  const std::vector<Case> cases = {
      {"nan target", start, FloorPose{std::nan(""), 0, 0}, PlannerOptions(),
       PlanStatus::kInvalidInput},
      {"inf initial", FloorPose{0, INFINITY, 0}, start, PlannerOptions(),
       PlanStatus::kInvalidInput},
      {"backward", start, Compose(start, -0.3, 0.0, 0.0), PlannerOptions(), PlanStatus::kBehind},
      {"behind-left", start, Compose(start, -0.05, 0.4, 0.0), PlannerOptions(),
       PlanStatus::kBehind},
      {"too far", start, Compose(start, 10.0, 0.0, 0.0), PlannerOptions(), PlanStatus::kTooFar},
      {"too many primitives", start, Compose(start, 1.0, 0.0, 0.0), few, PlanStatus::kTooFar},
      {"bad options", start, Compose(start, 0.3, 0.0, 0.0), bad_options,
       PlanStatus::kInvalidOptions},
      {"nan options", start, Compose(start, 0.3, 0.0, 0.0), nan_options,
       PlanStatus::kInvalidOptions},
  };
  for (const Case& c : cases) {
    const Plan plan = PlanPivotSequence(box, c.initial, c.target, c.options);
    EXPECT_FALSE(plan.ok) << c.what;
    EXPECT_EQ(plan.status, c.status) << c.what << ": " << PlanStatusName(plan.status) << " "
                                     << plan.reason;
    EXPECT_FALSE(plan.reason.empty()) << c.what;
    EXPECT_TRUE(plan.steps.empty()) << c.what;
  }
}

TEST(PivotGeometryPlanner, OptionsValidation) {
  std::string why;
  EXPECT_TRUE(PlannerOptions().IsValid(&why)) << why;
  PlannerOptions o;
  o.min_rotate_rad = o.max_rotate_rad;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("min_rotate_rad"), std::string::npos);
  o = PlannerOptions();
  o.step_trigger_distance_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("step_trigger_distance_m"), std::string::npos);
  EXPECT_TRUE(SequenceOptions().IsValid(&why));
}

}  // namespace
}  // namespace pivot::pivot_geometry
