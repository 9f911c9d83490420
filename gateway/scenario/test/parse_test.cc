// Scenario file parsing: every key, the paper's defaults, errors with file:line:col naming the key,
// plan content that must load (NaN angles, unknown vertices), expect paths, ToPivotSteps.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "pivot/scenario/expectations.h"
#include "pivot/scenario/scenario.h"
#include "pivot/scenario/summary.h"

namespace pivot::scenario {
namespace {

// Parses `text` and returns the error message (fails the test if it parses).
std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, "t.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "parsed without error:\n" << text;
  return "";
}

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

TEST(ScenarioParse, DefaultsAreThePapers) {
  const ScenarioSpec s = ParseScenario("sequence: []\n", "dir/paper_default.yaml");
  EXPECT_EQ(s.name, "paper_default");
  EXPECT_EQ(s.source, "dir/paper_default.yaml");
  EXPECT_DOUBLE_EQ(s.box.size[0], 0.2);
  EXPECT_DOUBLE_EQ(s.box.size[1], 0.35);
  EXPECT_DOUBLE_EQ(s.box.size[2], 1.2);
  EXPECT_DOUBLE_EQ(s.box.mass, 3.0);
  EXPECT_DOUBLE_EQ(s.box.pose[0], 0.38);
  EXPECT_DOUBLE_EQ(s.box.pose[1], 0.0);
  EXPECT_DOUBLE_EQ(s.box.pose[2], 0.0);
  EXPECT_DOUBLE_EQ(s.box.friction, 0.5);
  EXPECT_DOUBLE_EQ(s.box.com_offset[0], 0.0);
  EXPECT_DOUBLE_EQ(s.box.com_offset[2], 0.0);
  EXPECT_DOUBLE_EQ(s.grasp.height, 0.62);
  EXPECT_DOUBLE_EQ(s.grasp.force, 25.0);
  EXPECT_DOUBLE_EQ(s.impedance.mass, 10.0);
  EXPECT_DOUBLE_EQ(s.impedance.damping, 300.0);
  EXPECT_EQ(s.mode, Mode::kLockstep);
  EXPECT_DOUBLE_EQ(s.time_limit_s, 60.0);
  EXPECT_DOUBLE_EQ(s.force_std, 0.5);
  EXPECT_TRUE(s.has_sequence);
  EXPECT_TRUE(s.sequence.empty());
  EXPECT_FALSE(s.has_goals);
  EXPECT_TRUE(s.expect.empty());
  // An empty map is a scenario with every default and no plan.
  const ScenarioSpec e = ParseScenario("{}", "x.yml");
  EXPECT_EQ(e.name, "x");
  EXPECT_FALSE(e.has_sequence);
}

TEST(ScenarioParse, EveryKey) {
  const std::string text = R"(name: table2
box:
  size: [0.25, 0.4, 1.0]
  mass: 4.5
  pose: [0.4, -0.05, 0.1]
  friction: 0.7
  com_offset: [0.01, -0.02, 0.03]
grasp: {height: 0.55, force: 20}
impedance: {mass: 8, damping: 250}
sequence:
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, angle_deg: -5, duration: 1, vertex: near_right}
  - {type: step, distance: 0.05}
  - {type: step, distance: 0.05, duration: 2.5}
mode: realtime
time_limit: 30
noise: {force_std: 0.0}
expect:
  fell: false
  box.displacement[0]: {min: 0.05, max: 0.1}
  box.error_vs_plan[1]: {abs_max: 0.01}
  goals[0].status: SUCCEEDED
  contact_force.right.settle_time_s: {max: 1.0}
  stepping.steps: 2
  scenario: "table2"
)";
  const ScenarioSpec s = ParseScenario(text, "t.yaml");
  EXPECT_EQ(s.name, "table2");
  EXPECT_DOUBLE_EQ(s.box.size[0], 0.25);
  EXPECT_DOUBLE_EQ(s.box.size[1], 0.4);
  EXPECT_DOUBLE_EQ(s.box.size[2], 1.0);
  EXPECT_DOUBLE_EQ(s.box.mass, 4.5);
  EXPECT_DOUBLE_EQ(s.box.pose[1], -0.05);
  EXPECT_DOUBLE_EQ(s.box.pose[2], 0.1);
  EXPECT_DOUBLE_EQ(s.box.friction, 0.7);
  EXPECT_DOUBLE_EQ(s.box.com_offset[1], -0.02);
  EXPECT_DOUBLE_EQ(s.grasp.height, 0.55);
  EXPECT_DOUBLE_EQ(s.grasp.force, 20.0);
  EXPECT_DOUBLE_EQ(s.impedance.mass, 8.0);
  EXPECT_DOUBLE_EQ(s.impedance.damping, 250.0);
  EXPECT_EQ(s.mode, Mode::kRealtime);
  EXPECT_DOUBLE_EQ(s.time_limit_s, 30.0);
  EXPECT_DOUBLE_EQ(s.force_std, 0.0);
  ASSERT_EQ(s.sequence.size(), 5u);
  EXPECT_EQ(s.sequence[0].type, SequenceItem::Type::kIncline);
  ASSERT_TRUE(s.sequence[0].axis.has_value());
  EXPECT_DOUBLE_EQ((*s.sequence[0].axis)[1], -1.0);
  EXPECT_DOUBLE_EQ(s.sequence[0].angle_deg, 5.0);
  EXPECT_EQ(s.sequence[0].vertex, "near_right");
  EXPECT_EQ(s.sequence[0].where.line, 11);
  EXPECT_EQ(s.sequence[1].type, SequenceItem::Type::kRotate);
  EXPECT_DOUBLE_EQ(s.sequence[1].duration_s, 3.0);
  EXPECT_FALSE(s.sequence[2].axis.has_value());
  EXPECT_EQ(s.sequence[3].type, SequenceItem::Type::kStep);
  EXPECT_DOUBLE_EQ(s.sequence[3].distance_m, 0.05);
  EXPECT_DOUBLE_EQ(s.sequence[3].duration_s, 0.0);
  EXPECT_DOUBLE_EQ(s.sequence[4].duration_s, 2.5);
  ASSERT_EQ(s.expect.size(), 7u);
  EXPECT_EQ(s.expect[0].path, "fell");
  EXPECT_EQ(s.expect[0].equals, false);
  EXPECT_EQ(s.expect[0].BoundText(), "== false");
  EXPECT_EQ(s.expect[1].BoundText(), "min 0.05, max 0.1");
  ASSERT_EQ(s.expect[1].elements.size(), 3u);
  EXPECT_EQ(s.expect[1].elements[1].key, "displacement");
  EXPECT_EQ(s.expect[1].elements[2].index, 0);
  EXPECT_EQ(s.expect[2].BoundText(), "abs_max 0.01");
  EXPECT_EQ(s.expect[3].equals, "SUCCEEDED");
  EXPECT_EQ(s.expect[3].BoundText(), "== \"SUCCEEDED\"");
  EXPECT_EQ(s.expect[5].equals, 2.0);
  EXPECT_EQ(s.expect[5].BoundText(), "== 2");
  EXPECT_EQ(s.expect[6].equals, "table2");
}

