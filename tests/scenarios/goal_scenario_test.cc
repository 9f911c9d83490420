// Goal scenes end to end (issue "operator gateway"): `pivot scenario` starts the mesh
// (hrp2_gateway in lockstep, pivot_control, pivot_estimator, operator_gateway) on a private
// domain, sends each goal of the scene with `pivot move`, records and scores it. The errors
// asserted are the simulator's truth against the goal, not what the gateway believes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pivot/testing/scene_run.h"

namespace {

using nlohmann::json;

using pivot::testing::SceneRun;

SceneRun RunGoalScene(const std::string& scene, int domain) {
  return pivot::testing::RunScene(scene, domain, std::chrono::minutes(10), {"--no-plots"});
}

// summary.json of a goal scene: it ran to the end, nothing fell (robot or box), `n` goals scored.
const json& GoalsOf(const SceneRun& r, std::size_t n) {
  static const json none;
  EXPECT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.summary.value("fell", true), false);
  // The goal errors are taken when the goal ends; the box must still stand after the release.
  const json tilt = r.summary.is_object() ? r.summary.value("/box/final_tilt_rad"_json_pointer, json()) : json();
  EXPECT_TRUE(tilt.is_number() && tilt.get<double>() <= 0.1) << "the box does not stand upright at the end: " << tilt;
  // Only the pads touch the box: every wrench the controller and the estimator see is theirs.
  const json body = r.summary.is_object() ? r.summary.value("/box/max_body_contact_n"_json_pointer, json()) : json();
  EXPECT_TRUE(body.is_number() && body.get<double>() <= 1.0)
      << "robot links no force sensor sees pushed on the box: " << body << " N, "
      << (r.summary.is_object() ? r.summary.value("/box/body_contact_link"_json_pointer, json()) : json());
  const json& goals = r.summary.is_object() && r.summary.contains("goals") ? r.summary["goals"] : none;
  EXPECT_TRUE(goals.is_array() && goals.size() == n) << goals;
  return goals;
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
  const json& goals = GoalsOf(r, 1);
  if (goals.size() != 1) return;
  ExpectSucceededWithinTolerance(goals[0]);
}

// A second goal starts from where the first left the box (and the robot). The second goal goes
// out on the sim clock of the first one's last plan's end (pivot scenario), so the scene repeats:
// until 2026-12-19 it went out when the runner happened to see the first end, and one of those
// realisations faulted a grasp (3 SUCCEEDED, 1 ABORTED), so the case was DISABLED_.
TEST(GoalScenarioTest, TwoGoalsInARowBothSucceed) {
  const SceneRun r = RunGoalScene("goal-two-in-a-row", 46);
  const json& goals = GoalsOf(r, 2);
  if (goals.size() != 2) return;
  ExpectSucceededWithinTolerance(goals[0]);
  ExpectSucceededWithinTolerance(goals[1]);
}

// Preemption (DESIGN §3): a second goal arrives mid-primitive of the first one's first cycle.
// The first ends CANCELED; its cycle sets the box down, and the second runs from there.
TEST(GoalScenarioTest, ASecondGoalPreemptsTheFirstAndSucceeds) {
  const SceneRun r = RunGoalScene("goal-preempt", 48);
  const json& goals = GoalsOf(r, 2);
  if (goals.size() != 2) return;
  EXPECT_EQ(goals[0].value("status", ""), "CANCELED") << goals[0];
  ExpectSucceededWithinTolerance(goals[1]);
}

// +30 deg of yaw in place with the default tolerances (0.02 m, 0.05 rad): near_left - far_right -
// near_left (deploy/scenarios/goal-turn-in-place.yaml says why: near vertices alone drift the
// box 4-5 cm sideways). Truth, not the gateway's estimate.
TEST(GoalScenarioTest, ThirtyDegreesInPlaceSucceedsWithinTheGoalTolerance) {
  const SceneRun r = RunGoalScene("goal-turn-in-place", 58);
  const json& goals = GoalsOf(r, 1);
  if (goals.size() != 1) return;
  ExpectSucceededWithinTolerance(goals[0]);
}

// 0.3 m ahead and 0.15 m to the left, the default tolerances: the box heads about 27 deg off
// its start and target yaw, so the gateway replans after every primitive
// (ExecutiveOptions::off_axis_yaw_rad), and its last cycle is one turn about the trailing
// near vertex (pivot_geometry README, "Finishing turn").
TEST(GoalScenarioTest, ThirtyAheadAndFifteenLeftSucceedsWithinTheGoalTolerance) {
  const SceneRun r = RunGoalScene("goal-lateral", 59);
  const json& goals = GoalsOf(r, 1);
  if (goals.size() != 1) return;
  ExpectSucceededWithinTolerance(goals[0]);
}

// Bad goals are REJECTED with a reason and nothing moves; the good goal after them succeeds.
TEST(GoalScenarioTest, BadGoalsAreRejectedAndTheNextGoodGoalSucceeds) {
  const SceneRun r = RunGoalScene("goal-bad-then-good", 47);
  const json& goals = GoalsOf(r, 4);
  if (goals.size() != 4) return;
  const char* why[] = {"not a finite number", "within 3 m of the robot", "tolerance is negative"};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(goals[i].value("status", ""), "REJECTED") << goals[i];
    EXPECT_NE(goals[i].value("reason", "").find(why[i]), std::string::npos) << goals[i];
  }
  ExpectSucceededWithinTolerance(goals[3]);
}

}  // namespace
