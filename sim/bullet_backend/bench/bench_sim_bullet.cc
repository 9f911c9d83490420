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
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <benchmark/benchmark.h>

#include "pivot/sim/bullet_backend.h"

namespace {

using pivot::sim::BulletBackend;
using pivot::sim::BulletOptions;
using pivot::sim::JointTargets;
using pivot::sim::RobotSample;

std::unique_ptr<BulletBackend> MakeBackend(bool box, bool hybrid = false) {
  BulletOptions o;
  o.box.enabled = box;
  if (hybrid) o.servo_mode = BulletOptions::ServoMode::kHybrid;
  auto b = std::make_unique<BulletBackend>(o);
  std::string err;
  if (!b->Configure(&err) || !b->Activate(&err)) {
    std::fprintf(stderr, "configure failed: %s\n", err.c_str());
    std::exit(1);
  }
  return b;
}

void BM_ControlPeriod(benchmark::State& state) {
  auto b = MakeBackend(state.range(0) != 0, state.range(1) != 0);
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
// Args: box present, servo mode (0 kMotor = default, 1 kHybrid).
BENCHMARK(BM_ControlPeriod)
    ->ArgNames({"box", "hybrid"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMicrosecond);

double ThreadCpuUs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

// Manual percentiles per 5 ms control period (divided by the substeps for the per-1 ms
// figure), in wall time and in thread CPU time: on a shared machine the wall figures include
// preemption by other processes, the CPU figures do not.
void Percentiles() {
  for (int variant = 0; variant < 3; ++variant) {
    const bool box = variant > 0, hybrid = variant == 2;
    auto b = MakeBackend(box, hybrid);
    JointTargets t;
    t.q = pivot::sim::HalfSittingPosture();
    RobotSample s;
    const int n = 4000;  // 20 s of simulated time
    std::vector<double> wall_us, cpu_us;
    wall_us.reserve(n);
    cpu_us.reserve(n);
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = ThreadCpuUs();
    for (int k = 0; k < n; ++k) {
      const auto a = std::chrono::steady_clock::now();
      const double ca = ThreadCpuUs();
      b->Write(t);
      b->Advance();
      b->Read(&s);
      cpu_us.push_back(ThreadCpuUs() - ca);
      wall_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count());
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = (ThreadCpuUs() - c0) * 1e-6;
    std::sort(wall_us.begin(), wall_us.end());
    std::sort(cpu_us.begin(), cpu_us.end());
    const double sub = pivot::sim::kControlPeriod / b->options().physics_dt;
    const double sim = n * pivot::sim::kControlPeriod;
    std::printf(
        "box=%d hybrid=%d | per 1 ms physics step + sensors: CPU median %.1f us p99 %.1f us; "
        "wall median %.1f us p99 %.1f us | RTF (CPU) %.2f, RTF (wall) %.2f\n",
        box, hybrid, cpu_us[n / 2] / sub, cpu_us[n * 99 / 100] / sub, wall_us[n / 2] / sub,
        wall_us[n * 99 / 100] / sub, sim / cpu, sim / wall);
  }
}

}  // namespace

// DESIGN §10 calibration point on the current machine load: the bare 30-joint floating-base
// multibody, 30 motors, 50 iterations, no contacts (no floor, no box; the robot falls freely).
void Calibration() {
  BulletOptions o;
  o.box.enabled = false;
  o.floor_enabled = false;
  o.solver_iterations = 50;
  BulletBackend b(o);
  std::string err;
  if (!b.Configure(&err) || !b.Activate(&err)) std::exit(1);
  JointTargets t;
  t.q = pivot::sim::HalfSittingPosture();
  const int n = 1000;
  std::vector<double> cpu_us;
  for (int k = 0; k < n; ++k) {
    const double a = ThreadCpuUs();
    b.Write(t);
    b.Advance();
    cpu_us.push_back(ThreadCpuUs() - a);
  }
  std::sort(cpu_us.begin(), cpu_us.end());
  std::printf("calibration (bare multibody, 30 motors, 50 iterations, no contacts): CPU median "
              "%.1f us per 1 ms step (DESIGN reference ~140 us on an idle machine)\n",
              cpu_us[n / 2] / 5.0);
}

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Calibration();
  Percentiles();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