TEST(ScenarioParse, Goals) {
  const ScenarioSpec s = ParseScenario(R"(goals:
  - {target: [0.6, 0.1, 0.2], position_tolerance: 0.03, yaw_tolerance: 0.1}
  - target: [0.7, 0.0, -0.1]
)", "g.yaml");
  ASSERT_TRUE(s.has_goals);
  ASSERT_EQ(s.goals.size(), 2u);
  EXPECT_DOUBLE_EQ(s.goals[0].target[2], 0.2);
  EXPECT_DOUBLE_EQ(s.goals[0].position_tolerance, 0.03);
  EXPECT_DOUBLE_EQ(s.goals[0].yaw_tolerance, 0.1);
  EXPECT_DOUBLE_EQ(s.goals[1].position_tolerance, 0.0);  // 0 = the API default
  EXPECT_EQ(s.goals[1].where.line, 3);
  EXPECT_DOUBLE_EQ(s.goals[1].preempt_at, 0.0);  // 0 = after the one before ended
}

TEST(ScenarioParse, APreemptingGoalNamesItsSimTime) {
  const ScenarioSpec s = ParseScenario(
      "goals:\n  - {target: [0.88, 0, 0]}\n  - {target: [0.58, 0, 0], preempt_at: 12}\n", "g.yaml");
  ASSERT_EQ(s.goals.size(), 2u);
  EXPECT_DOUBLE_EQ(s.goals[1].preempt_at, 12.0);
  EXPECT_TRUE(StartsWith(ErrorOf("goals:\n  - {target: [1, 0, 0], preempt_at: 3}\n"),
                         "t.yaml:2:37: goals[0].preempt_at: the first goal has nothing to preempt"))
      << ErrorOf("goals:\n  - {target: [1, 0, 0], preempt_at: 3}\n");
  EXPECT_TRUE(StartsWith(ErrorOf("goals:\n  - {target: [1, 0, 0]}\n  - {target: [1, 0, 0], preempt_at: -1}\n"),
                         "t.yaml:3:37: goals[1].preempt_at: must be a sim time > 0 s"))
      << ErrorOf("goals:\n  - {target: [1, 0, 0]}\n  - {target: [1, 0, 0], preempt_at: -1}\n");
}

