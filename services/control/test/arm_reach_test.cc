// ArmReachEvaluator: the whole-body IK's pad-normal error along planned pivot cycles.
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "pivot/control/arm_reach.h"
#include "test_common.h"

namespace pivot::control {
namespace {

namespace pg = pivot::pivot_geometry;
using pg::Vertex;

const pg::BoxGeometry kPaperBox(0.2, 0.35, 1.2);
constexpr double kIncline = 5.0 * M_PI / 180.0;

pg::PivotStep Incline(Vertex v, double angle) {
  const Eigen::Vector3d axis = v == Vertex::kNearRight ? Eigen::Vector3d(3, -1, 0) : Eigen::Vector3d(3, 1, 0);
  return pg::PivotStep::Incline(v, axis, angle, 1.0);
}

// The last cycle of goal-lateral (noise seed 8, 25 Dec): two clockwise primitives bring the box
// from 0.204 rad back to 0 while the robot, 0.29 rad, still faces where the walk went.
std::vector<pg::PivotStep> LastLateralCycle() {
  return {Incline(Vertex::kNearRight, kIncline), pg::PivotStep::Rotate(Vertex::kNearRight, -0.0642, 1.0),
          Incline(Vertex::kNearRight, -kIncline), Incline(Vertex::kNearLeft, -kIncline),
          pg::PivotStep::Rotate(Vertex::kNearLeft, -0.1389, 1.59), Incline(Vertex::kNearLeft, kIncline)};
}

// The box's resting pose in a stance's mid-feet frame.
pg::FloorPose InStance(const pg::FloorPose& box, double x, double y, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double dx = box.x - x, dy = box.y - y;
  return pg::FloorPose{c * dx + s * dy, -s * dx + c * dy, box.yaw - yaw};
}

TEST(ArmReach, FacingTheTurnedBoxKeepsTheRightPadOnItsFace) {
  ArmReachEvaluator eval(testing::TheModel(), ArmReachOptions());
  const pg::FloorPose box{0.6912, 0.1689, 0.2036};
  // Where that robot stood (its waist), and the stance turned 0.15 rad towards the box's yaw
  // range, 0.38 m behind its centre.
  const ArmReachResult as_was = eval.Evaluate(kPaperBox, InStance(box, 0.342, 0.055, 0.2896), LastLateralCycle());
  const double yaw = 0.2896 - 0.15;
  const ArmReachResult turned = eval.Evaluate(
      kPaperBox, InStance(box, box.x - 0.38 * std::cos(yaw), box.y - 0.38 * std::sin(yaw), yaw), LastLateralCycle());
  ASSERT_TRUE(as_was.ok) << as_was.error;
  ASSERT_TRUE(turned.ok) << turned.error;
  std::printf("last lateral cycle: pad normal error right %.3f left %.3f as it stood, %.3f / %.3f turned\n",
              as_was.max_normal_error[0], as_was.max_normal_error[1], turned.max_normal_error[0],
              turned.max_normal_error[1]);
  // As it stood the right shoulder roll is at its limit and the pad turns ~0.3 rad off the
  // face (0.29 rad measured in Bullet); turned, neither pad is beyond 0.2 rad.
  EXPECT_GT(as_was.max_normal_error[0], 0.25);
  EXPECT_LT(turned.worst(), 0.2);
  EXPECT_LT(turned.worst(), as_was.worst() - 0.1);
  // A search gives up on a candidate once it is worse than the best so far.
  const ArmReachResult cut = eval.Evaluate(kPaperBox, InStance(box, 0.342, 0.055, 0.2896), LastLateralCycle(), 0.2);
  EXPECT_TRUE(cut.ok);
  EXPECT_TRUE(cut.gave_up);
  EXPECT_GT(cut.worst(), 0.2);
  EXPECT_FALSE(turned.gave_up);
}

TEST(ArmReach, CoarseStepsAgreeWithTheControllersFiveMillisecondStep) {
  ArmReachOptions fine;
  fine.sample_dt = 0.005;
  fine.iterations = 1;
  ArmReachEvaluator coarse_eval(testing::TheModel(), ArmReachOptions());
  ArmReachEvaluator fine_eval(testing::TheModel(), fine);
  const pg::FloorPose box{0.38, 0.0, 0.0};
  const ArmReachResult c = coarse_eval.Evaluate(kPaperBox, box, pg::PaperTable2Sequence());
  const ArmReachResult f = fine_eval.Evaluate(kPaperBox, box, pg::PaperTable2Sequence());
  ASSERT_TRUE(c.ok) << c.error;
  ASSERT_TRUE(f.ok) << f.error;
  std::printf("Table 2 from the paper's stance: pad normal error right %.3f left %.3f (5 ms steps: %.3f / %.3f)\n",
              c.max_normal_error[0], c.max_normal_error[1], f.max_normal_error[0], f.max_normal_error[1]);
  for (int h = 0; h < 2; ++h) {
    EXPECT_NEAR(c.max_normal_error[h], f.max_normal_error[h], 0.03) << "hand " << h;
    EXPECT_LT(c.max_position_error[h], 0.01) << "hand " << h;
  }
  // Repeatable: the evaluator resets its IK on every call.
  const ArmReachResult again = coarse_eval.Evaluate(kPaperBox, box, pg::PaperTable2Sequence());
  EXPECT_EQ(again.max_normal_error[0], c.max_normal_error[0]);
  EXPECT_EQ(again.max_normal_error[1], c.max_normal_error[1]);
}

TEST(ArmReach, RefusesBadOptionsAndInvalidSequences) {
  ArmReachOptions o;
  o.sample_dt = 0.5;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("sample_dt"), std::string::npos) << why;
  EXPECT_THROW(ArmReachEvaluator(testing::TheModel(), o), std::invalid_argument);

  ArmReachEvaluator eval(testing::TheModel(), ArmReachOptions());
  // A rotation with the box flat is no pivot.
  const ArmReachResult r =
      eval.Evaluate(kPaperBox, pg::FloorPose{0.38, 0.0, 0.0}, {pg::PivotStep::Rotate(Vertex::kNearRight, 0.2, 1.0)});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("rotate"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace pivot::control
