// Benchmark of the Bullet backend alone: one 1 ms physics step (solver + contacts + sensor
// accumulation) and one 5 ms control period (5 physics steps + sample assembly), robot standing
// in half-sitting with the box in front of it and the arms reaching for it.
//
//   build/bin/bench_sim_bullet [--benchmark_repetitions=N]
//
// Reports, besides Google Benchmark's mean, the median and p99 of a manually timed loop and the
// real-time factor (simulated time / wall time) of the backend alone.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <benchmark/benchmark.h>

#include "pivot/sim/bullet_backend.h"

namespace {

using pivot::sim::BulletBackend;
using pivot::sim::BulletOptions;
using pivot::sim::JointTargets;
using pivot::sim::RobotSample;

std::unique_ptr<BulletBackend> MakeBackend(bool box) {
  BulletOptions o;
  o.box.enabled = box;
  auto b = std::make_unique<BulletBackend>(o);
  std::string err;
  if (!b->Configure(&err) || !b->Activate(&err)) {
    std::fprintf(stderr, "configure failed: %s\n", err.c_str());
    std::exit(1);
  }
  return b;
}

void BM_ControlPeriod(benchmark::State& state) {
  auto b = MakeBackend(state.range(0) != 0);
  JointTargets t;
  t.q = pivot::sim::HalfSittingPosture();
  RobotSample s;
  for (auto _ : state) {
    b->Write(t);
    b->Advance();
    b->Read(&s);
    benchmark::DoNotOptimize(s);
  }
  state.counters["rtf"] = benchmark::Counter(
      state.iterations() * pivot::sim::kControlPeriod, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ControlPeriod)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Manual percentiles: per 5 ms control period, divided by the substeps for the per-1 ms figure.
void Percentiles() {
  for (int box = 0; box <= 1; ++box) {
    auto b = MakeBackend(box != 0);
    JointTargets t;
    t.q = pivot::sim::HalfSittingPosture();
    RobotSample s;
    const int n = 4000;  // 20 s of simulated time
    std::vector<double> us;
    us.reserve(n);
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < n; ++k) {
      const auto a = std::chrono::steady_clock::now();
      b->Write(t);
      b->Advance();
      b->Read(&s);
      const auto e = std::chrono::steady_clock::now();
      us.push_back(std::chrono::duration<double, std::micro>(e - a).count());
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::sort(us.begin(), us.end());
    const double substeps = pivot::sim::kControlPeriod / b->options().physics_dt;
    std::printf(
        "box=%d  per 1 ms physics step (+sensors): median %.1f us  p99 %.1f us | per 5 ms period: "
        "median %.1f us  p99 %.1f us  max %.1f us | RTF %.2f\n",
        box, us[n / 2] / substeps, us[n * 99 / 100] / substeps, us[n / 2], us[n * 99 / 100],
        us.back(), n * pivot::sim::kControlPeriod / wall);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Percentiles();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
