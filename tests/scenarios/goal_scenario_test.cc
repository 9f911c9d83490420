// Goal scenes end to end (issue "operator gateway"): `pivot scenario` starts the mesh
// (hrp2_gateway in lockstep, pivot_control, pivot_estimator, operator_gateway) on a private
// domain, sends each goal of the scene with `pivot move`, records and scores it. The errors
// asserted are the simulator's truth against the goal, not what the gateway believes.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "pivot/testing/subprocess.h"

namespace {

using nlohmann::json;

struct SceneRun {
  int exit_code = -1;
  std::string output;
  json summary;
};

SceneRun RunGoalScene(const std::string& scene, int domain) {
  const std::string out = pivot::testing::MakeTempDir("scenario-" + scene);
  SceneRun r;
  const auto res = pivot::testing::RunCommand(
      {"pivot", "scenario", pivot::testing::SourceDir() + "/deploy/scenarios/" + scene + ".yaml",
       "--out", out, "--domain", std::to_string(domain), "--no-plots"},
      {{"PIVOT_SOURCE_DIR", pivot::testing::SourceDir()}}, std::chrono::minutes(10));
  r.exit_code = res.exit_code;
  r.output = res.output;
  std::ifstream in(out + "/summary.json");
  if (in) r.summary = json::parse(in, nullptr, /*allow_exceptions=*/false);
  return r;
}

void ExpectSucceededWithinTolerance(const json& goal) {
  EXPECT_EQ(goal.value("status", ""), "SUCCEEDED") << goal;
  // The operator API's tolerances (0.02 m, 0.05 rad), on the simulator's truth.
  EXPECT_LE(goal.value("error_m", 1.0), 0.02) << goal;
  EXPECT_LE(goal.value("error_yaw_rad", 1.0), 0.05) << goal;
}

// The demo's job: "move the box 0.5 m straight ahead", about ten pivot cycles, each planned
// from the box pose the controller measures through the hands.
TEST(GoalScenarioTest, HalfAMetreAheadSucceedsWithinTheGoalTolerance) {
  const SceneRun r = RunGoalScene("goal-half-metre", 45);
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary.value("fell", true), false);
  const json& goals = r.summary["goals"];
  ASSERT_TRUE(goals.is_array() && goals.size() == 1) << goals;
  ExpectSucceededWithinTolerance(goals[0]);
}

// A second goal starts from where the first left the box (and the robot).
TEST(GoalScenarioTest, TwoGoalsInARowBothSucceed) {
  const SceneRun r = RunGoalScene("goal-two-in-a-row", 46);
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary.value("fell", true), false);
  const json& goals = r.summary["goals"];
  ASSERT_TRUE(goals.is_array() && goals.size() == 2) << goals;
  ExpectSucceededWithinTolerance(goals[0]);
  ExpectSucceededWithinTolerance(goals[1]);
}

// Preemption (DESIGN §3): a second goal arrives mid-primitive of the first one's first cycle.
// The first ends CANCELED; its cycle sets the box down, and the second runs from there.
TEST(GoalScenarioTest, ASecondGoalPreemptsTheFirstAndSucceeds) {
  const SceneRun r = RunGoalScene("goal-preempt", 48);
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary.value("fell", true), false);
  const json& goals = r.summary["goals"];
  ASSERT_TRUE(goals.is_array() && goals.size() == 2) << goals;
  EXPECT_EQ(goals[0].value("status", ""), "CANCELED") << goals[0];
  ExpectSucceededWithinTolerance(goals[1]);
}

// Bad goals are REJECTED with a reason and nothing moves; the good goal after them succeeds.
TEST(GoalScenarioTest, BadGoalsAreRejectedAndTheNextGoodGoalSucceeds) {
  const SceneRun r = RunGoalScene("goal-bad-then-good", 47);
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary.value("fell", true), false);
  const json& goals = r.summary["goals"];
  ASSERT_TRUE(goals.is_array() && goals.size() == 4) << goals;
  const char* why[] = {"not a finite number", "within 3 m of the robot", "tolerance is negative"};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(goals[i].value("status", ""), "REJECTED") << goals[i];
    EXPECT_NE(goals[i].value("reason", "").find(why[i]), std::string::npos) << goals[i];
  }
  ExpectSucceededWithinTolerance(goals[3]);
}

}  // namespace
