// Goal-accept latency with and without DDS Security (issue 8): MoveBoxGoal written ->
// GOAL_ACCEPTED seen, against a real operator_gateway process (no controller: every goal
// preempts the previous one, as bench_operator_gateway does). Plain: pivot_default.xml on
// domain 85. Secure: make_pki.sh's profiles on domain 86 (gateway identity for the gateway,
// operator identity for the client; discovery and data AES-GCM encrypted, access control on).
// Each variant's client runs in a forked child, because both profile files name their
// participant "pivot.participant" and Fast DDS loads a profile name once per process.
//   build-*/bin/bench_secure_goal_accept
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <pivot_idl/operator_apiPubSubTypes.h>

#include "pivot/mesh/node.h"
#include "pivot/mesh/profiles.h"
#include "pivot/operator_gateway/idl_adapters.h"
#include "pivot/testing/subprocess.h"

namespace og = pivot::operator_gateway;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kGoals = 200;

// In the child: kGoals goals one after the other, latency of each (s, < 0 if unanswered in 2 s).
std::vector<double> MeasureInThisProcess(int domain, const std::string& profile) {
  auto options = pivot::mesh::Node::Options::For("bench_secure_goal_accept", domain);
  if (!profile.empty()) options.profile_path = profile;
  pivot::mesh::Node node(options);
  og::LoadOperatorProfiles();
  std::mutex mutex;
  std::condition_variable cv;
  std::map<std::string, Clock::time_point> accepted;
  auto& reader = node.CreateReader<pivot::api::GoalStatePubSubType>(
      "pivot/api/goal_state", og::kGoalStateProfile,
      [&](const pivot::api::GoalState& s, const pivot::mesh::SampleMeta&) {
        if (s.status() != pivot::api::GOAL_ACCEPTED) return;
        std::lock_guard<std::mutex> lock(mutex);
        accepted[s.goal_id().to_string()] = Clock::now();
        cv.notify_all();
      });
  auto& writer = node.CreateWriter<pivot::api::MoveBoxGoalPubSubType>("pivot/api/goal", og::kGoalProfile);
  std::vector<double> out;
  if (!writer.WaitForReaders(1, std::chrono::seconds(30)) || !reader.WaitForWriters(1, std::chrono::seconds(30)))
    return out;
  for (int n = 0; n < kGoals; ++n) {
    const std::string id = "bench-sec-" + std::to_string(getpid()) + "-" + std::to_string(n);
    pivot::api::MoveBoxGoal g;
    g.goal_id(id);
    g.target().x(n % 2 ? 0.88 : 0.78);
    const auto t0 = Clock::now();
    writer.Write(g);
    std::unique_lock<std::mutex> lock(mutex);
    if (!cv.wait_for(lock, std::chrono::seconds(2), [&] { return accepted.count(id) > 0; })) {
      out.push_back(-1.0);
      continue;
    }
    out.push_back(std::chrono::duration<double>(accepted[id] - t0).count());
  }
  return out;
}

std::vector<double> MeasureInChild(int domain, const std::string& profile) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    std::vector<double> v;
    try {
      v = MeasureInThisProcess(domain, profile);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench client: %s\n", e.what());
    }
    const auto bytes = static_cast<ssize_t>(v.size() * sizeof(double));
    const bool ok = write(fds[1], v.data(), static_cast<size_t>(bytes)) == bytes;
    close(fds[1]);
    _exit(ok ? 0 : 1);
  }
  close(fds[1]);
  std::vector<double> v;
  double d = 0;
  while (read(fds[0], &d, sizeof d) == static_cast<ssize_t>(sizeof d)) v.push_back(d);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return v;
}

std::string Pki() {
  // Static: one PKI for every case, removed when the program exits.
  static pivot::testing::ScopedTempDir root("bench_secure_pki");
  static const std::string dir = [] {
    const std::string d = root.path() + "/pki";
    const auto r = pivot::testing::RunCommand({"sh", pivot::testing::SourceDir() + "/deploy/security/make_pki.sh", d},
                                              {}, std::chrono::seconds(60));
    return r.exit_code == 0 ? d : std::string();
  }();
  return dir;
}

void BM_GoalAcceptLatency(benchmark::State& state) {
  const bool secure = state.range(0) != 0;
  const int domain = secure ? 86 : 85;
  std::string gateway_profile, client_profile;
  if (secure) {
    if (Pki().empty()) {
      state.SkipWithError("make_pki.sh failed");
      return;
    }
    gateway_profile = Pki() + "/profiles/gateway.xml";
    client_profile = Pki() + "/profiles/operator.xml";
  }
  pivot::testing::ScopedTempDir log_dir("bench_secure_goal");
  const std::string log = log_dir.path() + "/operator_gateway.log";
  std::vector<std::pair<std::string, std::string>> env;
  if (secure) env.emplace_back("PIVOT_PROFILE", gateway_profile);
  pivot::testing::Subprocess gw({"operator_gateway", "--domain", std::to_string(domain)}, env, log);
  std::vector<double> lat;
  for (auto _ : state) {
    lat = MeasureInChild(domain, client_profile);
    double total = 0;
    for (double s : lat) total += std::max(0.0, s);
    state.SetIterationTime(lat.empty() ? 1.0 : total / static_cast<double>(lat.size()));
  }
  if (lat.empty()) {
    log_dir.Keep();
    state.SkipWithError(("no answer from operator_gateway (log " + log + ")").c_str());
    return;
  }
  const long lost = std::count_if(lat.begin(), lat.end(), [](double s) { return s < 0; });
  lat.erase(std::remove_if(lat.begin(), lat.end(), [](double s) { return s < 0; }), lat.end());
  std::sort(lat.begin(), lat.end());
  auto pct = [&](double p) {
    return lat.empty() ? -1.0 : lat[std::min(lat.size() - 1, static_cast<std::size_t>(p * static_cast<double>(lat.size())))];
  };
  state.counters["goals"] = static_cast<double>(lat.size());
  state.counters["p50_ms"] = 1e3 * pct(0.50);
  state.counters["p99_ms"] = 1e3 * pct(0.99);
  state.counters["max_ms"] = lat.empty() ? -1.0 : 1e3 * lat.back();
  state.counters["lost"] = static_cast<double>(lost);
  state.SetLabel(secure ? "DDS Security (PKI-DH, permissions, AES-GCM)" : "plain");
}
BENCHMARK(BM_GoalAcceptLatency)->Arg(0)->Arg(1)->ArgName("secure")->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  const auto dir = std::filesystem::canonical("/proc/self/exe").parent_path().string();
  if (!std::getenv("PIVOT_BIN_DIR")) setenv("PIVOT_BIN_DIR", dir.c_str(), 1);
  if (!std::getenv("PIVOT_SOURCE_DIR")) setenv("PIVOT_SOURCE_DIR", PIVOT_SOURCE_DIR, 1);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
