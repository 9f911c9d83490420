// Issue 7's last must-show: a client that knows only idl/operator_api.idl and the topic names,
// written with Eclipse Cyclone DDS (cyclone_move_client), drives the Fast DDS mesh —
// hrp2_gateway (Bullet, lockstep) + pivot_control + pivot_estimator + operator_gateway,
// started through the launcher library — over the public operator API (DESIGN §3).
// Domains 77-79 (tests/README.md: 70-79 deployment).
#include <gtest/gtest.h>

#include <csignal>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <sstream>
#include <thread>

#include <pivot_idl/control.h>
#include <pivot_idl/controlPubSubTypes.h>

#include "mesh_fixture.h"
#include "pivot/mesh/node.h"
#include "pivot/mesh/profiles.h"
#include "pivot/testing/subprocess.h"

namespace {

using pivot::cyclone_test::Count;
using pivot::cyclone_test::MeshOptions;
using pivot::cyclone_test::MeshRun;
using pivot::cyclone_test::MeshSpec;
using pivot::testing::RunCommand;
using namespace std::chrono_literals;

// The status words of the client's "goal ID: STATUS ..." lines, in order.
std::vector<std::string> States(const std::string& output, const std::string& goal_id) {
  std::vector<std::string> states;
  std::istringstream in(output);
  const std::string prefix = "goal " + goal_id + ": ";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) != 0) continue;
    std::istringstream words(line.substr(prefix.size()));
    std::string s;
    words >> s;
    states.push_back(s);
  }
  return states;
}

std::string Join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : " ") + s;
  return out;
}


// The controller's clock (stamp of pivot/control/status, sim time), heard with Fast DDS.
class SimClock {
 public:
  explicit SimClock(int domain) : node_(pivot::mesh::Node::Options::For("cyclone_operator_test_clock", domain)) {
    node_.CreateReader<pivot::control::ControlStatusPubSubType>(
        "pivot/control/status", pivot::mesh::profile::kStream,
        [this](const pivot::control::ControlStatus& s, const pivot::mesh::SampleMeta&) {
          stamp_.store(std::max(stamp_.load(), s.stamp()));
        });
  }
  double stamp() const { return stamp_.load(); }

 private:
  std::atomic<double> stamp_{-1.0};
  pivot::mesh::Node node_;
};

struct GoalRun {
  pivot::testing::RunResult bad, good;
  std::vector<std::string> good_states;
  std::string log;
  bool mesh_running = false;
};

// (a) a goal with a negative tolerance, then (b) a good, short goal, both from Cyclone.
GoalRun RunBadThenGoodGoal(int domain, const std::string& what) {
  MeshOptions mo;
  mo.domain = domain;
  mo.estimator = true;
  mo.operator_gateway = true;
  const std::string dir = pivot::testing::MakeTempDir("cyclone-operator-" + what);
  MeshRun mesh(MeshSpec(mo), dir + "/processes.log");
  const std::string d = std::to_string(domain);
  GoalRun run;
  run.bad = RunCommand({"cyclone_move_client", "--domain", d, "--timeout", "60",
                        "cyclone-bad-tolerance", "0.48", "0", "0", "-0.01"},
                       {}, std::chrono::seconds(120));
  std::printf("%s", run.bad.output.c_str());
  // 0.1 m ahead of the paper box (x = 0.38 m). --strict with a long --settle: the REJECTED
  // above is in the gateway's latched history, so the client writes its goal only once that
  // history has arrived (the gateway's writer has matched it) and must then see every state.
  // --wait-signal: the client, ready, writes on SIGUSR1, which this test sends when the
  // controller's clock reaches 40 s of sim time (the lockstep mesh gets there after ~20 s of
  // wall time), so that the run repeats whatever discovery took. The clock is read here, with
  // Fast DDS: the Cyclone client knows only the operator API.
  SimClock clock(domain);
  pivot::testing::Subprocess good({"cyclone_move_client", "--domain", d, "--timeout", "400", "--strict",
                                   "--settle", "60", "--match-timeout", "200", "--wait-signal",
                                   "cyclone-good-1", "0.48", "0", "0"},
                                  {}, dir + "/good_client.log");
  constexpr double kSendAt = 40.0;
  const bool ready = pivot::testing::WaitUntil(
      [&] { return good.Output().find("ready:") != std::string::npos || !good.running(); }, 180s);
  const double ready_at = clock.stamp();
  EXPECT_TRUE(ready && good.running()) << good.Output();
  EXPECT_LT(ready_at, kSendAt) << "the client was ready only after the send time";
  // Polled every millisecond (WaitUntil's 20 ms would be ~40 ms of sim time of jitter).
  const auto give_up = std::chrono::steady_clock::now() + 300s;
  while (clock.stamp() < kSendAt && std::chrono::steady_clock::now() < give_up) std::this_thread::sleep_for(1ms);
  EXPECT_GE(clock.stamp(), kSendAt) << "the controller's clock did not reach the send time";
  std::printf("client ready at sim time %.3f s; SIGUSR1 at %.3f s\n", ready_at, clock.stamp());
  good.Signal(SIGUSR1);
  const auto status = good.Wait(450s);
  run.good.output = good.Output();
  run.good.exit_code = status && WIFEXITED(*status) ? WEXITSTATUS(*status) : -1;
  std::printf("%s", run.good.output.c_str());
  run.good_states = States(run.good.output, "cyclone-good-1");
  run.mesh_running = mesh.running();
  run.log = mesh.Log();
  return run;
}

