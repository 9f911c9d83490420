// estimator_synth_publisher: a physically consistent synthetic pivot run on DDS, standing in
// for the robot gateway and the controller, for the pivot_estimator cross-process tests.
//
// Publishes the plan (pivot/control/plan, pivot.latched), then for every 5 ms step the
// RobotState (pivot/robot/state) and the ControlStatus (pivot/control/status) of the
// RunSynthesizer (estimator/pivot_estimator/test/synthetic_run.h: paper box, whole-body IK,
// hand forces from the moment balance about the vertex, seeded wrist noise). Pacing, closed
// loop like the lockstep gateway (which never runs ahead of its controller): it reads
// pivot/estimator/object and stays at most --lead steps ahead of the newest estimate, so the
// stream never outruns the estimator by more than a few updates (if no estimate comes for 5 s it
// goes on, saying so).
#include <CLI/CLI.hpp>

#include <cmath>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <set>
#include <thread>

#include <pivot_idl/controlPubSubTypes.h>
#include <pivot_idl/estimatorPubSubTypes.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/mesh/domain.h"
#include "pivot/mesh/node.h"
#include "pivot/mesh/profiles.h"
#include "pivot/pivot_estimator/idl_conversions.h"
#include "synthetic_run.h"

namespace {

using namespace std::chrono_literals;
using pivot::pivot_estimator::synthetic::RunConfig;
using pivot::pivot_estimator::synthetic::RunSynthesizer;
using pivot::pivot_estimator::synthetic::SyntheticSample;

bool FileExists(const std::string& path) { return std::ifstream(path).good(); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"estimator_synth_publisher: synthetic pivot run (state + status + plan) for pivot_estimator tests"};
  int domain = 50;
  RunConfig config;
  int wait_readers = 1;
  std::set<std::uint64_t> nan_steps, spike_steps;
  double spike_n = 5000.0;
  std::vector<std::uint64_t> gate_steps;
  std::vector<std::string> gate_files;
  std::vector<double> com;
  int lead = 60;
  int lead_in = 0;
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--plan-id", config.plan.plan_id, "plan id of the run");
  app.add_option("--seed", config.seed, "wrist noise seed");
  app.add_option("--cycles", config.cycles, "pivot cycles (Table 2, then mirrored)");
  app.add_option("--mass", config.mass, "true box mass, kg");
  app.add_option("--nominal-mass", config.plan.box_mass, "the plan's nominal mass, kg");
  app.add_option("--com", com, "true CoM in the box frame, m")->expected(3);
  app.add_option("--force-noise", config.force_std_n, "wrist force noise std per axis, N");
  app.add_option("--first-step", config.first_step, "step number of the first sample");
  app.add_option("--wait-readers", wait_readers, "readers of state and status to wait for before starting");
  app.add_option("--nan-step", nan_steps, "steps whose right wrist force x is NaN");
  app.add_option("--spike-step", spike_steps, "steps whose left wrist force gets a spike");
  app.add_option("--spike-n", spike_n, "spike size, N");
  app.add_option("--gate-step", gate_steps, "before these steps, wait until the matching --gate-file exists");
  app.add_option("--gate-file", gate_files, "files that release the gates (one per --gate-step)");
  app.add_option("--lead-in", lead_in,
                 "steps of an idle robot (no plan) before the run, which starts at --first-step + this");
  app.add_option("--lead", lead, "steps the stream may run ahead of the newest estimate (0: no pacing)");
  CLI11_PARSE(app, argc, argv);
  if (gate_steps.size() != gate_files.size()) {
    std::fprintf(stderr, "give one --gate-file per --gate-step\n");
    return 2;
  }
  const std::uint64_t lead_in_first = config.first_step;
  config.first_step += static_cast<std::uint64_t>(std::max(0, lead_in));
  if (com.size() == 3) config.com = Eigen::Vector3d(com[0], com[1], com[2]);

