// Three machines on one (issue 8): the discovery server, the robot host and the operator host
// each in its own network namespace with an address of its own (netns.sh), every service with
// the Discovery Server client profile (deploy/profiles/discovery/client.xml: no multicast, no
// peers; discovery can only go through the server). `pivot move` on the operator host sends a
// short goal (0.1 m ahead of the box) and follows it to its terminal GoalState.
//
// What is asserted is what the deployment must show: the goal reaches the gateway across the
// namespaces (ACCEPTED), EXECUTING progress comes back, a terminal state arrives, and the
// operator host's link really carried the traffic, and the goal SUCCEEDS (since 2026-12-14;
// before, one-cycle goals faulted or kicked the box about one run in five).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>

#include "deployment_support.h"

namespace {

using namespace std::chrono_literals;
using namespace pivot::deployment_test;
using pivot::testing::RunCommand;
using pivot::testing::RunResult;

constexpr int kDomain = 80;

struct MoveOutcome {
  RunResult run;
  nlohmann::json final_state;  // null if pivot move printed none
};

// The JSON pivot move --json prints last (its stdout shares the log with its stderr).
nlohmann::json FinalJson(const std::string& output) {
  const auto at = output.rfind("\n{");
  if (at == std::string::npos) return nullptr;
  try {
    return nlohmann::json::parse(output.substr(at + 1));
  } catch (const std::exception&) {
    return nullptr;
  }
}

// `pivot move 0.48 0 0` (goal id `id_prefix` + attempt, then `args`) in namespace `ns`, tried
// again while it ends with exit 5 "no operator_gateway" (RunDiscoveringClient).
MoveOutcome RunMove(NetnsHosts& net, const std::string& ns, const std::string& id_prefix,
                    const std::vector<std::string>& args, const Env& env, int attempts, bool* gateway_seen,
                    std::string* misses) {
  MoveOutcome out;
  out.run = RunDiscoveringClient(
      net.Ns(ns),
      [&](int attempt) {
        std::vector<std::string> argv = {"pivot", "move", "0.48", "0", "0", "--id", id_prefix + std::to_string(attempt)};
        argv.insert(argv.end(), args.begin(), args.end());
        return argv;
      },
      env, 220s, "no operator_gateway", attempts, misses);
  *gateway_seen = out.run.output.find("no operator_gateway") == std::string::npos;
  out.final_state = FinalJson(out.run.output);
  return out;
}

// Exit 5 "no operator_gateway" here means the gateway was not discovered within pivot move's
// 10 s (nothing was sent); the mesh may still be starting, so try again a few times.
MoveOutcome RunGoal(NetnsHosts& net, const Env& env, bool* gateway_seen) {
  return RunMove(net, "op", "netns-ahead-", {"--answer-timeout", "60", "--json"}, env, 4, gateway_seen, nullptr);
}

class DeploymentNetnsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = NetnsUnavailable(); !why.empty()) GTEST_SKIP() << why;
  }
};

void GoalAcrossHosts(bool require_success) {
  NetnsHosts net("pvd80");
  Processes procs("deployment_netns_80");
  const Env env = {{"PIVOT_PROFILE", DeployDir() + "/profiles/discovery/client.xml"},
                   {"PIVOT_DOMAIN", std::to_string(kDomain)}};
  procs.Start("discovery_server", net.Ns("ds"), {"fastdds", "discovery", "-i", "0", "-l", "10.80.0.1", "-p", "11811"},
              {});
  procs.StartRobot(net.Ns("robot"), kDomain, env, env, env);
  procs.StartGateway(net.Ns("op"), kDomain, env);
  const long long rx_before = net.RxBytes("op");

  bool gateway_seen = false;
  const MoveOutcome move = RunGoal(net, env, &gateway_seen);
  const std::string& out = move.run.output;
  std::printf("pivot move exit %d; final state %s\n", move.run.exit_code,
              move.final_state.is_null() ? "(none)" : move.final_state.dump().c_str());
  ASSERT_TRUE(gateway_seen) << "the operator host never discovered the gateway through the server\n"
                            << out << procs.Logs();
  // ACCEPTED, then EXECUTING progress, then one terminal state.
  ASSERT_NE(out.find("ACCEPTED"), std::string::npos) << out << procs.Logs();
  EXPECT_GE(Count(out, "EXECUTING"), 2) << out;
  ASSERT_FALSE(move.final_state.is_null()) << out << procs.Logs();
  const std::string status = move.final_state.value("status", "");
  EXPECT_TRUE(status == "SUCCEEDED" || status == "ABORTED" || status == "CANCELED") << status << "\n" << out;
  EXPECT_GT(move.final_state.value("steps_planned", 0u), 0u) << out;
  // The operator host's only link carried the mesh's traffic (not shared memory or loopback).
  const long long rx_after = net.RxBytes("op");
  EXPECT_GT(rx_after - rx_before, 100 * 1024) << "operator host eth0 received " << rx_after - rx_before << " bytes";
  EXPECT_TRUE(procs.AllRunning()) << procs.Logs();
  if (require_success) {
    EXPECT_EQ(status, "SUCCEEDED") << move.final_state.value("reason", "") << "\n" << procs.Log("operator_gateway");
    EXPECT_EQ(move.run.exit_code, 0);
  }
}

}  // namespace

