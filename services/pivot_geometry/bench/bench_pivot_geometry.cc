// Benchmarks of the pivot geometry: planning a 1 m goal (forward, and forward with a turn and
// offset), predicting the Table 2 sequence, and sampling the trajectory (the controller's
// per-cycle call). Run: build/bin/bench_pivot_geometry
#include <benchmark/benchmark.h>

#include "pivot/pivot_geometry/pivot_motion.h"
#include "pivot/pivot_geometry/pivot_planner.h"

namespace pg = pivot::pivot_geometry;

namespace {

const pg::BoxGeometry kBox(0.2, 0.35, 1.2);

void BM_Plan1mForward(benchmark::State& state) {
  const pg::FloorPose start{0.4, 0.0, 0.0}, target{1.4, 0.0, 0.0};
  int primitives = 0;
  for (auto _ : state) {
    pg::Plan plan = pg::PlanPivotSequence(kBox, start, target);
    if (!plan.ok) state.SkipWithError(plan.reason.c_str());
    primitives = plan.summary.primitives;
    benchmark::DoNotOptimize(plan);
  }
  state.counters["primitives"] = primitives;
}
BENCHMARK(BM_Plan1mForward)->Unit(benchmark::kMillisecond);

void BM_Plan1mWithTurn(benchmark::State& state) {
  const pg::FloorPose start{0.4, 0.0, 0.0}, target{1.3, 0.4, 0.5};
  int primitives = 0;
  for (auto _ : state) {
    pg::Plan plan = pg::PlanPivotSequence(kBox, start, target);
    if (!plan.ok) state.SkipWithError(plan.reason.c_str());
    primitives = plan.summary.primitives;
    benchmark::DoNotOptimize(plan);
  }
  state.counters["primitives"] = primitives;
}
BENCHMARK(BM_Plan1mWithTurn)->Unit(benchmark::kMillisecond);

void BM_PredictTable2(benchmark::State& state) {
  const auto seq = pg::PaperTable2Sequence();
  for (auto _ : state) {
    auto pred = pg::PredictSequence(kBox, pg::FloorPose{}, seq);
    benchmark::DoNotOptimize(pred);
  }
}
BENCHMARK(BM_PredictTable2)->Unit(benchmark::kMicrosecond);

void BM_TrajectoryMotionAt(benchmark::State& state) {
  const auto pred = pg::PredictSequence(kBox, pg::FloorPose{}, pg::PaperTable2Sequence());
  double t = 0.0;
  for (auto _ : state) {
    pg::BoxMotion m = pred.trajectory.MotionAt(t);
    benchmark::DoNotOptimize(m);
    t += 0.005;
    if (t > 10.0) t = 0.0;
  }
}
BENCHMARK(BM_TrajectoryMotionAt);

}  // namespace

BENCHMARK_MAIN();
