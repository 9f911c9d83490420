// DDS Security on the mesh (issue 8, domain 81): a PKI made by deploy/security/make_pki.sh, the
// robot's services with the "robot" identity, operator_gateway with "gateway", and three
// operator clients (`pivot move`, `pivot topics`):
//   - the authenticated operator's goal SUCCEEDS, and a second one's cancel is obeyed;
//   - a participant without credentials sees no topic of the mesh and its goal never reaches
//     the gateway;
//   - a participant with a valid identity of the same CA but no permission to write goals is
//     refused by Fast DDS's access control when it creates its goal writer, and its goal never
//     reaches the gateway (while it does see the mesh: it is authenticated, only not permitted).
#include <gtest/gtest.h>
#include <signal.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <memory>
#include <set>

#include "deployment_support.h"

namespace {

using namespace std::chrono_literals;
using namespace pivot::deployment_test;
using pivot::testing::RunCommand;
using pivot::testing::WaitUntil;

constexpr int kDomain = 81;

std::string MissingTools() {
  if (RunCommand({"sh", "-c", "command -v openssl"}, {}, 10s).exit_code != 0) return "no openssl";
  return "";
}

// The topics `pivot topics` saw with `profile` (empty: the default, no security).
std::set<std::string> TopicsSeen(const std::string& profile, std::string* output, int wait_s = 4) {
  Env env = {{"PIVOT_DOMAIN", std::to_string(kDomain)}};
  if (!profile.empty()) env.emplace_back("PIVOT_PROFILE", profile);
  const auto r = RunCommand({"pivot", "topics", "--wait", std::to_string(wait_s), "--json"}, env, 60s);
  *output = r.output;
  std::set<std::string> topics;
  const auto at = r.output.rfind("\n[");
  try {
    for (const auto& t : nlohmann::json::parse(at == std::string::npos ? r.output : r.output.substr(at + 1)))
      topics.insert(t.at("topic").get<std::string>());
  } catch (const std::exception&) {
    topics.insert("(unparsable output)");
  }
  return topics;
}

class SecureMesh : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!MissingTools().empty()) return;
    procs_ = std::make_unique<Processes>("deployment_security_81");
    pki_ = procs_->dir() + "/pki";
    const auto made = RunCommand({"sh", DeployDir() + "/security/make_pki.sh", pki_}, {}, 60s);
    pki_ok_ = made.exit_code == 0;
    pki_log_ = made.output;
    if (!pki_ok_) return;
    procs_->StartRobot("", kDomain, Role("robot"), Role("robot"), Role("robot"));
    procs_->StartGateway("", kDomain, Role("gateway"));
  }
  static void TearDownTestSuite() { procs_.reset(); }
  void SetUp() override {
    if (const std::string why = MissingTools(); !why.empty()) GTEST_SKIP() << why;
    ASSERT_TRUE(pki_ok_) << "make_pki.sh failed:\n" << pki_log_;
  }
  static std::string Profile(const std::string& role) { return pki_ + "/profiles/" + role + ".xml"; }
  static Env Role(const std::string& role) {
    return {{"PIVOT_PROFILE", Profile(role)}, {"PIVOT_DOMAIN", std::to_string(kDomain)}};
  }
  static std::unique_ptr<Processes> procs_;
  static std::string pki_, pki_log_;
  static bool pki_ok_;
};
std::unique_ptr<Processes> SecureMesh::procs_;
std::string SecureMesh::pki_, SecureMesh::pki_log_;
bool SecureMesh::pki_ok_ = false;

