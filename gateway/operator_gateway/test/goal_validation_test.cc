#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "pivot/operator_gateway/goal_validation.h"

namespace og = pivot::operator_gateway;
namespace pg = pivot::pivot_geometry;

namespace {

og::ValidationContext PaperScene(const std::set<std::string>* used = nullptr) {
  og::ValidationContext c;
  c.box_pose = pg::FloorPose{0.38, 0.0, 0.0};
  c.robot = pg::FloorPose{0.0, 0.0, 0.0};
  if (used) c.id_used = [used](const std::string& id) { return used->count(id) > 0; };
  return c;
}

og::GoalRequest Goal(const std::string& id, double x, double y, double yaw, double tol = 0.0,
                     double yaw_tol = 0.0) {
  og::GoalRequest g;
  g.goal_id = id;
  g.target = pg::FloorPose{x, y, yaw};
  g.position_tolerance = tol;
  g.yaw_tolerance = yaw_tol;
  return g;
}

og::ValidationResult Check(const og::GoalRequest& g, const og::ValidationContext& c = PaperScene()) {
  return og::ValidateGoal(g, og::GatewayModel(), c);
}

void ExpectRejected(const og::ValidationResult& r, const std::string& words) {
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find(words), std::string::npos) << "reason: " << r.reason;
}

}  // namespace

TEST(GoalValidation, HalfMetreAheadIsAcceptedWithDefaultTolerances) {
  const auto r = Check(Goal("g1", 0.88, 0.0, 0.0));
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_DOUBLE_EQ(r.position_tolerance, 0.02);
  EXPECT_DOUBLE_EQ(r.yaw_tolerance, 0.05);
  EXPECT_TRUE(r.plan.ok);
  EXPECT_GT(r.plan.summary.primitives, 2);
  EXPECT_LE(r.plan.summary.position_error_m, 0.02);
}

TEST(GoalValidation, ExplicitTolerancesAreKept) {
  const auto r = Check(Goal("g1", 0.68, 0.1, 0.2, 0.03, 0.1));
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_DOUBLE_EQ(r.position_tolerance, 0.03);
  EXPECT_DOUBLE_EQ(r.yaw_tolerance, 0.1);
}

TEST(GoalValidation, EmptyId) { ExpectRejected(Check(Goal("", 0.88, 0, 0)), "goal id is empty"); }

TEST(GoalValidation, TooLongId) {
  ExpectRejected(Check(Goal(std::string(65, 'a'), 0.88, 0, 0)), "longer than 64");
}

TEST(GoalValidation, DuplicateId) {
  const std::set<std::string> used = {"first"};
  ExpectRejected(Check(Goal("first", 0.88, 0, 0), PaperScene(&used)), "'first' was already used");
  EXPECT_TRUE(Check(Goal("second", 0.88, 0, 0), PaperScene(&used)).ok);
}

TEST(GoalValidation, NonFiniteNumbers) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  ExpectRejected(Check(Goal("a", nan, 0, 0)), "target x is not a finite number (NaN)");
  ExpectRejected(Check(Goal("a", 0.88, -inf, 0)), "target y is not a finite number (infinite)");
  ExpectRejected(Check(Goal("a", 0.88, 0, nan)), "target yaw is not a finite number");
  ExpectRejected(Check(Goal("a", 0.88, 0, 0, inf)), "position tolerance is not a finite number");
  ExpectRejected(Check(Goal("a", 0.88, 0, 0, 0, nan)), "yaw tolerance is not a finite number");
}

TEST(GoalValidation, NegativeTolerances) {
  ExpectRejected(Check(Goal("a", 0.88, 0, 0, -0.01)), "position tolerance is negative");
  ExpectRejected(Check(Goal("a", 0.88, 0, 0, 0, -0.1)), "yaw tolerance is negative");
}

TEST(GoalValidation, ImplausiblyLargeTolerancesAndAngles) {
  ExpectRejected(Check(Goal("a", 0.88, 0, 0, 20.0)), "larger than 0.5 m");
  ExpectRejected(Check(Goal("a", 0.88, 0, 0, 0, 45.0)), "radians, not degrees");
  ExpectRejected(Check(Goal("a", 0.88, 0, 1e6)), "not a plausible angle");
}

TEST(GoalValidation, OutsideTheReachableFloorArea) {
  const auto r = Check(Goal("far", 50.38, 0, 0));
  ExpectRejected(r, "reachable floor area");
  EXPECT_NE(r.reason.find("50.4 m from where the robot stands"), std::string::npos) << r.reason;
  // The area moves with the robot.
  auto c = PaperScene();
  c.robot = pg::FloorPose{48.0, 0.0, 0.0};
  c.box_pose = pg::FloorPose{48.38, 0.0, 0.0};
  EXPECT_TRUE(Check(Goal("far", 48.88, 0, 0), c).ok);
}

TEST(GoalValidation, BehindTheBoxIsRefusedWithThePlannersReason) {
  const auto r = Check(Goal("back", 0.0, 0.0, 0.0));
  ExpectRejected(r, "no pivot plan reaches the target");
  EXPECT_NE(r.reason.find("behind"), std::string::npos) << r.reason;
}

TEST(GoalValidation, TheCurrentPoseIsAValidGoal) {
  const auto r = Check(Goal("here", 0.38, 0.0, 0.0));
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_TRUE(r.plan.steps.empty());
}
