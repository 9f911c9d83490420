#pragma once
// Timing statistics of a periodic loop, written by the loop thread and read by the
// heartbeat thread. The loop side is wait-free and allocation-free (fixed ring of atomics),
// so it is safe on the 5 ms control thread.
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

namespace pivot::mesh {

struct LoopStatsSnapshot {
  uint64_t cycles = 0;
  double period_mean_us = 0;
  double period_p99_us = 0;
  double work_p99_us = 0;
  uint64_t overruns = 0;
};

class LoopMonitor {
 public:
  /// `period` is the nominal cycle period used to count overruns (0: none counted).
  explicit LoopMonitor(std::chrono::nanoseconds period = std::chrono::nanoseconds(0))
      : period_ns_(period.count()) {}

  /// Call at the start of each cycle body.
  void BeginCycle() {
    const int64_t now = Now();
    const int64_t last = last_start_ns_;
    last_start_ns_ = now;
    current_start_ns_ = now;
    if (last != 0) period_ns_at_[index_ % kWindow].store(now - last, std::memory_order_relaxed);
  }

  /// Call at the end of each cycle body.
  void EndCycle() {
    const int64_t work = Now() - current_start_ns_;
    work_ns_at_[index_ % kWindow].store(work, std::memory_order_relaxed);
    if (period_ns_ > 0 && work > period_ns_) overruns_.fetch_add(1, std::memory_order_relaxed);
    ++index_;
    cycles_.store(index_, std::memory_order_release);
  }

  /// Statistics over the last kWindow cycles (any thread).
  LoopStatsSnapshot Snapshot() const;

  static constexpr int kWindow = 1024;

 private:
  static int64_t Now() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  int64_t period_ns_;
  int64_t last_start_ns_ = 0;
  int64_t current_start_ns_ = 0;
  uint64_t index_ = 0;
  std::atomic<uint64_t> cycles_{0};
  std::atomic<uint64_t> overruns_{0};
  std::array<std::atomic<int64_t>, kWindow> period_ns_at_{};
  std::array<std::atomic<int64_t>, kWindow> work_ns_at_{};
};

/// p-th percentile (0..100) of `values` by nearest rank; sorts a copy. For statistics
/// threads and benchmarks, not for loop threads.
double Percentile(std::vector<double> values, double p);

}  // namespace pivot::mesh