// First, so that the refusals below are refusals of a working mesh.
TEST_F(SecureMesh, AuthenticatedOperatorGoalSucceedsAndItsCancelIsObeyed) {
  // The goal is sent once operator_gateway has heard pivot_control. Fast DDS resends a lost
  // PKI-DH handshake message with exponential back-off, so on a loaded machine one pair of the
  // five participants can take more than the gateway's 30 s first-answer limit to authenticate
  // (a clean-clone CI run: the gateway and the controller never matched within 30 s while the
  // estimator matched both), and once that pair never authenticated in 180 s (the gateway's log
  // had only its start line). That is discovery, not the goal under test: a gateway that has
  // not heard the controller and the robot in 60 s is restarted (a new participant, new
  // handshakes; no goal has been sent yet), up to twice.
  // The robot gateway is a participant of its own: once the gateway heard the controller but
  // in 10 s not hrp2_gateway (a clean-clone CI run), and the goal was ABORTED "no robot".
  const auto heard = [] {
    const std::string log = procs_->Log("operator_gateway");
    return log.find("controller heard") != std::string::npos && log.find("robot heard") != std::string::npos;
  };
  std::string unheard;
  bool gateway_heard = WaitUntil(heard, 60s);
  for (int restart = 1; restart <= 2 && !gateway_heard; ++restart) {
    unheard += "---- operator_gateway, not heard the controller and the robot in 60 s:\n" +
               procs_->Log("operator_gateway");
    procs_->Restart("operator_gateway");
    gateway_heard = WaitUntil(heard, 60s);
  }
  if (!unheard.empty()) std::printf("operator_gateway needed a restart:\n%s\n", unheard.c_str());
  ASSERT_TRUE(gateway_heard)
      << "operator_gateway never heard pivot_control and hrp2_gateway on the secure mesh\n" << unheard
      << procs_->Logs();
  // Not one of procs_ (the mesh's services, which must keep running): it is meant to end.
  // --wait: the PKI-DH handshakes of four secure participants can take longer than the
  // default 10 s of discovery on a loaded machine.
  // A second pivot move (a new handshake) if the first never authenticated with the gateway
  // within 60 s (a clean-clone CI run, the gateway had heard the controller): see
  // RunDiscoveringClient.
  std::string misses;
  const auto done = RunDiscoveringClient(
      "",
      [](int attempt) {
        return std::vector<std::string>{"pivot", "move", "0.48", "0", "0", "--id",
                                        "sec-operator-1." + std::to_string(attempt), "--answer-timeout", "60",
                                        "--wait", "60"};
      },
      Role("operator"), 300s, "no operator_gateway", 2, &misses);
  if (!misses.empty()) std::printf("the operator needed a second pivot move:\n%s\n", misses.c_str());
  ASSERT_NE(done.output.find("ACCEPTED"), std::string::npos) << done.output << misses << procs_->Logs();
  EXPECT_NE(done.output.find("EXECUTING"), std::string::npos) << done.output;
  EXPECT_EQ(done.exit_code, 0) << "expected SUCCEEDED (exit 0)\n" << done.output << procs_->Logs();
  EXPECT_NE(done.output.find("SUCCEEDED"), std::string::npos) << done.output;
  // A second goal, cancelled with Ctrl-C: pivot move cancels it (the operator may write
  // pivot/api/cancel) and waits for CANCELED.
  pivot::testing::Subprocess move({"pivot", "move", "0.58", "0", "0", "--id", "sec-operator-2", "--answer-timeout", "60",
                                   "--wait", "60"},
                                  Role("operator"), procs_->dir() + "/pivot_move_operator.log");
  ASSERT_TRUE(WaitUntil([&] { return move.Output().find("EXECUTING") != std::string::npos || !move.running() ||
                                     move.Wait(0ms).has_value(); },
                        90s))
      << move.Output() << procs_->Logs();
  const std::string out = move.Output();
  ASSERT_NE(out.find("ACCEPTED"), std::string::npos) << out << procs_->Logs();
  ASSERT_NE(out.find("EXECUTING"), std::string::npos) << out << procs_->Logs();
  move.Signal(SIGINT);
  const auto status = move.Wait(30s);
  ASSERT_TRUE(status.has_value()) << move.Output();
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 4) << "expected CANCELED (exit 4)\n" << move.Output();
  const std::string gateway = procs_->Log("operator_gateway");
  EXPECT_TRUE(gateway.find("goal 'sec-operator-1.0' SUCCEEDED") != std::string::npos ||
              gateway.find("goal 'sec-operator-1.1' SUCCEEDED") != std::string::npos)
      << gateway;
  EXPECT_NE(gateway.find("goal 'sec-operator-2' CANCELED"), std::string::npos) << gateway;
  EXPECT_TRUE(procs_->AllRunning()) << procs_->Logs();
}

TEST_F(SecureMesh, ParticipantWithoutCredentialsSeesNoTopicsAndItsGoalNeverArrives) {
  std::string out_operator, out_plain;
  // An authenticated participant sees the mesh in the same time ...
  // (secure discovery of every endpoint can take longer than one 4 s window on a loaded
  // machine, so the lister is asked again, up to 60 s in all).
  std::set<std::string> seen_by_operator;
  for (int attempt = 0; attempt < 15; ++attempt) {
    seen_by_operator = TopicsSeen(Profile("operator"), &out_operator);
    if (seen_by_operator.count("pivot/api/goal") && seen_by_operator.count("pivot/robot/state")) break;
  }
  EXPECT_TRUE(seen_by_operator.count("pivot/api/goal")) << out_operator;
  EXPECT_TRUE(seen_by_operator.count("pivot/robot/state")) << out_operator;
  // ... one without credentials sees nothing at all, in a longer window.
  const auto seen_plain = TopicsSeen("", &out_plain, 8);
  EXPECT_TRUE(seen_plain.empty()) << out_plain;
  const auto move = RunCommand({"pivot", "move", "0.48", "0", "0", "--id", "sec-nocred-1"},
                               {{"PIVOT_DOMAIN", std::to_string(kDomain)}}, 60s);
  EXPECT_EQ(move.exit_code, 5) << move.output;
  EXPECT_NE(move.output.find("no operator_gateway"), std::string::npos) << move.output;
  EXPECT_EQ(procs_->Log("operator_gateway").find("sec-nocred-1"), std::string::npos) << procs_->Log("operator_gateway");
}

TEST_F(SecureMesh, ValidIdentityWithoutGoalPermissionIsRefused) {
  // Authenticated: the intruder's identity is good, it sees the mesh.
  std::string out;
  std::set<std::string> seen;
  for (int attempt = 0; attempt < 15 && !seen.count("pivot/api/goal_state"); ++attempt)
    seen = TopicsSeen(Profile("intruder"), &out);
  EXPECT_TRUE(seen.count("pivot/api/goal_state")) << out;
  // Not permitted: access control refuses its goal writer, so no goal can leave it.
  const auto move = RunCommand({"pivot", "move", "0.48", "0", "0", "--id", "sec-intruder-1"}, Role("intruder"), 60s);
  EXPECT_NE(move.exit_code, 0) << move.output;
  EXPECT_NE(move.output.find("could not create a writer on pivot/api/goal"), std::string::npos) << move.output;
  EXPECT_NE(move.output.find("not found in allow rule"), std::string::npos) << move.output;
  EXPECT_EQ(procs_->Log("operator_gateway").find("sec-intruder-1"), std::string::npos) << procs_->Log("operator_gateway");
  EXPECT_TRUE(procs_->AllRunning()) << procs_->Logs();
}

}  // namespace
