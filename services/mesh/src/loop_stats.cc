#include "pivot/mesh/loop_stats.h"

#include <algorithm>
#include <cmath>

namespace pivot::mesh {

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::ceil(p / 100.0 * static_cast<double>(values.size()));
  const auto index = static_cast<size_t>(std::clamp(rank, 1.0, static_cast<double>(values.size())));
  return values[index - 1];
}

LoopStatsSnapshot LoopMonitor::Snapshot() const {
  LoopStatsSnapshot s;
  s.cycles = cycles_.load(std::memory_order_acquire);
  s.overruns = overruns_.load(std::memory_order_relaxed);
  const uint64_t n = std::min<uint64_t>(s.cycles, kWindow);
  std::vector<double> periods;
  std::vector<double> works;
  periods.reserve(n);
  works.reserve(n);
  for (uint64_t i = 0; i < n; ++i) {
    const int64_t period = period_ns_at_[i].load(std::memory_order_relaxed);
    if (period > 0) periods.push_back(static_cast<double>(period) / 1000.0);
    works.push_back(static_cast<double>(work_ns_at_[i].load(std::memory_order_relaxed)) / 1000.0);
  }
  double sum = 0;
  for (double v : periods) sum += v;
  s.period_mean_us = periods.empty() ? 0.0 : sum / static_cast<double>(periods.size());
  s.period_p99_us = Percentile(periods, 99.0);
  s.work_p99_us = Percentile(works, 99.0);
  return s;
}

}  // namespace pivot::mesh
