// DDS round trip of a state-sized message between two processes on one host:
// ping sends a RobotState (~1 KB), pong (a child process, this same executable) sends it
// straight back, ping measures send -> receive. Two modes: paced at 200 Hz like the control
// loop, and flat out (next ping as soon as the previous pong arrives).
//
//   bench_mesh_roundtrip [--count N] [--domain D]
#include <CLI/CLI.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <condition_variable>
#include <cstdio>
#include <thread>

#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/mesh/loop_stats.h"
#include "pivot/mesh/node.h"
#include "pivot/mesh/profiles.h"
#include "pivot/mesh/service.h"

namespace {

using namespace pivot::mesh;
using pivot::robot::RobotState;
using pivot::robot::RobotStatePubSubType;
using Clock = std::chrono::steady_clock;


int RunPong(int domain, const StopToken& stop) {
  Node node(Node::Options::For("bench-pong", domain));
  auto& writer = node.CreateWriter<RobotStatePubSubType>("pivot/bench/pong", profile::kStream);
  node.CreateReader<RobotStatePubSubType>(
      "pivot/bench/ping", profile::kStream,
      [&writer](const RobotState& s, const SampleMeta&) { writer.Write(s); });
  while (!stop.WaitFor(std::chrono::milliseconds(100))) {
  }
  return 0;
}

struct Result {
  std::vector<double> rtt_us;
  int lost = 0;
};

Result RunPing(Node& node, Writer<RobotStatePubSubType>& writer, std::mutex& mutex,
               std::condition_variable& cv, uint64_t& last_echo, Clock::time_point& echo_time,
               int count, bool paced) {
  Result result;
  RobotState state;
  for (int i = 0; i < 30; ++i) state.q()[i] = 0.01 * i;
  auto next = Clock::now();
  for (int k = 1; k <= count; ++k) {
    if (paced) {
      next += std::chrono::microseconds(5000);
      std::this_thread::sleep_until(next);
    }
    state.step(static_cast<uint64_t>(k));
    const auto sent = Clock::now();
    writer.Write(state);
    std::unique_lock<std::mutex> lock(mutex);
    if (!cv.wait_for(lock, std::chrono::milliseconds(500), [&] { return last_echo >= static_cast<uint64_t>(k); })) {
      ++result.lost;
      continue;
    }
    result.rtt_us.push_back(std::chrono::duration<double, std::micro>(echo_time - sent).count());
  }
  (void)node;
  return result;
}

void Report(const char* mode, const Result& r) {
  std::printf("%-10s samples %6zu  lost %3d  p50 %7.1f us  p99 %7.1f us  max %8.1f us\n", mode,
              r.rtt_us.size(), r.lost, Percentile(r.rtt_us, 50), Percentile(r.rtt_us, 99),
              Percentile(r.rtt_us, 100));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DDS state-sized ping-pong round trip between two processes"};
  int count = 4000;
  int domain = 90;
  bool pong = false;
  app.add_option("--count", count, "round trips per mode (default 4000)");
  app.add_option("--domain", domain, "DDS domain (default 90)");
  app.add_flag("--pong", pong, "run as the echoing peer (started automatically)");
  CLI11_PARSE(app, argc, argv);
  InstallStopSignals();
  StopToken& stop = ProcessStopToken();
  if (pong) return RunPong(domain, stop);

  const pid_t child = fork();
  if (child == 0) {
    sigset_t none;
    sigemptyset(&none);
    pthread_sigmask(SIG_SETMASK, &none, nullptr);
    const std::string d = std::to_string(domain);
    execl("/proc/self/exe", argv[0], "--pong", "--domain", d.c_str(), nullptr);
    _exit(127);
  }
  int code = 0;
  {
    Node node(Node::Options::For("bench-ping", domain));
    std::mutex mutex;
    std::condition_variable cv;
    uint64_t last_echo = 0;
    Clock::time_point echo_time;
    auto& writer = node.CreateWriter<RobotStatePubSubType>("pivot/bench/ping", profile::kStream);
    auto& reader = node.CreateReader<RobotStatePubSubType>(
        "pivot/bench/pong", profile::kStream, [&](const RobotState& s, const SampleMeta&) {
          const auto now = Clock::now();
          {
            std::lock_guard<std::mutex> lock(mutex);
            last_echo = s.step();
            echo_time = now;
          }
          cv.notify_one();
        });
    if (!writer.WaitForReaders(1, std::chrono::seconds(30)) ||
        !reader.WaitForWriters(1, std::chrono::seconds(30))) {
      std::fprintf(stderr, "pong did not match within 30 s\n");
      code = 1;
    } else {
      RobotState probe;
      std::printf("message: pivot::robot::RobotState, %zu bytes serialized\n",
                  RobotState::getCdrSerializedSize(probe) + 4);
      // Warm up discovery, caches and page faults before measuring.
      RunPing(node, writer, mutex, cv, last_echo, echo_time, 200, false);
      const auto paced = RunPing(node, writer, mutex, cv, last_echo, echo_time, count, true);
      {
        std::lock_guard<std::mutex> lock(mutex);
        last_echo = 0;
      }
      const auto flat = RunPing(node, writer, mutex, cv, last_echo, echo_time, count * 5, false);
      Report("200 Hz", paced);
      Report("flat out", flat);
      code = (paced.lost == 0 && flat.lost == 0) ? 0 : 1;
    }
  }
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
  return code;
}
