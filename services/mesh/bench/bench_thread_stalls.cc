// How long this machine keeps a runnable SCHED_FIFO thread off the CPU: one thread per CPU
// (pinned), each at `--priority` via ScopedRealtimePriority, spins on the steady clock and
// counts every gap between two consecutive reads longer than 100 us. Consecutive reads of a
// running thread are well under 1 us apart, so a longer gap is time the thread was not run
// (kernel work or the hypervisor). The replayer's timing (gateway/bag/README.md) is bounded
// by these gaps; this measures them without any DDS in the way.
//
// Each thread spins `--spin-ms` then sleeps `--sleep-ms`, keeping its running share under
// Linux's real-time throttling limit (sched_rt_runtime_us, 95 %) so throttling is not what
// it measures. Sleeps are not counted as gaps.
//
//   bench_thread_stalls [--seconds 30] [--priority 20] [--spin-ms 8] [--sleep-ms 2]
#include <CLI/CLI.hpp>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "pivot/mesh/thread_priority.h"

namespace {

using Clock = std::chrono::steady_clock;

// Gap thresholds of the histogram [us].
constexpr std::array<double, 6> kBins = {100, 500, 1000, 2000, 5000, 10000};

struct Gaps {
  std::array<long, kBins.size()> over{};  // gaps longer than each threshold
  double max_us = 0;
  double spun_s = 0;
  bool realtime = false;
  std::string error;
};

void Spin(int cpu, int priority, double seconds, double spin_ms, double sleep_ms, Gaps* out) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  pivot::mesh::ScopedRealtimePriority rt(priority);
  out->realtime = rt.active();
  out->error = rt.error();
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  const auto spin = std::chrono::duration<double, std::milli>(spin_ms);
  for (auto burst = Clock::now(); burst < end; burst = Clock::now()) {
    auto last = burst;
    for (auto now = last; now - burst < spin; last = now) {
      now = Clock::now();
      const double gap = std::chrono::duration<double, std::micro>(now - last).count();
      if (gap > kBins[0]) {
        out->max_us = std::max(out->max_us, gap);
        for (size_t b = 0; b < kBins.size(); ++b) out->over[b] += gap > kBins[b];
      }
    }
    out->spun_s += std::chrono::duration<double>(last - burst).count();
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(sleep_ms));
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gaps in the running of a spinning SCHED_FIFO thread, one per CPU"};
  double seconds = 30, spin_ms = 8, sleep_ms = 2;
  int priority = 20;
  app.add_option("--seconds", seconds, "how long to measure");
  app.add_option("--priority", priority, "SCHED_FIFO priority (1-99)");
  app.add_option("--spin-ms", spin_ms, "spin this long between sleeps");
  app.add_option("--sleep-ms", sleep_ms, "then sleep this long (keeps the running share under the RT limit)");
  CLI11_PARSE(app, argc, argv);
  if (!(seconds > 0 && spin_ms > 0 && sleep_ms > 0 && spin_ms / (spin_ms + sleep_ms) < 0.95)) {
    std::fprintf(stderr, "need --seconds, --spin-ms, --sleep-ms > 0 and a running share under 95 %%\n");
    return 2;
  }
  const int cpus = static_cast<int>(std::thread::hardware_concurrency());
  std::vector<Gaps> gaps(static_cast<size_t>(cpus));
  std::vector<std::thread> threads;
  for (int c = 0; c < cpus; ++c)
    threads.emplace_back(Spin, c, priority, seconds, spin_ms, sleep_ms, &gaps[static_cast<size_t>(c)]);
  for (auto& t : threads) t.join();
  std::printf("%d CPU(s), %.0f s, spin %.0f ms / sleep %.0f ms, SCHED_FIFO %d\n", cpus, seconds, spin_ms,
              sleep_ms, priority);
  std::printf("cpu  spun_s  >0.1ms  >0.5ms    >1ms    >2ms    >5ms   >10ms   max_ms\n");
  for (int c = 0; c < cpus; ++c) {
    const Gaps& g = gaps[static_cast<size_t>(c)];
    if (!g.realtime) std::printf("cpu %d: not real-time (%s)\n", c, g.error.c_str());
    std::printf("%3d %7.1f", c, g.spun_s);
    for (long n : g.over) std::printf(" %7ld", n);
    std::printf(" %8.2f\n", g.max_us / 1000.0);
  }
  return 0;
}
