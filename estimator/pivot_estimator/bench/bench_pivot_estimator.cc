// Cost of the estimator process's own work (not DDS): the sample adapter (forward kinematics +
// wrench conversion) per 5 ms sample, and the pipeline per 100 ms of data (20 state/status
// pairs: join, adapter, inertia compensation, AddSample, one Update, one estimate), on the
// looped synthetic paper run. p50/p99 of the 100 ms blocks are reported as counters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <malloc.h>

#include "pivot/pivot_estimator/pipeline.h"
#include "synthetic_run.h"

namespace {

using namespace pivot::pivot_estimator;

const pivot::robot_model::Model& Robot() {
  static const pivot::robot_model::Model m = pivot::robot_model::LoadModel(pivot::robot_model::DefaultUrdfPath());
  return m;
}

const std::vector<synthetic::SyntheticSample>& Run() {
  static const std::vector<synthetic::SyntheticSample> run = [] {
    std::vector<synthetic::SyntheticSample> v;
    synthetic::RunSynthesizer s(Robot(), synthetic::RunConfig());
    synthetic::SyntheticSample x;
    while (s.Next(&x)) v.push_back(x);
    return v;
  }();
  return run;
}

void BM_AdapterConvert(benchmark::State& state) {
  const auto& run = Run();
  SampleAdapter adapter(Robot());
  pivot::estimation::Sample out;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& s = run[i++ % run.size()];
    adapter.Convert(s.state, s.status, MapPhase(s.status, AdapterOptions()), &out);
    benchmark::DoNotOptimize(out.hand[0].force);
  }
}
BENCHMARK(BM_AdapterConvert);

void BM_Pipeline100ms(benchmark::State& state) {
  const auto& run = Run();
  PipelineOptions o;
  o.compensate_box_inertia = state.range(0) != 0;
  EstimatorPipeline p(Robot(), o);
  std::vector<EstimateOutput> out;
  p.AddPlan(synthetic::RunConfig().plan, &out);
  std::uint64_t offset = 0;
  std::size_t i = 0;
  std::vector<double> block_us;
  // Warm up: one pass, so the window is full.
  for (const auto& s : run) {
    p.AddState(s.state, &out);
    p.AddStatus(s.status, &out);
  }
  offset = run.size();
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 20; ++k) {
      if (i == run.size()) {
        i = 0;
        offset += run.size();
      }
      StateInput st = run[i].state;
      StatusInput ss = run[i].status;
      ++i;
      st.step += offset;
      ss.step += offset;
      st.stamp = ss.stamp = static_cast<double>(st.step) * 0.005;
      out.clear();
      p.AddState(st, &out);
      p.AddStatus(ss, &out);
    }
    block_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(block_us.begin(), block_us.end());
  if (!block_us.empty()) {
    state.counters["p50_us"] = block_us[block_us.size() / 2];
    state.counters["p99_us"] = block_us[std::min(block_us.size() - 1, block_us.size() * 99 / 100)];
  }
}
BENCHMARK(BM_Pipeline100ms)->Arg(1)->Arg(0)->Iterations(300)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // As the process does (see its main): keep freed memory instead of returning it to the kernel.
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
