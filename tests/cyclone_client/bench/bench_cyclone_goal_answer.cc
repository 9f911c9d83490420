// bench_cyclone_goal_answer: how long a Cyclone DDS operator client waits for the gateway's
// answer — MoveBoxGoal written (Cyclone) to its first GoalState taken (Cyclone), across the
// vendors. The goals carry a negative tolerance, so the answer is REJECTED and nothing moves:
// this is the wire + validation + state-publication path that ACCEPTED takes too, without
// planning. Starts its own operator_gateway (domain 74, or PIVOT_BENCH_DOMAIN) through the
// launcher library. Not a test: speed is reported, never asserted.
//   build/bin/bench_cyclone_goal_answer        (20 gateway starts x 9 goals, about a minute)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "cyclone_common.h"
#include "operator_api.h"
#include "pivot/launch/launcher.h"

namespace {

int BenchDomain() {
  const char* env = std::getenv("PIVOT_BENCH_DOMAIN");
  return env ? std::atoi(env) : 74;
}

// Goals per gateway. The gateway's goal reader (Fast DDS default resource limits,
// max_instances 10) never receives an 11th goal id from a writer that stays alive (measured),
// so each repetition starts a fresh gateway and sends a warm-up goal and 9 timed ones.
constexpr int kGoalsPerGateway = 9;

struct Client {
  dds_entity_t pp = 0, t_goal = 0, w_goal = 0, r_state = 0, ws = 0;
  explicit Client(int domain) {
    pp = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
    t_goal = dds_create_topic(pp, &pivot_api_MoveBoxGoal_desc, "pivot/api/goal", nullptr, nullptr);
    const dds_entity_t ts =
        dds_create_topic(pp, &pivot_api_GoalState_desc, "pivot/api/goal_state", nullptr, nullptr);
    dds_qos_t* rq = cyc_qos_latched(8);
    r_state = dds_create_reader(pp, ts, rq, nullptr);
    dds_delete_qos(rq);
    ws = dds_create_waitset(pp);
    dds_waitset_attach(ws, dds_create_readcondition(r_state, DDS_ANY_STATE), r_state);
  }
  ~Client() { dds_delete(pp); }
  // The goal writer, answered once: a warm-up goal proves the gateway's reader has matched it
  // (discovery completes on each side at its own time), so no timed goal is lost to it.
  bool NewWriter() {
    dds_qos_t* wq = cyc_qos_volatile(8);
    w_goal = dds_create_writer(pp, t_goal, wq, nullptr);
    dds_delete_qos(wq);
    if (!cyc_wait_writer_matched(w_goal, 1, 60.0)) return false;
    return RoundTrip("bench-warmup", 30.0);
  }
  // Writes goal `id` and waits for its first state; false on timeout.
  bool RoundTrip(const char* id, double timeout_s = 5.0) {
    pivot_api_MoveBoxGoal g;
    std::memset(&g, 0, sizeof g);
    cyc_copy_bounded(g.goal_id, sizeof g.goal_id, id);
    g.target.x = 0.48;
    g.position_tolerance = -1.0;
    if (dds_write(w_goal, &g) < 0) return false;
    const double end = cyc_now_s() + timeout_s;
    void* samples[8];
    dds_sample_info_t infos[8];
    while (cyc_now_s() < end) {
      dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
      std::memset(samples, 0, sizeof samples);
      const int n = dds_take(r_state, samples, infos, 8, 8);
      bool got = false;
      for (int i = 0; i < n; ++i) {
        const auto* s = static_cast<const pivot_api_GoalState*>(samples[i]);
        got = got || (infos[i].valid_data && std::strcmp(s->goal_id, id) == 0);
      }
      if (n > 0) dds_return_loan(r_state, samples, n);
      if (got) return true;
    }
    return false;
  }
};

void BM_CycloneGoalToAnswer(benchmark::State& state) {
  const int domain = BenchDomain();
  pivot::launch::LaunchSpec spec;
  pivot::launch::ProcessSpec gw;
  gw.name = gw.command = "operator_gateway";
  gw.args = {"--domain", std::to_string(domain)};
  spec.processes.push_back(gw);
  pivot::launch::LauncherOptions lo;
  lo.bin_dir = pivot::launch::ExecutableDir();
  const std::string log_path = "/tmp/bench_cyclone_goal_answer.log";
  FILE* log = std::fopen(log_path.c_str(), "w");
  lo.out = log ? log : stderr;
  std::fprintf(stderr, "operator_gateway log: %s\n", log_path.c_str());
  pivot::mesh::StopToken stop;
  std::thread launcher([&] { pivot::launch::RunLaunch(spec, lo, stop); });
  {
    Client c(domain);
    if (!cyc_wait_reader_matched(c.r_state, 1, 60.0) || !c.NewWriter()) {
      state.SkipWithError("operator_gateway did not match or answer within 60 s");
    } else {
      static std::vector<double> us;  // every repetition's samples, for the percentiles
      long k = 0;
      for (auto _ : state) {
        const std::string id = "bench-" + std::to_string(k++);
        const auto t0 = std::chrono::steady_clock::now();
        if (!c.RoundTrip(id.c_str())) {
          const std::string why = "no answer to goal " + id + " within 5 s (" +
                                  std::to_string(k - 1) + " answered before it)";
          state.SkipWithError(why.c_str());
          break;
        }
        us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      }
      if (!us.empty()) {
        std::vector<double> sorted = us;
        std::sort(sorted.begin(), sorted.end());
        state.counters["p50_us"] = sorted[sorted.size() / 2];
        state.counters["p99_us"] = sorted[std::min(sorted.size() - 1, sorted.size() * 99 / 100)];
        state.counters["max_us"] = sorted.back();
        state.counters["samples"] = static_cast<double>(sorted.size());
      }
    }
  }
  stop.RequestStop();
  launcher.join();
  if (log) std::fclose(log);
}
// p50/p99/max counters: over all repetitions so far (the last repetition's line has them all).
BENCHMARK(BM_CycloneGoalToAnswer)
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(kGoalsPerGateway)
    ->Repetitions(20)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
