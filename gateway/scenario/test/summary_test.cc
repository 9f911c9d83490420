// Run summary from a synthetic recording with known answers: a force profile that settles at a
// known time, dips and recovers; a p_s error; two STEP runs in which the box moves under still
// hands by known amounts; single- and double-support CoM margins; plan result, estimator, goals,
// timing. Then expectations (pass and fail), the report and the written file.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "control.h"
#include "controlPubSubTypes.h"
#include "estimator.h"
#include "estimatorPubSubTypes.h"
#include "operator_api.h"
#include "operator_apiPubSubTypes.h"
#include "pivot/mcap/writer.h"
#include "pivot/pivot_geometry/box_geometry.h"
#include "pivot/pivot_geometry/pivot_motion.h"
#include "pivot/robot_model/kinematics.h"
#include "pivot/robot_model/model.h"
#include "pivot/scenario/expectations.h"
#include "pivot/scenario/scenario.h"
#include "pivot/scenario/summary.h"
#include "synthetic_recording.h"
#include "robot.h"
#include "robotPubSubTypes.h"

namespace pivot::scenario {
namespace {

using namespace synthetic;

class SummaryTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fx_ = new Fixture();
    path_ = TempPath("run.mcap");
    WriteRecording(*fx_, path_, Options{});
    spec_ = new ScenarioSpec(ParseScenario(R"(name: synthetic
goals:
  - {target: [9, 9, 0]}
  - {target: [0.40, 0.05, 0.3]}
)", "synthetic.yaml"));
    RunInfo run;
    run.wall_time_s = 0.5;
    run.out_dir = "/tmp/out";
    summary_ = new json(ComputeSummary(*spec_, path_, run));
  }
  static void TearDownTestSuite() {
    std::remove(path_.c_str());
    delete fx_;
    delete spec_;
    delete summary_;
  }
  static const json& S() { return *summary_; }
  static Fixture* fx_;
  static std::string path_;
  static ScenarioSpec* spec_;
  static json* summary_;
};
Fixture* SummaryTest::fx_ = nullptr;
std::string SummaryTest::path_;
ScenarioSpec* SummaryTest::spec_ = nullptr;
json* SummaryTest::summary_ = nullptr;

TEST_F(SummaryTest, TimeFallSamples) {
  EXPECT_EQ(S()["scenario"], "synthetic");
  EXPECT_EQ(S()["out_dir"], "/tmp/out");
  EXPECT_EQ(S()["fell"], false);
  EXPECT_NEAR(S()["sim_time_s"].get<double>(), (kSteps - 1) * kDt, 1e-12);
  EXPECT_DOUBLE_EQ(S()["wall_time_s"].get<double>(), 0.5);
  EXPECT_NEAR(S()["timing"]["rtf"].get<double>(), (kSteps - 1) * kDt / 0.5, 1e-12);
  EXPECT_EQ(S()["samples"]["state"], kSteps + 1);  // the re-sent state counts as a message
  EXPECT_EQ(S()["samples"]["truth"], kSteps);
  EXPECT_EQ(S()["samples"]["status"], kSteps);
  EXPECT_EQ(S()["samples"]["estimate"], 3);
  EXPECT_EQ(S()["samples"]["goal_state"], 4);
  EXPECT_EQ(S()["samples"]["plan_result"], 1);
  EXPECT_EQ(S()["samples"]["decode_errors"], 1);
  ASSERT_EQ(S()["warnings"].size(), 1u) << S()["warnings"].dump();
  EXPECT_NE(S()["warnings"][0].get<std::string>().find("could not be decoded"), std::string::npos);
}

TEST_F(SummaryTest, BoxAgainstPlan) {
  const Eigen::Vector3d b0 = fx_->BoxPos(0), b1 = fx_->BoxPos(kSteps - 1);
  const json& box = S()["box"];
  EXPECT_NEAR(box["initial"][0].get<double>(), b0.x(), 1e-12);
  EXPECT_NEAR(box["initial"][1].get<double>(), b0.y(), 1e-12);
  EXPECT_NEAR(box["initial"][2].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(box["final"][0].get<double>(), b1.x(), 1e-12);
  EXPECT_NEAR(box["final"][2].get<double>(), -0.2, 1e-12);
  EXPECT_NEAR(box["final_tilt_rad"].get<double>(), 0.0, 1e-7);
  EXPECT_EQ(box["max_body_contact_n"].get<double>(), 0.0);
  EXPECT_TRUE(box["body_contact_link"].is_null());
  EXPECT_EQ(box["body_contact_s"].get<double>(), 0.0);
  EXPECT_NEAR(box["displacement"][0].get<double>(), 0.06 + 0.0145 + 0.019, 1e-12);
  EXPECT_NEAR(box["displacement"][1].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(box["displacement"][2].get<double>(), -0.2, 1e-12);
  EXPECT_EQ(box["planned_final"], json({0.45, 0.01, -0.19}));
  EXPECT_EQ(box["planned_final_source"], "plan_result");
  EXPECT_NEAR(box["error_vs_plan"][0].get<double>(), b1.x() - 0.45, 1e-12);
  EXPECT_NEAR(box["error_vs_plan"][1].get<double>(), b1.y() - 0.01, 1e-12);
  EXPECT_NEAR(box["error_vs_plan"][2].get<double>(), -0.01, 1e-12);
  EXPECT_NEAR(box["error_vs_plan_xy_m"].get<double>(), std::hypot(b1.x() - 0.45, b1.y() - 0.01), 1e-12);
  EXPECT_NEAR(box["planned_displacement"][0].get<double>(), 0.45 - b0.x(), 1e-12);
}

TEST_F(SummaryTest, ContactForces) {
  const json& r = S()["contact_force"]["right"];
  EXPECT_NEAR(r["first_contact_s"].get<double>(), 50 * kDt, 1e-9);
  EXPECT_NEAR(r["settle_time_s"].get<double>(), 30 * kDt, 1e-9);  // k = 80, not the visit at 60
  EXPECT_NEAR(r["recover_time_s"].get<double>(), 10 * kDt, 1e-9);  // back at 230, motion ended at 220
  double sum = 0.0, mn = 1e9;
  int n = 0;
  for (int k = 0; k < kSteps; ++k) {
    if (PhaseAt(k) != pivot::control::PHASE_MANIPULATE) continue;
    sum += ForceRight(k);
    mn = std::min(mn, ForceRight(k));
    ++n;
  }
  EXPECT_EQ(n, 150);
  EXPECT_NEAR(r["mean_manip_n"].get<double>(), sum / n, 1e-9);
  EXPECT_DOUBLE_EQ(r["min_manip_n"].get<double>(), 15.0);
  EXPECT_NEAR(r["final_manip_n"].get<double>(), ForceRight(299), 1e-12);
  const json& l = S()["contact_force"]["left"];
  EXPECT_NEAR(l["first_contact_s"].get<double>(), 55 * kDt, 1e-9);
  EXPECT_NEAR(l["settle_time_s"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(l["recover_time_s"].get<double>(), 5 * kDt, 1e-9);  // back at 225
  EXPECT_DOUBLE_EQ(l["min_manip_n"].get<double>(), 21.0);
  EXPECT_NEAR(l["mean_manip_n"].get<double>(), (140 * 24.0 + 10 * 21.0) / 150, 1e-9);
}

TEST_F(SummaryTest, Balance) {
  const json& b = S()["balance"];
  EXPECT_NEAR(b["max_ps_error_m"].get<double>(), 0.005, 1e-12);
  EXPECT_NEAR(b["mean_ps_error_m"].get<double>(), (149 * 0.001 + 0.005) / 150, 1e-12);
  EXPECT_DOUBLE_EQ(b["waist_shift_x_m"].get<double>(), -0.015);
}

TEST_F(SummaryTest, HandRotationErrorOverManipulation) {
  const json& h = S()["hands"];  // 0.9 outside manipulation is left out
  EXPECT_DOUBLE_EQ(h["max_rotation_error_right_rad"].get<double>(), 0.12);
  EXPECT_DOUBLE_EQ(h["max_rotation_error_left_rad"].get<double>(), 0.02);
}

TEST_F(SummaryTest, SteppingHandsAndComMargin) {
  const json& st = S()["stepping"];
  EXPECT_EQ(st["steps"], 1);
  EXPECT_EQ(st["steps_planned"], 1);
  // Each run is measured from its own first sample: run 2 (19 mm) is the largest, not the sum.
  EXPECT_NEAR(st["max_hand_error_m"].get<double>(), 0.019, 1e-9);
  // Run 2 stands on the right foot only with the CoM 5 cm inside its left edge.
  EXPECT_NEAR(st["min_com_margin_m"].get<double>(), 0.069 - 0.05, 1e-9);
  EXPECT_EQ(st["no_support_samples"], 2);
}

TEST_F(SummaryTest, PivotContactWhileRotating) {
  // The synthetic box only yaws, so every bottom vertex is at the box frame's height.
  const json& p = S()["pivot_contact"];
  EXPECT_EQ(p["rotating_samples"], 50);
  EXPECT_DOUBLE_EQ(p["floor_contact_fraction"].get<double>(), 0.2);
  EXPECT_NEAR(p["vertex_clearance_median_m"].get<double>(), fx_->BoxPos(150).z(), 1e-12);
  EXPECT_NEAR(p["vertex_clearance_max_m"].get<double>(), fx_->BoxPos(150).z(), 1e-12);
}

TEST_F(SummaryTest, EstimatorAgainstTruth) {
  const json& e = S()["estimator"];
  EXPECT_EQ(e["available"], true);
  EXPECT_DOUBLE_EQ(e["mass"]["estimate"].get<double>(), 3.1);  // the last (valid) estimate
  EXPECT_DOUBLE_EQ(e["mass"]["truth"].get<double>(), 3.0);
  EXPECT_EQ(e["com"]["estimate"], json({0.001, 0.002, 0.61}));
  EXPECT_EQ(e["com"]["truth"], json({0.0, 0.0, 0.6}));
  EXPECT_EQ(e["grasp_offset_right"]["estimate"], json({0.011, -0.001, 0.029}));
  EXPECT_EQ(e["grasp_offset_left"]["estimate"], json({nullptr, nullptr, nullptr}));  // not observable
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(e["grasp_offset_right"]["truth"][i].get<double>(), fx_->offset_r[i], 1e-12);
    const Eigen::Vector3d left = fx_->pad_l - fx_->box0 - fx_->geom.GraspPoint(false, 0.62);
    EXPECT_NEAR(e["grasp_offset_left"]["truth"][i].get<double>(), left[i], 1e-12);
  }
  // The error figures of the estimator's bounds, and the fit.
  EXPECT_NEAR(e["mass_error_fraction"].get<double>(), 0.1 / 3.0, 1e-12);
  EXPECT_NEAR(e["com_horizontal_error_m"].get<double>(), std::hypot(0.001, 0.002), 1e-12);
  const Eigen::Vector3d right_error = Eigen::Vector3d(0.011, -0.001, 0.029) -
                                      Eigen::Vector3d(fx_->offset_r[0], fx_->offset_r[1],
                                                      fx_->offset_r[2]);
  EXPECT_NEAR(e["grasp_offset_right_error_m"].get<double>(), right_error.norm(), 1e-12);
  EXPECT_TRUE(e["grasp_offset_left_error_m"].is_null());  // no number for an unobservable one
  EXPECT_DOUBLE_EQ(e["residual_rms_sigma"].get<double>(), 1.0);
  EXPECT_EQ(e["message"], "not observable yet: grasp_left");
  // After the first pivot cycle: the first estimate at or after the first PHASE_STEP status
  // (k = 270, the step run starting at k = 260), not the last one.
  const json& f = e["after_first_cycle"];
  EXPECT_EQ(f["available"], true);
  EXPECT_DOUBLE_EQ(f["mass"]["estimate"].get<double>(), 3.15);
  EXPECT_NEAR(f["mass_error_fraction"].get<double>(), 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(f["residual_rms_sigma"].get<double>(), 4.0);
  EXPECT_NEAR(f["t_s"].get<double>(), e["t_s"].get<double>() - 30 * 0.005, 1e-9);
  EXPECT_EQ(f["grasp_offset_right"]["truth"], e["grasp_offset_right"]["truth"]);
}

TEST_F(SummaryTest, GoalsTimingPlanControl) {
  const json& g = S()["goals"];
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0]["goal_id"], "g1");
  EXPECT_EQ(g[0]["status"], "SUCCEEDED");
  EXPECT_EQ(g[0]["target"], json({0.5, 0.02, -0.15}));  // from the recorded MoveBoxGoal
  const Eigen::Vector3d at = fx_->BoxPos(240);  // truth when SUCCEEDED was logged
  EXPECT_NEAR(g[0]["error_m"].get<double>(), std::hypot(at.x() - 0.5, at.y() - 0.02), 1e-12);
  EXPECT_NEAR(g[0]["error_yaw_rad"].get<double>(), 0.05, 1e-12);
  EXPECT_EQ(g[1]["goal_id"], "g2");
  EXPECT_EQ(g[1]["status"], "REJECTED");
  EXPECT_EQ(g[1]["reason"], "target outside the floor area");
  EXPECT_EQ(g[1]["target"], json({0.40, 0.05, 0.3}));  // spec.goals[1] by order of appearance
  const Eigen::Vector3d first = fx_->BoxPos(0);  // logged before any truth: the first truth
  EXPECT_NEAR(g[1]["error_m"].get<double>(), std::hypot(first.x() - 0.40, first.y() - 0.05), 1e-12);
  EXPECT_EQ(S()["goals_total"], 2);
  EXPECT_EQ(S()["goals_succeeded"], 1);

  EXPECT_DOUBLE_EQ(S()["timing"]["control_step_p99_us"].get<double>(), 148.0);
  EXPECT_DOUBLE_EQ(S()["timing"]["loop_period_p99_us"].get<double>(), 6000.0);
  EXPECT_EQ(S()["plan"]["received"], 1);
  EXPECT_EQ(S()["plan"]["accepted"], true);
  EXPECT_EQ(S()["plan"]["plan_id"], "plan-1");
  EXPECT_EQ(S()["control"]["final_phase"], "DONE");
  EXPECT_EQ(S()["control"]["fault"], false);
  EXPECT_TRUE(S()["control"]["fault_message"].is_null());
}

// Every leaf of a computed summary is a listed path and every listed path is in the summary.
void Leaves(const json& j, const std::string& prefix, std::vector<std::string>* out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      Leaves(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) Leaves(j[i], prefix + "[" + std::to_string(i) + "]", out);
  } else {
    out->push_back(prefix);
  }
}

TEST_F(SummaryTest, SummaryPathsListMatchesTheSummary) {
  std::vector<std::string> leaves;
  json copy = S();
  copy.erase("expectations");
  Leaves(copy, "", &leaves);
  for (const auto& leaf : leaves) {
    EXPECT_NO_THROW(ParseSummaryPath(leaf, SourceLocation{"x", 1, 1})) << leaf;
  }
  for (std::string p : SummaryPaths()) {
    for (size_t i; (i = p.find("[]")) != std::string::npos;) p.replace(i, 2, "[0]");
    for (size_t i; (i = p.find("[3]")) != std::string::npos;) p.replace(i, 3, "[2]");
    const auto elements = ParseSummaryPath(p, SourceLocation{"x", 1, 1});
    EXPECT_NE(FindSummaryValue(S(), elements), nullptr) << p << " is listed but not in the summary";
  }
}

TEST_F(SummaryTest, ExpectationsPassAndFail) {
  ScenarioSpec spec = ParseScenario(R"(expect:
  fell: false
  box.displacement[0]: {min: 0.09, max: 0.1}
  box.error_vs_plan[2]: {abs_max: 0.02}
  goals[0].status: SUCCEEDED
  goals[1].status: SUCCEEDED
  goals[5].status: SUCCEEDED
  stepping.steps: 1
  stepping.max_hand_error_m: {max: 0.01}
  contact_force.right.settle_time_s: {max: 1.0}
  balance.max_ps_error_m: {min: 0.01}
  scenario: synthetic
  plan.accepted: true
  control.fault_message: {max: 1}
  box.error_vs_plan[0]: {abs_max: 0.0}
)", "e.yaml");
  const auto results = CheckExpectations(spec, S());
  ASSERT_EQ(results.size(), 14u);
  const std::vector<bool> want = {true, true, true, true, false, false, true,
                                  false, true, false, true, true, false, false};
  for (size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(results[i].ok, want[i]) << results[i].path << " " << results[i].bound << " actual "
                                      << results[i].actual << " " << results[i].reason;
    EXPECT_EQ(results[i].reason.empty(), want[i]) << results[i].path;
  }
  EXPECT_EQ(results[4].actual, "\"REJECTED\"");
  EXPECT_EQ(results[5].actual, "null");  // no such goal: fails
  EXPECT_EQ(results[7].bound, "max 0.01");
  EXPECT_NE(results[7].reason.find("above max 0.01"), std::string::npos);
  EXPECT_NE(results[9].reason.find("below min 0.01"), std::string::npos);
  EXPECT_NE(results[13].reason.find("abs_max"), std::string::npos);

  json s = S();
  EXPECT_FALSE(FinishSummary(&s, results));
  EXPECT_EQ(s["ok"], false);
  ASSERT_EQ(s["expectations"].size(), 14u);
  EXPECT_EQ(s["expectations"][0]["path"], "fell");
  EXPECT_EQ(s["expectations"][0]["ok"], true);
  EXPECT_EQ(s["expectations"][4]["ok"], false);
  const std::vector<ExpectationResult> passing(results.begin(), results.begin() + 4);
  EXPECT_TRUE(FinishSummary(&s, passing));
  EXPECT_EQ(s["ok"], true);
  EXPECT_TRUE(FinishSummary(&s, {}));

  // The report names each expectation with PASS/FAIL.
  FinishSummary(&s, results);
  const std::string report = SummaryReport(s);
  EXPECT_NE(report.find("scenario synthetic: NOT OK"), std::string::npos) << report;
  EXPECT_NE(report.find("PASS  fell == false"), std::string::npos) << report;
  EXPECT_NE(report.find("FAIL  goals[1].status == \"SUCCEEDED\"  (actual \"REJECTED\")"),
            std::string::npos) << report;
  EXPECT_NE(report.find("goal g2  REJECTED"), std::string::npos) << report;
  // The estimator's two lines, in the units of its bounds (left grasp not observable: "-").
  EXPECT_NE(report.find("estimator            after the first cycle (t 1.85 s): mass 3.150 kg "
                        "(+5.00 %), CoM horizontal 2.2 mm"),
            std::string::npos) << report;
  EXPECT_NE(report.find("left -, residual 1.00 sigma"), std::string::npos) << report;

  // Written file: pretty JSON that parses back to the same value.
  const std::string out = TempPath("summary.json");
  WriteSummary(s, out);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(json::parse(text), s);
  EXPECT_NE(text.find("\n  \"balance\": {\n    \""), std::string::npos);
  EXPECT_EQ(text.back(), '\n');
  std::remove(out.c_str());
  EXPECT_THROW(WriteSummary(s, "/nonexistent/dir/summary.json"), std::runtime_error);
}

// The summary of a synthetic recording written with `opt` (the file is removed again).
json SyntheticSummary(const Options& opt, const ScenarioSpec& spec, const std::string& name) {
  const Fixture fx;
  const std::string path = TempPath(name);
  WriteRecording(fx, path, opt);
  json s = ComputeSummary(spec, path, RunInfo{});
  std::remove(path.c_str());
  return s;
}

TEST(Summary, RefusedPlanFaultAndPlannedFinalFromTheSpec) {
  const Fixture fx;
  const std::string path = TempPath("refused.mcap");
  Options opt;
  opt.plan_accepted = false;
  opt.estimator = false;
  opt.goals = false;
  opt.fault_at_end = true;
  WriteRecording(fx, path, opt);
  // The paper's Table 2 sequence: its rigid-body prediction moves the box 0.0906 m in x.
  const ScenarioSpec spec = ParseScenario(R"(sequence:
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1, vertex: near_left}
  - {type: rotate, axis: [0, 0, 1], angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: 5, duration: 1, vertex: near_left}
)", "table2.yaml");
  const json s = ComputeSummary(spec, path, RunInfo{});
  EXPECT_EQ(s["plan"]["accepted"], false);
  EXPECT_EQ(s["plan"]["reason"], "sequence[0]: angle is not finite");
  EXPECT_EQ(s["box"]["planned_final_source"], "spec_sequence");
  EXPECT_NEAR(s["box"]["planned_final"][0].get<double>(), 0.38 + 0.0906, 5e-5);
  // By hand: -15 deg about near_right (-0.1, -0.175 from the centre) puts the centre at
  // (0.421887, -0.031844); +15 deg about near_left then at (0.470588, -0.011926).
  EXPECT_NEAR(s["box"]["planned_final"][0].get<double>(), 0.470588, 2e-6);
  EXPECT_NEAR(s["box"]["planned_final"][1].get<double>(), -0.011926, 2e-6);
  EXPECT_NEAR(s["box"]["planned_final"][2].get<double>(), 0.0, 1e-9);
  EXPECT_EQ(s["control"]["final_phase"], "FAULT");
  EXPECT_EQ(s["control"]["fault"], true);
  EXPECT_EQ(s["control"]["fault_message"], "force lost on the right hand");
  EXPECT_TRUE(s["wall_time_s"].is_null());
  EXPECT_TRUE(s["timing"]["rtf"].is_null());
  EXPECT_EQ(s["estimator"]["available"], false);
  EXPECT_TRUE(s["estimator"]["mass"]["estimate"].is_null());
  EXPECT_EQ(s["estimator"]["after_first_cycle"]["available"], false);
  EXPECT_TRUE(s["estimator"]["after_first_cycle"]["mass_error_fraction"].is_null());
  EXPECT_DOUBLE_EQ(s["estimator"]["mass"]["truth"].get<double>(), 3.0);
  EXPECT_TRUE(s["goals"].empty());
  EXPECT_EQ(s["goals_total"], 0);

  // A sequence with an unknown vertex has no prediction: null, with a warning.
  const ScenarioSpec bad = ParseScenario(
      "sequence:\n  - {type: rotate, angle_deg: 5, duration: 1, vertex: middle}\n", "bad.yaml");
  const json b = ComputeSummary(bad, path, RunInfo{});
  EXPECT_TRUE(b["box"]["planned_final"][0].is_null());
  EXPECT_TRUE(b["box"]["error_vs_plan"][0].is_null());
  bool warned = false;
  for (const auto& w : b["warnings"]) warned = warned || w.get<std::string>().find("middle") != std::string::npos;
  EXPECT_TRUE(warned) << b["warnings"].dump();

  // A killed recorder's file (no footer) is read up to its last complete chunk, with a warning.
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  const std::string cut = TempPath("cut.mcap");
  {
    std::ofstream o(cut, std::ios::binary);
    o.write(bytes.data(), static_cast<std::streamsize>(bytes.size() - 40));
  }
  const json c = ComputeSummary(spec, cut, RunInfo{});
  EXPECT_EQ(c["samples"]["truth"], kSteps);
  EXPECT_NE(c["warnings"][0].get<std::string>().find("no footer"), std::string::npos) << c["warnings"].dump();
  std::remove(cut.c_str());
  std::remove(path.c_str());

  EXPECT_THROW(ComputeSummary(spec, TempPath("missing.mcap"), RunInfo{}), std::runtime_error);
}

TEST(Summary, StepsAreSummedOverThePlansOfARun) {
  Options opt;
  opt.second_plan = true;
  const json s = SyntheticSummary(opt, ParseScenario("{}", "t.yaml"), "two_plans.mcap");
  // plan-1 ended with 1 of 1 step, plan-2 with 1 of 2: the last status alone says 1 of 2.
  EXPECT_EQ(s["stepping"]["steps"], 2);
  EXPECT_EQ(s["stepping"]["steps_planned"], 3);
}

TEST(Summary, ToppledBoxShowsItsTilt) {
  Options opt;
  opt.topple_at_end = true;
  const ScenarioSpec spec = ParseScenario("expect: {box.final_tilt_rad: {max: 0.1}}", "t.yaml");
  json s = SyntheticSummary(opt, spec, "toppled.mcap");
  EXPECT_NEAR(s["box"]["final_tilt_rad"].get<double>(), M_PI / 2, 1e-9);
  const auto results = CheckExpectations(spec, s);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_FALSE(results[0].ok);
  EXPECT_FALSE(FinishSummary(&s, results));
}

// A robot link no force sensor sees pushing on the box: the truth's largest force, its link and
// how long, bounded by the scene like any other field.
TEST(Summary, UnsensedBodyContactOnTheBoxIsReported) {
  Options opt;
  opt.forearm_on_box = true;
  const ScenarioSpec spec = ParseScenario("expect: {box.max_body_contact_n: {max: 1.0}}", "t.yaml");
  json s = SyntheticSummary(opt, spec, "forearm.mcap");
  EXPECT_EQ(s["box"]["max_body_contact_n"].get<double>(), 12.0);
  EXPECT_EQ(s["box"]["body_contact_link"], "r_forearm");
  EXPECT_NEAR(s["box"]["body_contact_s"].get<double>(), 20 * kDt, 1e-9);
  const auto results = CheckExpectations(spec, s);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_FALSE(results[0].ok);
  EXPECT_NE(SummaryReport(s).find("12.0 N (r_forearm)"), std::string::npos) << SummaryReport(s);
}

TEST(Summary, NonFiniteValuesAreSkippedOrNull) {
  Options opt;
  opt.nan_values = true;
  const json s = SyntheticSummary(opt, ParseScenario("{}", "nan.yaml"), "nan.mcap");
  const json& r = s["contact_force"]["right"];
  // NaN is out of the band: the hold from k = 80 breaks at 100 (0.1 s), the one from 105 at 130
  // (0.125 s); the one from 131 lasts to the dip at 180 (0.245 s).
  EXPECT_NEAR(r["settle_time_s"].get<double>(), 81 * kDt, 1e-9);
  double sum = 0.0;
  int n = 0;
  for (int k = 0; k < kSteps; ++k) {
    if (PhaseAt(k) != pivot::control::PHASE_MANIPULATE || k == 130) continue;
    sum += ForceRight(k);
    ++n;
  }
  EXPECT_NEAR(r["mean_manip_n"].get<double>(), sum / n, 1e-9);
  EXPECT_DOUBLE_EQ(r["min_manip_n"].get<double>(), 15.0);
  EXPECT_NEAR(s["balance"]["max_ps_error_m"].get<double>(), 0.005, 1e-12);
  EXPECT_NEAR(s["balance"]["mean_ps_error_m"].get<double>(), (148 * 0.001 + 0.005) / 149, 1e-12);
  EXPECT_TRUE(s["box"]["final"][0].is_null());
  EXPECT_TRUE(s["box"]["displacement"][0].is_null());
  EXPECT_FALSE(s["box"]["final"][1].is_null());
  EXPECT_NO_THROW(json::parse(s.dump()));
}

TEST(Summary, EmptyRecordingGivesNullsNotErrors) {
  const std::string path = TempPath("empty.mcap");
  {
    pivot::mcap::Writer w(path);
    w.Close();
  }
  const ScenarioSpec spec = ParseScenario("{}", "empty.yaml");
  const json s = ComputeSummary(spec, path, RunInfo{});
  EXPECT_EQ(s["fell"], false);
  EXPECT_TRUE(s["sim_time_s"].is_null());
  EXPECT_TRUE(s["box"]["final"][0].is_null());
  EXPECT_TRUE(s["contact_force"]["right"]["settle_time_s"].is_null());
  EXPECT_TRUE(s["balance"]["max_ps_error_m"].is_null());
  EXPECT_TRUE(s["hands"]["max_rotation_error_right_rad"].is_null());
  EXPECT_TRUE(s["stepping"]["steps"].is_null());
  EXPECT_TRUE(s["stepping"]["max_hand_error_m"].is_null());
  EXPECT_EQ(s["pivot_contact"]["rotating_samples"], 0);
  EXPECT_TRUE(s["pivot_contact"]["vertex_clearance_median_m"].is_null());
  EXPECT_TRUE(s["timing"]["control_step_p99_us"].is_null());
  EXPECT_TRUE(s["plan"]["accepted"].is_null());
  EXPECT_TRUE(s["control"]["final_phase"].is_null());
  // A null actual value fails its bound.
  const ScenarioSpec e = ParseScenario("expect:\n  sim_time_s: {min: 0}\n", "e.yaml");
  const auto r = CheckExpectations(e, s);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(r[0].ok);
  EXPECT_EQ(r[0].actual, "null");
  std::remove(path.c_str());
}

}  // namespace
}  // namespace pivot::scenario