void ExpectRejectedWithToleranceReason(const pivot::testing::RunResult& bad, const std::string& log) {
  EXPECT_EQ(bad.exit_code, 3) << bad.output << "\n--- processes ---\n" << log;
  EXPECT_EQ(Join(States(bad.output, "cyclone-bad-tolerance")), "REJECTED") << bad.output;
  const auto reason_at = bad.output.find("result: REJECTED: ");
  ASSERT_NE(reason_at, std::string::npos) << bad.output;
  std::string reason = bad.output.substr(reason_at + 18);
  reason = reason.substr(0, reason.find('\n'));
  std::string lower = reason;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  EXPECT_NE(lower.find("tolerance"), std::string::npos) << reason;
  EXPECT_GT(reason.size(), 10u) << reason;
}

// Issue 7's must-show from Cyclone DDS: the bad goal is REJECTED with a reason; the good goal
// (0.1 m ahead) gets exactly one ACCEPTED, then EXECUTING updates, then exactly one terminal
// state, and that state is SUCCEEDED.
TEST(CycloneOperatorTest, BadGoalIsRejectedWithAReasonThenAGoodGoalSucceeds) {
  const GoalRun run = RunBadThenGoodGoal(77, "goals");
  ExpectRejectedWithToleranceReason(run.bad, run.log);
  const auto& states = run.good_states;
  ASSERT_GE(states.size(), 3u) << run.good.output << "\n--- processes ---\n" << run.log;
  EXPECT_NE(run.good.output.find("gateway history received"), std::string::npos) << run.good.output;
  EXPECT_NE(run.good.exit_code, 7) << "protocol violation\n" << run.good.output;
  EXPECT_EQ(states.front(), "ACCEPTED") << Join(states);
  for (std::size_t i = 1; i + 1 < states.size(); ++i) EXPECT_EQ(states[i], "EXECUTING") << Join(states);
  EXPECT_EQ(states.back(), "SUCCEEDED") << run.good.output << "\n--- processes ---\n" << run.log;
  EXPECT_EQ(run.good.exit_code, 0) << run.good.output;
  EXPECT_NE(run.good.output.find("ready: waiting for SIGUSR1"), std::string::npos) << run.good.output;
  EXPECT_TRUE(run.mesh_running) << run.log;
}

// A non-finite target is REJECTED; then --cancel-after: CancelGoal from Cyclone -> CANCELED,
// the mesh still up.
TEST(CycloneOperatorTest, NanGoalIsRejectedThenCancelFromCycloneEndsTheGoalCanceled) {
  const int domain = 78;
  MeshOptions mo;
  mo.domain = domain;
  mo.estimator = true;
  mo.operator_gateway = true;
  auto mesh = std::make_unique<MeshRun>(
      MeshSpec(mo), pivot::testing::MakeTempDir("cyclone-operator-cancel") + "/processes.log");
  const std::string d = std::to_string(domain);
  const auto bad = RunCommand({"cyclone_move_client", "--domain", d, "--timeout", "60",
                               "cyclone-bad-nan", "nan", "0", "0"},
                              {}, std::chrono::seconds(120));
  EXPECT_EQ(bad.exit_code, 3) << bad.output << "\n--- processes ---\n" << mesh->Log();
  EXPECT_NE(bad.output.find("result: REJECTED: "), std::string::npos) << bad.output;
  std::printf("%s", bad.output.c_str());

  const auto r = RunCommand({"cyclone_move_client", "--domain", d, "--cancel-after", "0.5",
                             "--timeout", "120", "--strict", "--settle", "60", "cyclone-cancel-1",
                             "0.68", "0", "0"},
                            {}, std::chrono::seconds(180));
  const auto states = States(r.output, "cyclone-cancel-1");
  std::printf("%s", r.output.c_str());
  EXPECT_NE(r.output.find("gateway history received"), std::string::npos) << r.output;
  ASSERT_GE(states.size(), 2u) << r.output << "\n--- processes ---\n" << mesh->Log();
  EXPECT_EQ(states.front(), "ACCEPTED") << Join(states);
  EXPECT_EQ(states.back(), "CANCELED") << r.output;
  EXPECT_EQ(r.exit_code, 5) << r.output;
  EXPECT_EQ(Count(r.output, "cancel sent"), 1) << r.output;
  EXPECT_TRUE(mesh->running()) << mesh->Log();
}

}  // namespace