TEST(ScenarioParse, UnknownKeysAreErrorsWithLineAndColumn) {
  EXPECT_EQ(ErrorOf("name: a\ncolour: red\n"),
            "t.yaml:2:1: colour: unknown key (expected name, box, grasp, impedance, sequence, goals, "
            "mode, time_limit, noise or expect)");
  EXPECT_TRUE(StartsWith(ErrorOf("box:\n  size: [0.2, 0.35, 1.2]\n  colour: red\n"),
                         "t.yaml:3:3: box.colour: unknown key"));
  EXPECT_TRUE(StartsWith(ErrorOf("grasp: {height: 0.6, squeeze: 3}\n"), "t.yaml:1:22: grasp.squeeze: unknown key"));
  EXPECT_TRUE(StartsWith(ErrorOf("impedance: {stiffness: 3}\n"), "t.yaml:1:13: impedance.stiffness: unknown key"));
  EXPECT_TRUE(StartsWith(ErrorOf("noise: {torque_std: 3}\n"), "t.yaml:1:9: noise.torque_std: unknown key"));
  EXPECT_TRUE(StartsWith(
      ErrorOf("sequence:\n  - {type: step, distance: 0.05, vertex: near_right}\n"),
      "t.yaml:2:34: sequence[0].vertex: unknown key (expected type, distance or duration)"));
  EXPECT_TRUE(StartsWith(ErrorOf("sequence:\n  - {type: rotate, angle_deg: 3, duration: 1, "
                                 "vertex: near_left, speed: 2}\n"),
                         "t.yaml:2:66: sequence[0].speed: unknown key"));
  EXPECT_TRUE(StartsWith(ErrorOf("goals:\n  - {target: [1, 0, 0], id: g1}\n"),
                         "t.yaml:2:25: goals[0].id: unknown key"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  fell: {below: 1}\n"), "t.yaml:2:10: expect.fell.below: unknown key"));
  EXPECT_TRUE(StartsWith(ErrorOf("name: a\nname: b\n"), "t.yaml:2:1: name: key given twice"));
}

TEST(ScenarioParse, WrongTypesAndValues) {
  EXPECT_EQ(ErrorOf("box:\n  size: [0.2, 0.35]\n"),
            "t.yaml:2:9: box.size: expected a list of 3 numbers, got a list of 2 items");
  EXPECT_EQ(ErrorOf("box: {size: [0.2, 0.35, -1]}\n"),
            "t.yaml:1:25: box.size[2]: expected a positive size in metres, got -1");
  EXPECT_EQ(ErrorOf("box: {mass: \"3\"}\n"), "t.yaml:1:13: box.mass: expected a number, got the text \"3\"");
  EXPECT_EQ(ErrorOf("box: {mass: heavy}\n"), "t.yaml:1:13: box.mass: expected a number, got 'heavy'");
  EXPECT_EQ(ErrorOf("box: {mass: .nan}\n"), "t.yaml:1:13: box.mass: expected a positive mass in kg, got .nan");
  EXPECT_EQ(ErrorOf("box: {pose: [0.3, 0, .inf]}\n"),
            "t.yaml:1:22: box.pose[2]: expected a finite number, got .inf");
  EXPECT_EQ(ErrorOf("box: {pose: 0.3}\n"), "t.yaml:1:13: box.pose: expected a list of 3 numbers, got '0.3'");
  EXPECT_EQ(ErrorOf("box: {friction: -0.1}\n"),
            "t.yaml:1:17: box.friction: expected a friction coefficient >= 0, got -0.1");
  EXPECT_EQ(ErrorOf("box: {com_offset: [0, 0]}\n"),
            "t.yaml:1:19: box.com_offset: expected a list of 3 numbers, got a list of 2 items");
  EXPECT_EQ(ErrorOf("box: [1, 2]\n"), "t.yaml:1:6: box: expected a map, got a list of 2 items");
  EXPECT_EQ(ErrorOf("grasp: {force: 0}\n"), "t.yaml:1:16: grasp.force: expected a positive force in N, got 0");
  EXPECT_TRUE(StartsWith(ErrorOf("grasp: {height: 1.5}\n"), "t.yaml:1:17: grasp.height: is above the top of the box"));
  EXPECT_EQ(ErrorOf("impedance: {damping: ~}\n"),
            "t.yaml:1:22: impedance.damping: expected a number, got nothing (null)");
  EXPECT_EQ(ErrorOf("mode: fast\n"), "t.yaml:1:7: mode: unknown mode 'fast' (expected lockstep or realtime)");
  EXPECT_EQ(ErrorOf("time_limit: 0\n"), "t.yaml:1:13: time_limit: expected a positive time in sim seconds, got 0");
  EXPECT_EQ(ErrorOf("noise: {force_std: -1}\n"),
            "t.yaml:1:20: noise.force_std: expected a standard deviation >= 0 N, got -1");
  EXPECT_EQ(ErrorOf("name: [a]\n"), "t.yaml:1:7: name: expected a text value, got a list of 1 items");
  EXPECT_EQ(ErrorOf("sequence: {type: step}\n"), "t.yaml:1:11: sequence: expected a list of steps, got a map");
  EXPECT_EQ(ErrorOf("sequence:\n  - {type: jump}\n"),
            "t.yaml:2:12: sequence[0].type: unknown type 'jump' (expected incline, rotate or step)");
  EXPECT_EQ(ErrorOf("sequence:\n  - {distance: 1}\n"),
            "t.yaml:2:5: sequence[0]: missing key 'type' (incline, rotate or step)");
  EXPECT_EQ(ErrorOf("sequence:\n  - {type: incline, angle_deg: 5, duration: 1}\n"),
            "t.yaml:2:5: sequence[0]: missing key 'vertex' (incline needs angle_deg, duration and vertex)");
  EXPECT_EQ(ErrorOf("sequence:\n  - {type: step}\n"),
            "t.yaml:2:5: sequence[0]: missing key 'distance' (step needs distance)");
  EXPECT_EQ(ErrorOf("sequence:\n  - {type: rotate, angle_deg: fifteen, duration: 1, vertex: near_left}\n"),
            "t.yaml:2:31: sequence[0].angle_deg: expected a number, got 'fifteen'");
  EXPECT_EQ(ErrorOf("sequence:\n  - {type: incline, axis: [3, 1], angle_deg: 5, duration: 1, vertex: near_left}\n"),
            "t.yaml:2:27: sequence[0].axis: expected a list of 3 numbers, got a list of 2 items");
  EXPECT_EQ(ErrorOf("sequence:\n  - step\n"),
            "t.yaml:2:5: sequence[0]: expected a map {type: ...}, got 'step'");
  EXPECT_EQ(ErrorOf("goals:\n  - {target: [1, 0]}\n"),
            "t.yaml:2:14: goals[0].target: expected a list of 3 numbers, got a list of 2 items");
  EXPECT_EQ(ErrorOf("goals:\n  - {position_tolerance: 0.1}\n"),
            "t.yaml:2:5: goals[0]: missing key 'target' ([x, y, yaw], yaw in radians)");
  EXPECT_EQ(ErrorOf("sequence: []\ngoals: []\n"), "t.yaml:2:8: goals: give either sequence or goals, not both");
  EXPECT_EQ(ErrorOf("- a\n- b\n"),
            "t.yaml:1:1: expected a map of scenario keys (name, box, grasp, ...), got a list of 2 items");
  EXPECT_EQ(ErrorOf(""), "t.yaml:1:1: expected a map of scenario keys (name, box, grasp, ...), got nothing (null)");
  EXPECT_TRUE(StartsWith(ErrorOf("box: {size: [1, 2\n"), "t.yaml:"));
  EXPECT_NE(ErrorOf("box: {size: [1, 2\n").find("YAML syntax"), std::string::npos);
}

TEST(ScenarioParse, MalformedPlanContentStillLoads) {
  // The controller (not the file layer) must refuse these, with a reason.
  const ScenarioSpec s = ParseScenario(R"(sequence:
  - {type: incline, angle_deg: .nan, duration: 1, vertex: near_right}
  - {type: rotate, angle_deg: .inf, duration: -1, vertex: middle}
  - {type: incline, axis: [.nan, 0, 0], angle_deg: 80, duration: 0, vertex: far_left}
  - {type: step, distance: -.inf}
)", "bad_plan.yaml");
  ASSERT_EQ(s.sequence.size(), 4u);
  EXPECT_TRUE(std::isnan(s.sequence[0].angle_deg));
  EXPECT_TRUE(std::isinf(s.sequence[1].angle_deg));
  EXPECT_DOUBLE_EQ(s.sequence[1].duration_s, -1.0);
  EXPECT_EQ(s.sequence[1].vertex, "middle");
  EXPECT_TRUE(std::isnan((*s.sequence[2].axis)[0]));
  EXPECT_DOUBLE_EQ(s.sequence[2].angle_deg, 80.0);
  EXPECT_TRUE(std::isinf(s.sequence[3].distance_m));
  std::string why;
  EXPECT_TRUE(ToPivotSteps(s, &why).empty());
  EXPECT_EQ(why,
            "sequence[1].vertex: unknown vertex 'middle' (expected near_right, near_left, far_right or "
            "far_left)");
  // Bad goals load too: the operator gateway rejects them.
  const ScenarioSpec g = ParseScenario(
      "goals:\n  - {target: [.nan, 0, 0], position_tolerance: -1, yaw_tolerance: .inf}\n", "g.yaml");
  ASSERT_EQ(g.goals.size(), 1u);
  EXPECT_TRUE(std::isnan(g.goals[0].target[0]));
  EXPECT_DOUBLE_EQ(g.goals[0].position_tolerance, -1.0);
}

TEST(ScenarioParse, ToPivotStepsConvertsUnitsAndDefaultsAxes) {
  const ScenarioSpec s = ParseScenario(R"(sequence:
  - {type: incline, angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: step, distance: 0.05}
)", "p.yaml");
  std::string why = "stale";
  const auto steps = ToPivotSteps(s, &why);
  EXPECT_TRUE(why.empty());
  ASSERT_EQ(steps.size(), 4u);
  using pivot_geometry::StepType;
  using pivot_geometry::Vertex;
  EXPECT_EQ(steps[0].type, StepType::kIncline);
  EXPECT_EQ(steps[0].vertex, Vertex::kNearRight);
  EXPECT_NEAR(steps[0].angle_rad, 5.0 * M_PI / 180.0, 1e-15);
  EXPECT_TRUE(steps[0].axis.isApprox(pivot_geometry::PaperInclineAxis(Vertex::kNearRight)));
  EXPECT_EQ(steps[1].type, StepType::kRotate);
  EXPECT_NEAR(steps[1].angle_rad, -15.0 * M_PI / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(steps[1].duration_s, 3.0);
  EXPECT_DOUBLE_EQ(steps[1].axis.z(), 1.0);
  EXPECT_DOUBLE_EQ(steps[2].axis.x(), 3.0);
  EXPECT_EQ(steps[3].type, StepType::kStep);
  EXPECT_DOUBLE_EQ(steps[3].distance_m, 0.05);
  // The same numbers as the paper's Table 2 prediction.
  const pivot_geometry::BoxGeometry box(0.2, 0.35, 1.2);
  const auto pred = pivot_geometry::PredictSequence(
      box, pivot_geometry::FloorPose{0.38, 0.0, 0.0},
      std::vector<pivot_geometry::PivotStep>(steps.begin(), steps.begin() + 3));
  EXPECT_TRUE(pred.ok) << pred.error;
}

TEST(ScenarioParse, ExpectPathsAreValidated) {
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  box.weight: 3\n"),
                         "t.yaml:2:3: expect.box.weight: not a field of the run summary"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  box.final[3]: 0\n"),
                         "t.yaml:2:3: expect.box.final[3]: not a field of the run summary"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  box.final: 0\n"),  // an array, not a leaf
                         "t.yaml:2:3: expect.box.final: not a field"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  goals.status: SUCCEEDED\n"), "t.yaml:2:3: expect.goals.status: not a field"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  goals[x].status: SUCCEEDED\n"),
                         "t.yaml:2:3: expect.goals[x].status: index 'x' is not a non-negative integer"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  box..final[0]: 0\n"), "t.yaml:2:3: expect.box..final[0]: empty key"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  fell: [1]\n"), "t.yaml:2:9: expect.fell: expected a value to equal"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  sim_time_s: {}\n"), "t.yaml:2:15: expect.sim_time_s: empty bound"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  sim_time_s: {min: 2, max: 1}\n"),
                         "t.yaml:2:15: expect.sim_time_s: min 2 is above max 1"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  sim_time_s: {max: a}\n"),
                         "t.yaml:2:21: expect.sim_time_s.max: expected a number, got 'a'"));
  EXPECT_TRUE(StartsWith(ErrorOf("expect:\n  sim_time_s: {abs_max: -1}\n"),
                         "t.yaml:2:25: expect.sim_time_s.abs_max: expected a bound >= 0"));
  // Every listed summary path is accepted, with index 0 in place of "[]" / "[N]".
  for (std::string p : SummaryPaths()) {
    for (size_t i; (i = p.find("[]")) != std::string::npos;) p.replace(i, 2, "[0]");
    for (const char* n : {"[3]"}) {
      for (size_t i; (i = p.find(n)) != std::string::npos;) p.replace(i, 3, "[2]");
    }
    EXPECT_NO_THROW(ParseSummaryPath(p, SourceLocation{"t.yaml", 1, 1})) << p;
  }
  EXPECT_NO_THROW(ParseSummaryPath("goals[12].error_m", SourceLocation{"t.yaml", 1, 1}));
}

TEST(ScenarioParse, LoadScenarioReadsFilesAndNamesMissingOnes) {
  const std::string path = ::testing::TempDir() + "/scenario_parse_test_file.yaml";
  {
    std::ofstream out(path);
    out << "box: {mass: 2}\nbogus: 1\n";
  }
  try {
    LoadScenario(path);
    ADD_FAILURE() << "loaded a bad file";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":2:1: bogus: unknown key (expected name, box, grasp, impedance, "
                                            "sequence, goals, mode, time_limit, noise or expect)");
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.column(), 1);
    EXPECT_EQ(e.message().rfind("bogus:", 0), 0u);
  }
  {
    std::ofstream out(path);
    out << "box: {mass: 2}\n";
  }
  const ScenarioSpec s = LoadScenario(path);
  EXPECT_DOUBLE_EQ(s.box.mass, 2.0);
  EXPECT_EQ(s.name, "scenario_parse_test_file");
  std::remove(path.c_str());
  try {
    LoadScenario("/nonexistent/dir/x.yaml");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/x.yaml:0:0: cannot open the scenario file");
  }
}

}  // namespace
}  // namespace pivot::scenario