  try {
    const auto model = pivot::robot_model::LoadModel(pivot::robot_model::DefaultUrdfPath());
    RunSynthesizer synth(model, config);
    std::atomic<long long> newest_estimate{-1};  // before the node: its DDS threads write it
    pivot::mesh::Node node(pivot::mesh::Node::Options::For("estimator_synth_publisher", domain));
    auto& plan_w = node.CreateWriter<pivot::control::PivotPlanPubSubType>("pivot/control/plan",
                                                                          pivot::mesh::profile::kLatched);
    auto& state_w = node.CreateWriter<pivot::robot::RobotStatePubSubType>("pivot/robot/state",
                                                                          pivot::mesh::profile::kStream);
    auto& status_w = node.CreateWriter<pivot::control::ControlStatusPubSubType>("pivot/control/status",
                                                                                pivot::mesh::profile::kStream);
    auto& estimates = node.CreateReader<pivot::estimator::ObjectEstimatePubSubType>(
        "pivot/estimator/object", pivot::mesh::profile::kStream,
        [&](const pivot::estimator::ObjectEstimate& e, const pivot::mesh::SampleMeta&) {
          const long long step = static_cast<long long>(e.step());
          if (step > newest_estimate.load()) newest_estimate.store(step);
        });
    // After a pacing timeout (e.g. a new estimator whose writer this reader has not matched
    // yet) the next `lead` steps go without waiting, so the stream always makes progress.
    long long free_until = -1;
    auto pace = [&](std::uint64_t step) {
      if (lead <= 0 || static_cast<long long>(step) <= free_until) return;
      const auto deadline = std::chrono::steady_clock::now() + 2s;
      while (static_cast<long long>(step) > std::max<long long>(newest_estimate.load(), static_cast<long long>(config.first_step)) + lead) {
        if (std::chrono::steady_clock::now() > deadline) {
          std::printf("pace: no estimate past step %lld for 2 s, going on\n", newest_estimate.load());
          std::fflush(stdout);
          free_until = static_cast<long long>(step) + lead;
          return;
        }
        std::this_thread::sleep_for(1ms);
      }
    };
    pivot::control::PivotPlan plan;
    pivot::pivot_estimator::ToIdl(config.plan, &plan);
    plan_w.Write(plan);
    std::printf("run: %d samples, pivots from step %llu to %llu\n", synth.num_samples(),
                static_cast<unsigned long long>(synth.pivot_start_step()),
                static_cast<unsigned long long>(synth.pivot_end_step()));
    std::fflush(stdout);
    if (wait_readers > 0 && !(state_w.WaitForReaders(wait_readers, 60s) && status_w.WaitForReaders(wait_readers, 60s))) {
      std::fprintf(stderr, "no %d reader(s) of state and status within 60 s\n", wait_readers);
      return 2;
    }
    if (lead > 0 && wait_readers > 0 && !estimates.WaitForWriters(1, 60s)) {
      std::fprintf(stderr, "no writer of pivot/estimator/object within 60 s (use --lead 0 to publish unpaced)\n");
      return 2;
    }
    pivot::robot::RobotState state;
    pivot::control::ControlStatus status;
    SyntheticSample s;
    int published = 0;
    auto gate = [&](std::uint64_t step) {
      for (std::size_t g = 0; g < gate_steps.size(); ++g) {
        if (step != gate_steps[g]) continue;
        std::printf("gate: waiting at step %llu for %s\n", static_cast<unsigned long long>(gate_steps[g]),
                    gate_files[g].c_str());
        std::fflush(stdout);
        while (!FileExists(gate_files[g])) std::this_thread::sleep_for(20ms);
        plan_w.Write(plan);  // again, for readers that joined since (a recorder is volatile)
        std::printf("gate: released at step %llu\n", static_cast<unsigned long long>(gate_steps[g]));
        std::fflush(stdout);
      }
    };
    // Lead-in: the robot standing idle, no plan (the estimator skips it); what a late reader
    // misses of it changes nothing.
    if (lead_in > 0) {
      SyntheticSample first;
      RunSynthesizer(model, config).Next(&first);
      for (int k = 0; k < lead_in; ++k) {
        SyntheticSample idle = first;
        const std::uint64_t step = lead_in_first + static_cast<std::uint64_t>(k);
        gate(step);
        idle.state.step = idle.status.step = step;
        idle.state.stamp = idle.status.stamp = static_cast<double>(step) * config.dt;
        idle.state.wrist_force = idle.state.wrist_torque = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
        idle.status.phase = pivot::pivot_estimator::ControllerPhase::kIdle;
        idle.status.plan_id.clear();
        idle.status.normal_force_right = idle.status.normal_force_left = 0.0;
        pivot::pivot_estimator::ToIdl(idle.state, &state);
        pivot::pivot_estimator::ToIdl(idle.status, &status);
        state_w.Write(state);
        status_w.Write(status);
        ++published;
        std::this_thread::sleep_for(1ms);
      }
      plan_w.Write(plan);  // once more, well after start-up (a replay of this may lose its start)
    }
    while (synth.Next(&s)) {
      gate(s.state.step);
      pace(s.state.step);
      if (nan_steps.count(s.state.step)) s.state.wrist_force[0].x() = std::nan("");
      if (spike_steps.count(s.state.step)) s.state.wrist_force[1].z() += spike_n;
      pivot::pivot_estimator::ToIdl(s.state, &state);
      pivot::pivot_estimator::ToIdl(s.status, &status);
      state_w.Write(state);
      status_w.Write(status);
      ++published;
    }
    // Reliable repair of anything lost in transit happens within a heartbeat period.
    state_w.WaitForAcknowledgments(4000ms);
    status_w.WaitForAcknowledgments(4000ms);
    std::printf("published %d samples, last step %llu\n", published,
                static_cast<unsigned long long>(s.state.step));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "estimator_synth_publisher: %s\n", e.what());
    return 1;
  }
}