TEST_F(DeploymentNetnsTest, GoalAcrossThreeHostsThroughDiscoveryServer) { GoalAcrossHosts(true); }

namespace {

// A robot host's hrp2_gateway (realtime: it publishes state on its own) with `host_profile`
// in namespace `host`, and `pivot echo` of its state with `client_profile` in namespace
// `client`: discovery and data across the namespaces' link.
void StateReachesOtherHost(const std::string& prefix, int domain, const std::string& host,
                           const std::string& host_profile, const std::string& client,
                           const std::string& client_profile) {
  NetnsHosts net(prefix);
  Processes procs("deployment_" + prefix);
  const std::string d = std::to_string(domain);
  procs.Start("hrp2_gateway", net.Ns(host), {"hrp2_gateway", "--domain", d, "--mode", "realtime"},
              {{"PIVOT_PROFILE", host_profile}});
  const long long rx_before = net.RxBytes(client);
  std::string misses;
  const auto echo = RunDiscoveringClient(
      net.Ns(client),
      [](int) { return std::vector<std::string>{"pivot", "echo", "pivot/robot/state", "--count", "20",
                                                "--discovery-timeout", "30"}; },
      {{"PIVOT_PROFILE", client_profile}, {"PIVOT_DOMAIN", d}}, 90s, "no writer of", 3, &misses);
  if (!misses.empty()) std::printf("the client needed more than one start:\n%s\n", misses.c_str());
  EXPECT_EQ(echo.exit_code, 0) << echo.output.substr(0, 3000) << misses << procs.Logs();
  EXPECT_GT(net.RxBytes(client) - rx_before, 20 * 1000) << "the state did not come over the link";
  EXPECT_TRUE(procs.AllRunning()) << procs.Logs();
}

}  // namespace

// Unicast peers (deploy/profiles/discovery/unicast_peers.xml): no multicast, no server.
TEST_F(DeploymentNetnsTest, UnicastPeersAcrossHosts) {
  const std::string profile = DeployDir() + "/profiles/discovery/unicast_peers.xml";
  StateReachesOtherHost("pvd82", 82, "robot", profile, "op", profile);
}

// An operator on another network over TCP: the operator host listens on 10.80.0.3:5100
// (tcp_gateway.xml); the remote operator (here in the server's namespace, an address the robot
// host never talks to) connects out with TCP only (tcp_remote_operator.xml).
TEST_F(DeploymentNetnsTest, RemoteOperatorOverTcp) {
  StateReachesOtherHost("pvd83", 83, "op", DeployDir() + "/profiles/discovery/tcp_gateway.xml", "ds",
                        DeployDir() + "/profiles/discovery/tcp_remote_operator.xml");
}

