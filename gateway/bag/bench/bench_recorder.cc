// Recorder throughput through DDS: a child process publishes state-sized messages
// (pivot::robot::RobotState, ~1 KB) at a fixed rate; this process records them with
// pivot::bag::Recorder into an MCAP file and reports received / written / dropped / lost and
// the achieved rate.
//
//   bench_recorder [--rate 20000] [--count 100000] [--domain 91] [--out /tmp/bench_recorder.mcap]
#include <CLI/CLI.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <thread>

#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/bag/recorder.h"
#include "pivot/mesh/profiles.h"
#include "pivot/mesh/service.h"

namespace {

using namespace pivot::mesh;
using Clock = std::chrono::steady_clock;


int Publish(int domain, double rate, int count) {
  Node node(Node::Options::For("bench-publisher", domain));
  auto& writer = node.CreateWriter<pivot::robot::RobotStatePubSubType>("pivot/bench/state", profile::kBulk);
  if (!writer.WaitForReaders(1, std::chrono::seconds(30))) return 2;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let the reader side match too
  pivot::robot::RobotState state;
  for (int i = 0; i < 30; ++i) state.q()[i] = 0.01 * i;
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rate));
  const auto t0 = Clock::now();
  for (int k = 0; k < count; ++k) {
    std::this_thread::sleep_until(t0 + k * period);
    state.step(static_cast<uint64_t>(k));
    writer.Write(state);
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("published %d messages in %.3f s (%.0f msg/s)\n", count, s, count / s);
  std::fflush(stdout);
  WaitForAcknowledgments(writer.dds(), std::chrono::seconds(10));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"recorder throughput through DDS"};
  double rate = 20000;
  int count = 100000;
  int domain = 91;
  std::string out = "/tmp/bench_recorder.mcap";
  bool publish = false;
  app.add_option("--rate", rate, "messages per second (default 20000)");
  app.add_option("--count", count, "messages (default 100000)");
  app.add_option("--domain", domain, "DDS domain (default 91)");
  app.add_option("--out", out, "MCAP file to write");
  app.add_flag("--publish", publish, "run as the publisher (started automatically)");
  CLI11_PARSE(app, argc, argv);
  if (publish) return Publish(domain, rate, count);

  TopicWatcher watcher;
  auto options = Node::Options::For("bench-recorder", domain);
  options.on_discovery = [&watcher](const DiscoveredEndpoint& e) { watcher.OnDiscovery(e); };
  Node node(options);
  pivot::bag::RecorderOptions ro;
  ro.output = out;
  ro.topics = {"pivot/bench/state"};
  ro.domain = domain;
  pivot::bag::Recorder recorder(node, watcher, ro);

  const pid_t child = fork();
  if (child == 0) {
    const std::string r = std::to_string(rate), c = std::to_string(count), d = std::to_string(domain);
    execl("/proc/self/exe", argv[0], "--publish", "--rate", r.c_str(), "--count", c.c_str(), "--domain",
          d.c_str(), nullptr);
    _exit(127);
  }
  const auto& counters = recorder.counters();
  Clock::time_point first{}, last{};
  uint64_t seen = 0;
  int status = 0;
  bool child_done = false;
  auto quiet_since = Clock::now();
  for (;;) {
    recorder.Poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const uint64_t now_seen = counters.received.load();
    if (now_seen != seen) {
      if (seen == 0) first = Clock::now();
      last = Clock::now();
      seen = now_seen;
      quiet_since = Clock::now();
    }
    if (!child_done && waitpid(child, &status, WNOHANG) == child) child_done = true;
    if (child_done && Clock::now() - quiet_since > std::chrono::seconds(1)) break;
    if (!child_done && seen == 0 && Clock::now() - quiet_since > std::chrono::seconds(60)) {
      kill(child, SIGKILL);
      std::fprintf(stderr, "no data within 60 s\n");
      return 1;
    }
  }
  recorder.Stop();
  const double span = std::chrono::duration<double>(last - first).count();
  std::printf("recorded: received %lu written %lu dropped %lu lost %lu (late join %lu) of %d sent; %.0f msg/s over %.2f s\n",
              static_cast<unsigned long>(counters.received.load()), static_cast<unsigned long>(counters.written.load()),
              static_cast<unsigned long>(counters.dropped.load()), static_cast<unsigned long>(counters.lost.load()),
              static_cast<unsigned long>(counters.late_join.load()), count,
              span > 0 ? static_cast<double>(counters.written.load()) / span : 0.0, span);
  return counters.written.load() == static_cast<uint64_t>(count) ? 0 : 1;
}
