// Operator gateway budgets (issue 7, DESIGN §10):
//   * planning time for a 1 m goal <= 100 ms (PlanPivotSequence + the first-cycle slice, and
//     the whole ValidateGoal that runs on every goal);
//   * the arm-reach job of a cycle (off the executive thread, so not in the accept latency);
//   * goal accept latency <= 50 ms p99: MoveBoxGoal written -> GOAL_ACCEPTED seen over DDS, with
//     a real operator_gateway process (started here on domain 69, no controller: every goal
//     preempts the previous one, as an operator re-targeting would).
//   build-*/bin/bench_operator_gateway
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>

#include <pivot_idl/operator_apiPubSubTypes.h>

#include "pivot/mesh/node.h"
#include "pivot/mesh/profiles.h"
#include "pivot/operator_gateway/idl_adapters.h"
#include "pivot/testing/subprocess.h"

namespace og = pivot::operator_gateway;
namespace pg = pivot::pivot_geometry;
using Clock = std::chrono::steady_clock;

namespace {

pg::PlannerOptions Options() {
  pg::PlannerOptions o;
  o.robot_offset_x_m = -0.38;
  return o;
}

void BM_PlanOneMetreGoal(benchmark::State& state) {
  const pg::BoxGeometry box(0.2, 0.35, 1.2);
  const pg::FloorPose start{0.38, 0.0, 0.0};
  const pg::FloorPose target{1.38, 0.0, state.range(0) * 0.01};
  int primitives = 0;
  for (auto _ : state) {
    const pg::Plan plan = pg::PlanPivotSequence(box, start, target, Options());
    const og::Cycle c = og::MakeCycle(box, plan, og::Stance{}, Options());
    benchmark::DoNotOptimize(c.items.data());
    primitives = plan.summary.primitives;
  }
  state.counters["primitives"] = primitives;
}
BENCHMARK(BM_PlanOneMetreGoal)->Arg(0)->Arg(50)->Unit(benchmark::kMillisecond);

// The arm-reach job of a cycle (Executive::RunReachJob, on the gateway's worker thread): the
// first cycle of a 1 m goal from the paper's stance (one evaluation, under the threshold) and
// the turn in place's first cycle (above it: the five-stance search, candidates worse than the
// best so far given up early).
void BM_ReachJob(benchmark::State& state) {
  og::ExecutiveOptions eo;
  eo.validation.planner = Options();
  og::Executive exec(og::GatewayModel(), eo, pg::FloorPose{0.38, 0.0, 0.0});
  const pg::BoxGeometry box(0.2, 0.35, 1.2);
  const pg::FloorPose start{0.38, 0.0, 0.0};
  const pg::FloorPose target = state.range(0) ? pg::FloorPose{0.38, 0.0, 0.5236} : pg::FloorPose{1.38, 0.0, 0.0};
  pg::PlannerOptions po = Options();
  if (state.range(0)) po.position_tolerance_m = 0.02;
  const pg::Plan plan = pg::PlanPivotSequence(box, start, target, po);
  og::Executive::ReachJob job;
  job.box = start;
  job.items = og::CycleManipulation(plan, 2);
  bool stepped = false;
  for (auto _ : state) stepped = exec.RunReachJob(job).stance.has_value();
  state.counters["steps_first"] = stepped;
}
BENCHMARK(BM_ReachJob)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_ValidateOneMetreGoal(benchmark::State& state) {
  og::ValidationContext c;
  c.box_pose = pg::FloorPose{0.38, 0.0, 0.0};
  og::GoalRequest g;
  g.goal_id = "bench";
  g.target = pg::FloorPose{1.38, 0.0, 0.0};
  og::ValidationOptions vo;
  vo.planner = Options();
  for (auto _ : state) {
    const auto r = og::ValidateGoal(g, og::GatewayModel(), c, vo);
    benchmark::DoNotOptimize(r.ok);
  }
}
BENCHMARK(BM_ValidateOneMetreGoal)->Unit(benchmark::kMillisecond);

// Goal accept latency over DDS.
class StateListener {
 public:
  explicit StateListener(int domain) : node_(pivot::mesh::Node::Options::For("bench_operator_gateway", domain)) {
    og::LoadOperatorProfiles();
    reader_ = &node_.CreateReader<pivot::api::GoalStatePubSubType>(
        "pivot/api/goal_state", og::kGoalStateProfile,
        [this](const pivot::api::GoalState& s, const pivot::mesh::SampleMeta&) {
          if (s.status() != pivot::api::GOAL_ACCEPTED) return;
          std::lock_guard<std::mutex> lock(mutex_);
          accepted_[s.goal_id().to_string()] = Clock::now();
          cv_.notify_all();
        });
    writer_ = &node_.CreateWriter<pivot::api::MoveBoxGoalPubSubType>("pivot/api/goal", og::kGoalProfile);
  }
  bool WaitMatched() {
    return writer_->WaitForReaders(1, std::chrono::seconds(30)) && reader_->WaitForWriters(1, std::chrono::seconds(30));
  }
  // Seconds from write to ACCEPTED, or < 0 on timeout.
  double Send(const std::string& id, double x) {
    pivot::api::MoveBoxGoal g;
    g.goal_id(id);
    g.target().x(x);
    const auto t0 = Clock::now();
    writer_->Write(g);
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_for(lock, std::chrono::seconds(2), [&] { return accepted_.count(id) > 0; })) return -1.0;
    const double s = std::chrono::duration<double>(accepted_[id] - t0).count();
    accepted_.erase(id);
    return s;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, Clock::time_point> accepted_;
  pivot::mesh::Node node_;
  pivot::mesh::Writer<pivot::api::MoveBoxGoalPubSubType>* writer_ = nullptr;
  pivot::mesh::ReaderBase* reader_ = nullptr;
};

void BM_GoalAcceptLatency(benchmark::State& state) {
  constexpr int kDomain = 69;
  pivot::testing::ScopedTempDir dir("bench_opgw");
  const std::string log = dir.path() + "/operator_gateway.log";
  pivot::testing::Subprocess gw({"operator_gateway", "--domain", std::to_string(kDomain)}, {}, log);
  StateListener listener(kDomain);
  if (!listener.WaitMatched()) {
    dir.Keep();
    state.SkipWithError("operator_gateway did not match (see its log)");
    return;
  }
  std::vector<double> latencies;
  int n = 0, lost = 0;
  for (auto _ : state) {
    // Alternate two targets; each goal preempts the previous one.
    const double s = listener.Send("bench-" + std::to_string(getpid()) + "-" + std::to_string(n), n % 2 ? 0.88 : 0.78);
    ++n;
    if (s < 0) {
      ++lost;
      state.SetIterationTime(2.0);
      continue;
    }
    latencies.push_back(s);
    state.SetIterationTime(s);
  }
  std::sort(latencies.begin(), latencies.end());
  auto pct = [&](double p) {
    return latencies.empty() ? -1.0 : latencies[std::min(latencies.size() - 1, static_cast<std::size_t>(p * latencies.size()))];
  };
  state.counters["p50_ms"] = 1e3 * pct(0.50);
  state.counters["p99_ms"] = 1e3 * pct(0.99);
  state.counters["max_ms"] = latencies.empty() ? -1.0 : 1e3 * latencies.back();
  state.counters["lost"] = lost;
}
BENCHMARK(BM_GoalAcceptLatency)->UseManualTime()->Iterations(300)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (!std::getenv("PIVOT_BIN_DIR")) {
    const auto dir = std::filesystem::canonical("/proc/self/exe").parent_path().string();
    setenv("PIVOT_BIN_DIR", dir.c_str(), 1);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
