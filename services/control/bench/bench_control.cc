// Cost of one PivotController::Update (the whole 5 ms control step: FK of the measurement, forces,
// p_s, state machine, impedance, balance, stepping, one whole-body IK iteration), over complete
// paper scenes (Table 2 + a 50 mm step pair) on the kinematic plant of the tests. Reports p50 /
// p99 / max of the per-call wall time as counters (budget DESIGN §10: <= 200 us p99). Also one
// whole-body IK step and one ArmReachEvaluator pass over the Table 2 cycle.
#include <algorithm>
#include <chrono>
#include <vector>

#include <benchmark/benchmark.h>

#include "../test/test_common.h"
#include "pivot/control/arm_reach.h"
#include "pivot/control/pivot_controller.h"

namespace pivot::control {
namespace {

void BM_PivotControllerUpdate(benchmark::State& state) {
  const auto& m = testing::TheModel();
  PivotController c(m, ControllerOptions());
  const pivot_geometry::BoxGeometry box(0.2, 0.35, 1.2);
  std::vector<pivot_geometry::PivotStep> steps = pivot_geometry::PaperTable2Sequence();
  steps.push_back(pivot_geometry::PivotStep::RobotStep(0.05, 0.0));
  const pivot_geometry::FloorPose initial{0.38, 0.0, 0.0};
  std::string why;
  if (!c.LoadPlan(box, initial, steps, &why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  testing::KinematicPlant plant(m);
  plant.hand_vertical_load = 10.0;
  const robot_model::ConfigVector q0 = plant.q();
  ControllerOutputs out;
  auto box_pose = pivot_geometry::BoxPose3::FromFloor(initial);
  c.Start();
  int scenes = 0, faults = 0;
  std::vector<double> samples;
  samples.reserve(1 << 20);
  for (auto _ : state) {
    if (out.phase == Phase::kDone || out.phase == Phase::kFault) {  // next scene
      ++scenes;
      if (out.phase == Phase::kFault) ++faults;
      c.Reset();
      plant.set_q(q0);
      box_pose = pivot_geometry::BoxPose3::FromFloor(initial);
      out = ControllerOutputs();
      c.Start();
    }
    const ControllerInputs in = plant.Sense(c, box, box_pose, 0.62);
    const auto t0 = std::chrono::steady_clock::now();
    c.Update(in, &out);
    const auto t1 = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(s);
    if (samples.size() < samples.capacity()) samples.push_back(s * 1e6);
    plant.Apply(c, out);
    box_pose = out.box_planned;
    benchmark::DoNotOptimize(out.q_command.data());
  }
  if (!samples.empty()) {
    std::sort(samples.begin(), samples.end());
    auto pct = [&](double p) { return samples[static_cast<size_t>(p * (samples.size() - 1))]; };
    state.counters["p50_us"] = pct(0.50);
    state.counters["p99_us"] = pct(0.99);
    state.counters["max_us"] = samples.back();
    state.counters["scenes_done"] = scenes;
    state.counters["faults"] = faults;
  }
}
// ~4 scenes (3700 ticks each) per run.
BENCHMARK(BM_PivotControllerUpdate)->UseManualTime()->Iterations(15000)->Unit(benchmark::kMicrosecond);

void BM_WholeBodyIkStep(benchmark::State& state) {
  const auto& m = testing::TheModel();
  WholeBodyIk ik(m, WholeBodyIkOptions());
  WholeBodyTargets t = testing::GraspTargets(ik, 0.38);
  for (auto _ : state) benchmark::DoNotOptimize(ik.Step(t).com_error);
}
BENCHMARK(BM_WholeBodyIkStep)->Unit(benchmark::kMicrosecond);

// ArmReachEvaluator on the Table 2 cycle (two primitives, 10 s of plan) from the paper's
// stance: the operator gateway's check before each cycle; a stance search is 1 + 5 of these.
void BM_ArmReachTable2(benchmark::State& state) {
  ArmReachEvaluator eval(testing::TheModel(), ArmReachOptions());
  const pivot_geometry::BoxGeometry box(0.2, 0.35, 1.2);
  const std::vector<pivot_geometry::PivotStep> steps = pivot_geometry::PaperTable2Sequence();
  double worst = 0.0;
  for (auto _ : state) worst = eval.Evaluate(box, pivot_geometry::FloorPose{0.38, 0.0, 0.0}, steps).worst();
  state.counters["worst_normal_error_rad"] = worst;
}
BENCHMARK(BM_ArmReachTable2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pivot::control

BENCHMARK_MAIN();