// A remote operator's goal over TCP, to the end: the robot's services and operator_gateway run
// on the operator host ("op"; the gateway with tcp_gateway.xml: the mesh side as usual, plus a
// TCP listener on 10.80.0.3:5100), `pivot move` in another namespace with
// tcp_remote_operator.xml (TCP only, connecting out to that listener).
TEST_F(DeploymentNetnsTest, RemoteOperatorGoalOverTcpSucceeds) {
  NetnsHosts net("pvd88");
  Processes procs("deployment_netns_88");
  const int domain = 88;
  const Env mesh = {{"PIVOT_DOMAIN", std::to_string(domain)}};
  procs.StartRobot(net.Ns("op"), domain, mesh, mesh, mesh);
  procs.StartGateway(net.Ns("op"), domain,
                     {{"PIVOT_PROFILE", DeployDir() + "/profiles/discovery/tcp_gateway.xml"},
                      {"PIVOT_DOMAIN", std::to_string(domain)}});
  const Env remote = {{"PIVOT_PROFILE", DeployDir() + "/profiles/discovery/tcp_remote_operator.xml"},
                      {"PIVOT_DOMAIN", std::to_string(domain)}};
  const long long rx_before = net.RxBytes("ds");
  // About one TCP-only client start in ten never discovers its server (Fast DDS 2.9,
  // docs/deployment.md §3): up to three clients are started, and what a missed one saw is
  // printed.
  bool gateway_seen = false;
  std::string misses;
  const MoveOutcome move = RunMove(net, "ds", "tcp-remote-",
                                   {"--answer-timeout", "60", "--wait", "30", "--json"}, remote, 3, &gateway_seen,
                                   &misses);
  const RunResult& r = move.run;
  if (!misses.empty()) std::printf("the remote operator needed more than one client:\n%s\n", misses.c_str());
  EXPECT_EQ(r.exit_code, 0) << "expected SUCCEEDED (exit 0)\n" << r.output << misses << procs.Logs();
  ASSERT_FALSE(move.final_state.is_null()) << r.output << misses;
  EXPECT_EQ(move.final_state.value("status", ""), "SUCCEEDED") << r.output;
  EXPECT_GT(Count(r.output, "EXECUTING"), 1) << r.output;
  EXPECT_GT(net.RxBytes("ds") - rx_before, 10 * 1024) << "the remote operator's link carried the goal states";
  EXPECT_TRUE(procs.AllRunning()) << procs.Logs();
}

// client.xml leaves the server as the only way to discover: with the robot host up and no
// server, the operator host sees no topic; once the server runs, it sees the robot's.
TEST_F(DeploymentNetnsTest, DiscoveryOnlyThroughTheServer) {
  NetnsHosts net("pvd87");
  Processes procs("deployment_pvd87");
  const Env env = {{"PIVOT_PROFILE", DeployDir() + "/profiles/discovery/client.xml"}, {"PIVOT_DOMAIN", "87"}};
  procs.Start("hrp2_gateway", net.Ns("robot"), {"hrp2_gateway", "--mode", "realtime"}, env);
  // pivot topics lists every endpoint, so it is a SUPER_CLIENT (a plain client only hears of
  // endpoints matching its own, and pivot topics has none).
  const Env lister = {{"PIVOT_PROFILE", DeployDir() + "/profiles/discovery/super_client.xml"}, {"PIVOT_DOMAIN", "87"}};
  const auto topics = [&] {
    return RunCommand(InNs(net.Ns("op"), {"pivot", "topics", "--wait", "3", "--json"}), lister, 60s);
  };
  const auto without = topics();
  EXPECT_EQ(without.exit_code, 0) << without.output;
  EXPECT_EQ(without.output.find("pivot/robot/state"), std::string::npos) << "discovered without the server:\n"
                                                                         << without.output;
  procs.Start("discovery_server", net.Ns("ds"), {"fastdds", "discovery", "-i", "0", "-l", "10.80.0.1", "-p", "11811"},
              {});
  // The robot's client pings the server every 0.5 s; give discovery a few tries.
  bool seen = false;
  std::string last;
  for (int i = 0; i < 5 && !seen; ++i) {
    const auto with = topics();
    last = with.output;
    seen = with.output.find("pivot/robot/state") != std::string::npos;
  }
  EXPECT_TRUE(seen) << last << procs.Logs();
  EXPECT_TRUE(procs.AllRunning()) << procs.Logs();
}
