// Wire interop between Eclipse Cyclone DDS and the project's Fast DDS processes, both ways,
// without the operator gateway: cyclone_mesh_probe (Cyclone, types from Cyclone's idlc)
// against hrp2_gateway + pivot_control (Fast DDS) started through the launcher library.
//   Fast DDS -> Cyclone: heartbeats (keyed by three fields, a bounded sequence of structs,
//   transient-local) and 200 Hz control status (a large flat struct, arrays, bounded strings).
//   Cyclone -> Fast DDS -> Cyclone: plans (keyed string<64>, sequence<PlanItem, 64>) that
//   pivot_control decodes and answers on plan_result: the bad one refused with its reason,
//   the paper's Table 2 accepted with the planner's geometric prediction.
// Domains 75-76 (tests/README.md: 70-79 deployment).
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "mesh_fixture.h"
#include "pivot/testing/subprocess.h"

namespace {

using pivot::cyclone_test::Count;
using pivot::cyclone_test::MeshOptions;
using pivot::cyclone_test::MeshRun;
using pivot::cyclone_test::MeshSpec;
using pivot::testing::RunCommand;

// The three numbers of "predicted_final=(x, y, yaw)" on the plan_result line for `plan_id`.
bool PredictedFinal(const std::string& output, const std::string& plan_id, double out[3]) {
  const std::regex re("plan_result plan_id=" + plan_id +
                      " accepted=true predicted_final=\\(([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\\)");
  std::smatch m;
  if (!std::regex_search(output, m, re)) return false;
  for (int i = 0; i < 3; ++i) out[i] = std::stod(m[i + 1].str());
  return true;
}

TEST(CycloneMeshInteropTest, CycloneReadsHealthAndStatusAndPivotControlAnswersCyclonePlans) {
  const int domain = 75;
  const std::string dir = pivot::testing::MakeTempDir("cyclone-mesh");
  MeshOptions mo;
  mo.domain = domain;
  MeshRun mesh(MeshSpec(mo), dir + "/processes.log");

  const auto r = RunCommand({"cyclone_mesh_probe", "--domain", std::to_string(domain), "--timeout",
                             "90", "--heartbeat", "hrp2_gateway", "--heartbeat", "pivot_control",
                             "--status", "200", "--plan", "bad-vertex", "--plan", "table2"},
                            {}, std::chrono::seconds(120));
  ASSERT_EQ(r.exit_code, 0) << r.output << "\n--- processes ---\n" << mesh.Log();
  EXPECT_TRUE(mesh.running()) << mesh.Log();

  // Fast DDS -> Cyclone.
  EXPECT_EQ(Count(r.output, "heartbeat name=hrp2_gateway "), 1) << r.output;
  EXPECT_EQ(Count(r.output, "heartbeat name=pivot_control "), 1) << r.output;
  EXPECT_NE(r.output.find("status samples=200 "), std::string::npos) << r.output;
  // The robot stands (no plan starts before mesh time 1e6 s) and reports it from Fast DDS.
  EXPECT_NE(r.output.find("phase=IDLE"), std::string::npos) << r.output;

  // Cyclone -> Fast DDS: pivot_control decoded the plan (its own log says so) and refused it
  // with the reason it gives any client; the answer came back to Cyclone.
  EXPECT_NE(r.output.find("plan_result plan_id=cyclone-bad-vertex-0 accepted=false"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("unknown vertex 'middle_right'"), std::string::npos) << r.output;
  EXPECT_NE(mesh.Log().find("plan 'cyclone-bad-vertex-0' refused"), std::string::npos) << mesh.Log();

  // Every number of the Table 2 plan arrived intact: pivot_control's planner predicts the
  // paper's rigid-body result, 0.0906 m in x (paper §5), from the box at x = 0.38 m.
  double predicted[3];
  ASSERT_TRUE(PredictedFinal(r.output, "cyclone-table2-1", predicted)) << r.output;
  EXPECT_NEAR(predicted[0] - 0.38, 0.0906, 0.0005);
  EXPECT_LE(std::abs(predicted[2]), 1e-3);
  EXPECT_NE(mesh.Log().find("plan 'cyclone-table2-1' accepted: 7 items"), std::string::npos)
      << mesh.Log();
}

// The operator API's own type, Cyclone -> Fast DDS, without the gateway: `pivot echo` (the
// project's Fast DDS tool, decoding with the IDL text) prints the goals cyclone_move_client
// writes, key and all: a full-length string<64> id, NaN, infinity, a negative tolerance.
TEST(CycloneMeshInteropTest, PivotEchoDecodesTheMoveBoxGoalsCycloneWrites) {
  const int domain = 76;
  const std::string dir = pivot::testing::MakeTempDir("cyclone-echo");
  pivot::testing::Subprocess echo({"pivot", "--domain", std::to_string(domain), "echo",
                                   "pivot/api/goal", "--type", "pivot::api::MoveBoxGoal",
                                   "--count", "2", "--discovery-timeout", "60"},
                                  {}, dir + "/echo.log");
  const std::string long_id(64, 'g');
  const auto a = RunCommand({"cyclone_move_client", "--domain", std::to_string(domain), "--send-only",
                             "cyclone-goal-1", "0.5", "-0.25", "0.3", "0.01", "0.02"},
                            {}, std::chrono::seconds(60));
  ASSERT_EQ(a.exit_code, 0) << a.output << "\n--- echo ---\n" << echo.Output();
  const auto b = RunCommand({"cyclone_move_client", "--domain", std::to_string(domain), "--send-only",
                             long_id, "nan", "1e300", "0", "-1", "inf"},
                            {}, std::chrono::seconds(60));
  ASSERT_EQ(b.exit_code, 0) << b.output << "\n--- echo ---\n" << echo.Output();
  const auto status = echo.Wait(std::chrono::seconds(30));
  ASSERT_TRUE(status.has_value()) << echo.Output();
  const std::string out = echo.Output();
  EXPECT_NE(out.find(R"({"goal_id":"cyclone-goal-1","target":{"x":0.5,"y":-0.25,"yaw":0.3},)"
                     R"("position_tolerance":0.01,"yaw_tolerance":0.02})"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(R"({"goal_id":")" + long_id + R"(","target":{"x":"NaN","y":1e+300,"yaw":0.0},)"
                     R"("position_tolerance":-1.0,"yaw_tolerance":"Infinity"})"),
            std::string::npos)
      << out;
  // A string longer than the IDL bound never leaves the client.
  const auto c = RunCommand({"cyclone_move_client", "--domain", std::to_string(domain), "--send-only",
                             long_id + "x", "0", "0", "0"},
                            {}, std::chrono::seconds(30));
  EXPECT_EQ(c.exit_code, 2) << c.output;
  EXPECT_NE(c.output.find("longer than the IDL's string<64>"), std::string::npos) << c.output;
}

}  // namespace
