// Benchmarks of the pivot geometry: planning a 1 m goal (forward, and forward with a turn and
// offset) and a 30 deg turn in place, predicting the Table 2 sequence, and sampling the
// trajectory (the controller's per-cycle call). Run: build/bin/bench_pivot_geometry
#include <benchmark/benchmark.h>

#include "pivot/pivot_geometry/pivot_motion.h"
#include "pivot/pivot_geometry/pivot_planner.h"

namespace pg = pivot::pivot_geometry;

namespace {

const pg::BoxGeometry kBox(0.2, 0.35, 1.2);

// Plans start -> target with the default options once per iteration.
void BM_Plan(benchmark::State& state, pg::FloorPose start, pg::FloorPose target) {
  int primitives = 0;
  for (auto _ : state) {
    pg::Plan plan = pg::PlanPivotSequence(kBox, start, target);
    if (!plan.ok) state.SkipWithError(plan.reason.c_str());
    primitives = plan.summary.primitives;
    benchmark::DoNotOptimize(plan);
  }
  state.counters["primitives"] = primitives;
}
BENCHMARK_CAPTURE(BM_Plan, 1m_forward, pg::FloorPose{0.4, 0.0, 0.0}, pg::FloorPose{1.4, 0.0, 0.0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Plan, 1m_with_turn, pg::FloorPose{0.4, 0.0, 0.0}, pg::FloorPose{1.3, 0.4, 0.5})
    ->Unit(benchmark::kMillisecond);
// +30 deg in place: near - far - near (PlannerOptions::far_vertex_turns).
BENCHMARK_CAPTURE(BM_Plan, 30deg_in_place, pg::FloorPose{0.38, 0.0, 0.0},
                  pg::FloorPose{0.38, 0.0, 0.5236})
    ->Unit(benchmark::kMillisecond);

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
