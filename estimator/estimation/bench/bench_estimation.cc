// Estimator update cost with a full window on the paper's pivot sequence (DESIGN §10 budget:
// update <= 5 ms p99). Each benchmark iteration feeds 100 ms of 5 ms samples (20 samples, one
// update period at 10 Hz) and runs one Update (solve + covariance). The stream is the synthetic
// Table 2 sequence, looped with a time shift, so the window always holds a mix of resting and
// pivoting samples. Counters: p50/p99/max of the update time, the solve and covariance parts,
// and the window size in samples.
#include <malloc.h>

#include <algorithm>
#include <string>
#include <chrono>
#include <vector>

#include <benchmark/benchmark.h>

#include "pivot/estimation/estimator.h"
#include "synthetic.h"

namespace {

using pivot::estimation::Estimator;
using pivot::estimation::EstimatorOptions;
using pivot::estimation::Sample;

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

void BM_Update(benchmark::State& state) {
  pivot::estimation::synthetic::Config cfg;
  const std::vector<Sample> base = pivot::estimation::synthetic::Generate(cfg);
  const double period = base.back().t + cfg.dt;
  EstimatorOptions opt;
  opt.decimation = static_cast<int>(state.range(0));
  opt.compute_covariance = state.range(1) != 0;
  if (state.range(1) > 0) opt.covariance_every_n_updates = static_cast<int>(state.range(1));
  Estimator est(cfg.model, opt);
  size_t k = 0;
  auto next = [&]() {
    Sample s = base[k % base.size()];
    s.t += period * static_cast<double>(k / base.size());
    ++k;
    return s;
  };
  // Fill the window (2 s) and settle.
  for (int i = 0; i < 500; ++i) {
    est.AddSample(next());
    if (i % 20 == 19) est.Update();
  }
  std::vector<double> total, solve, cov, cov_only;
  int window = 0;
  double last_iters = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 20; ++i) est.AddSample(next());
    const pivot::estimation::EstimateSummary s = est.Update();
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(s.estimate.mass);
    total.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    solve.push_back(1e3 * s.solve_time_s);
    cov.push_back(1e3 * s.covariance_time_s);
    if (s.covariance_fresh) cov_only.push_back(1e3 * s.covariance_time_s);
    window = s.window_samples;
    last_iters += s.iterations;
  }
  state.counters["p50_ms"] = Percentile(total, 0.5);
  state.counters["p99_ms"] = Percentile(total, 0.99);
  state.counters["max_ms"] = Percentile(total, 1.0);
  state.counters["solve_p50_ms"] = Percentile(solve, 0.5);
  state.counters["cov_p50_ms"] = Percentile(cov_only, 0.5);
  state.counters["window"] = window;
  state.counters["iters_mean"] = last_iters / static_cast<double>(total.size());
}
// Args: decimation, covariance every N updates (0 = off). The 2 s window always holds 400
// samples (the figure); decimation 4 (the default, with N = 5) puts them in the problem
// as ~100 group means, decimation 1 as 400 residual sets of their own.
BENCHMARK(BM_Update)->Args({4, 5})->Args({4, 1})->Args({4, 0})->Args({2, 5})->Args({1, 5})->Args({1, 0})
    ->Unit(benchmark::kMillisecond)->Iterations(300);

}  // namespace

// --malloc_keep: keep freed memory in the process (no mmap/trim per Solve), as the
// pivot_estimator process may configure glibc; shows how much of the cost is page faults.
int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--malloc_keep") {
      mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
      mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      break;
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
