// Cost of scoring a recorded scene: ComputeSummary on a synthetic recording of 60 sim seconds
// (12,000 steps of state, truth and status, the synthetic profiles repeated), and the parser on
// a typical scenario file. Not a test: run build/bin/bench_scenario_summary.
#include <cstdio>

#include <benchmark/benchmark.h>

#include "../test/synthetic_recording.h"
#include "pivot/scenario/expectations.h"
#include "pivot/scenario/scenario.h"

namespace {

using namespace pivot::scenario;

void BM_ComputeSummary60s(benchmark::State& state) {
  const synthetic::Fixture fx;
  const std::string path = synthetic::TempPath("bench.mcap");
  synthetic::Options opt;
  opt.steps = 12000;
  synthetic::WriteRecording(fx, path, opt);
  const ScenarioSpec spec = ParseScenario("goals:\n  - {target: [0.5, 0, 0]}\n", "bench.yaml");
  RunInfo run;
  run.wall_time_s = 10.0;
  for (auto _ : state) {
    auto s = ComputeSummary(spec, path, run);
    benchmark::DoNotOptimize(s);
  }
  state.counters["steps"] = 12000;
  std::remove(path.c_str());
}
BENCHMARK(BM_ComputeSummary60s)->Unit(benchmark::kMillisecond);

void BM_ParseScenario(benchmark::State& state) {
  const std::string text = R"(name: table2
box: {size: [0.2, 0.35, 1.2], mass: 3, pose: [0.38, 0, 0], friction: 0.5}
grasp: {height: 0.62, force: 25}
sequence:
  - {type: incline, axis: [3, -1, 0], angle_deg: 5, duration: 1, vertex: near_right}
  - {type: rotate, axis: [0, 0, 1], angle_deg: -15, duration: 3, vertex: near_right}
  - {type: incline, axis: [3, -1, 0], angle_deg: -5, duration: 1, vertex: near_right}
  - {type: incline, axis: [3, 1, 0], angle_deg: -5, duration: 1, vertex: near_left}
  - {type: rotate, axis: [0, 0, 1], angle_deg: 15, duration: 3, vertex: near_left}
  - {type: incline, axis: [3, 1, 0], angle_deg: 5, duration: 1, vertex: near_left}
  - {type: step, distance: 0.05}
expect:
  fell: false
  box.error_vs_plan[0]: {abs_max: 0.02}
  contact_force.right.settle_time_s: {max: 1.0}
  balance.max_ps_error_m: {max: 0.02}
)";
  for (auto _ : state) {
    auto s = ParseScenario(text, "table2.yaml");
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_ParseScenario)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
