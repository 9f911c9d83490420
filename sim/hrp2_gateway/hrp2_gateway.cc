// hrp2_gateway: the robot's I/O process. Publishes RobotState (pivot/robot/state) at 200 Hz
// and, for the simulator, GroundTruth (pivot/sim/ground_truth); takes JointCommand
// (pivot/robot/command). Backends: Bullet simulation, or replay of a recorded state stream
// (`--backend replay --replay-file F.mcap`, no ground truth); real hardware would be another
// RobotBackend implementation (sim/robot_backend/README.md).
//
// Clock (DESIGN §2): the state stamps are the mesh clock.
//   lockstep: publish state k, wait for command k, apply it, step; deterministic, as fast as
//             the CPU allows. State k is re-sent every 200 ms while waiting, so a commander
//             that joins late still gets it.
//   realtime: 200 Hz wall clock; the latest command is applied; no command for 50 ms puts the
//             robot on hold (deadman) until commands come back.
// An engaged e-stop (pivot/safety/estop, any source) holds the robot in both modes.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <condition_variable>
#include <cstdio>
#include <map>
#include <mutex>
#include <thread>

#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>
#include <pivot_idl/safety.h>
#include <pivot_idl/safetyPubSubTypes.h>

#include "pivot/mesh/profiles.h"
#include "pivot/mesh/service.h"
#include "pivot/sim/bullet_backend.h"
#include "pivot/sim/replay_backend.h"
#include "pivot/sim/robot_msgs.h"

namespace {

using namespace pivot::mesh;
using Clock = std::chrono::steady_clock;
namespace msg = pivot::robot;

struct GatewayOptions {
  std::string backend = "bullet";
  std::string mode = "lockstep";
  pivot::sim::ReplayBackendOptions replay;
  double duration_s = 0.0;  // sim seconds; 0 = until stopped
  pivot::sim::BulletOptions bullet;
};

using pivot::sim::ToIdl;

class Hrp2Gateway : public Service {
 public:
  explicit Hrp2Gateway(GatewayOptions options) : options_(std::move(options)) {}

  void OnConfigure(ServiceContext& context) override {
    if (options_.mode != "lockstep" && options_.mode != "realtime") {
      throw MeshError("--mode must be lockstep or realtime, not '" + options_.mode + "'");
    }
    std::string why;
    if (options_.backend == "replay") {
      backend_ = std::make_unique<pivot::sim::ReplayBackend>(options_.replay);
    } else {
      if (!options_.bullet.IsValid(&why)) throw MeshError("simulator options: " + why);
      backend_ = std::make_unique<pivot::sim::BulletBackend>(options_.bullet);
    }
    if (!backend_->Configure(&why)) throw MeshError(std::string(backend_->Name()) + " backend: " + why);
    state_writer_ = &context.node.CreateWriter<msg::RobotStatePubSubType>("pivot/robot/state", profile::kStream);
    truth_writer_ = &context.node.CreateWriter<msg::GroundTruthPubSubType>("pivot/sim/ground_truth", profile::kStream);
    context.node.CreateReader<msg::JointCommandPubSubType>(
        "pivot/robot/command", profile::kStream, [this](const msg::JointCommand& c, const SampleMeta&) {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            command_ = c;
            have_command_ = true;
            command_time_ = Clock::now();
          }
          cv_.notify_all();
        });
    context.node.CreateReader<pivot::safety::EStopPubSubType>(
        "pivot/safety/estop", profile::kLatched, [this](const pivot::safety::EStop& e, const SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          estops_[e.source().to_string()] = e.engaged();
          if (e.engaged()) spdlog::warn("e-stop engaged by {}: {}", e.source().to_string(), e.reason().to_string());
        });
  }

  void OnActivate(ServiceContext&) override {
    std::string why;
    if (!backend_->Activate(&why)) throw MeshError(std::string(backend_->Name()) + " backend: " + why);
  }

  int Run(ServiceContext& context) override {
    if (options_.backend == "replay") {
      spdlog::info("{} mode, replaying {} states from {}", options_.mode,
                   static_cast<pivot::sim::ReplayBackend*>(backend_.get())->size(), options_.replay.file);
    } else {
      spdlog::info("{} mode, box {} kg at ({}, {}), seed {}", options_.mode, options_.bullet.box.mass,
                   options_.bullet.box.pose[0], options_.bullet.box.pose[1], options_.bullet.noise.seed);
    }
    return options_.mode == "lockstep" ? RunLockstep(context) : RunRealtime(context);
  }

  void OnDeactivate(ServiceContext&) override {
    // The last state and truth must reach their readers (recorder, controller) before exit.
    state_writer_->WaitForAcknowledgments(std::chrono::seconds(2));
    truth_writer_->WaitForAcknowledgments(std::chrono::seconds(2));
    std::string why;
    backend_->Deactivate(&why);
  }

 private:
  bool EStopEngagedLocked() const {
    for (const auto& [source, engaged] : estops_) {
      if (engaged) return true;
    }
    return false;
  }

  void Publish() {
    backend_->Read(&sample_);
    ToIdl(sample_, &state_);
    state_writer_->Write(state_);
    if (backend_->Truth(&truth_sample_)) {
      ToIdl(truth_sample_, &truth_);
      truth_writer_->Write(truth_);
    }
  }

  bool Done() const {
    return options_.duration_s > 0 && sample_.stamp >= options_.duration_s - 1e-9;
  }

  void Apply(const msg::JointCommand& c, ServiceContext& context) {
    for (int i = 0; i < pivot::sim::kNumJoints; ++i) targets_.q[i] = c.q()[i];
    if (!backend_->Write(targets_)) ++context.counters.Get("command_rejects");
  }

  int RunLockstep(ServiceContext& context) {
    auto& steps = context.counters.Get("steps");
    for (;;) {
      context.loop.BeginCycle();
      Publish();
      context.loop.EndCycle();
      if (Done()) break;
      // Wait for the command answering this state.
      msg::JointCommand command;
      bool got = false;
      while (!got && !context.stop.stop_requested()) {
        std::unique_lock<std::mutex> lock(mutex_);
        got = cv_.wait_for(lock, std::chrono::milliseconds(200),
                           [&] { return have_command_ && command_.step() >= sample_.step; });
        if (got) {
          command = command_;
          backend_->SetHold(EStopEngagedLocked());
        } else {
          lock.unlock();
          state_writer_->Write(state_);  // a commander that joined late still gets state k
        }
      }
      if (context.stop.stop_requested()) break;
      if (command.step() == sample_.step) Apply(command, context);
      backend_->Advance();
      ++steps;
    }
    return 0;
  }

  int RunRealtime(ServiceContext& context) {
    auto& steps = context.counters.Get("steps");
    auto& deadman = context.counters.Get("deadman_holds");
    const auto period = std::chrono::microseconds(5000);
    auto next = Clock::now();
    uint64_t applied_step = UINT64_MAX;
    while (!context.stop.stop_requested() && !Done()) {
      context.loop.BeginCycle();
      Publish();
      msg::JointCommand command;
      bool fresh = false;
      bool estop = false;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        fresh = have_command_ && Clock::now() - command_time_ <= std::chrono::milliseconds(50);
        if (fresh) command = command_;
        estop = EStopEngagedLocked();
      }
      const bool hold = estop || !fresh;
      if (hold && !backend_->holding() && !estop && have_command_) ++deadman;
      backend_->SetHold(hold);
      if (!hold && command.step() != applied_step) {
        Apply(command, context);
        applied_step = command.step();
      }
      backend_->Advance();
      ++steps;
      context.loop.EndCycle();
      next += period;
      std::this_thread::sleep_until(next);
    }
    return 0;
  }

  GatewayOptions options_;
  std::unique_ptr<pivot::sim::RobotBackend> backend_;
  Writer<msg::RobotStatePubSubType>* state_writer_ = nullptr;
  Writer<msg::GroundTruthPubSubType>* truth_writer_ = nullptr;
  std::mutex mutex_;
  std::condition_variable cv_;
  msg::JointCommand command_;
  bool have_command_ = false;
  Clock::time_point command_time_;
  std::map<std::string, bool> estops_;
  pivot::sim::RobotSample sample_;
  pivot::sim::TruthSample truth_sample_;
  pivot::sim::JointTargets targets_;
  msg::RobotState state_;
  msg::GroundTruth truth_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hrp2_gateway: HRP-2 robot I/O over DDS (Bullet simulation backend)"};
  CommonOptions common;
  GatewayOptions options;
  auto& b = options.bullet;
  AddCommonOptions(app, &common);
  app.add_option("--backend", options.backend,
                 "bullet (simulation) or replay (a recorded state stream; hardware: see sim/robot_backend/README.md)")
      ->check(CLI::IsMember({"bullet", "replay"}));
  app.add_option("--replay-file", options.replay.file, "MCAP recording to replay (--backend replay)");
  app.add_flag("--replay-loop", options.replay.loop, "replay: start again after the last state");
  app.add_option("--mode", options.mode, "lockstep (default) or realtime")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--duration", options.duration_s, "stop after this much sim time, s (0 = run until stopped)");
  app.add_option("--urdf", b.urdf_path, "robot model (default sim/models/hrp2.urdf)");
  app.add_option("--seed", b.noise.seed, "sensor noise seed");
  app.add_option("--force-noise", b.noise.force_std, "F/T force noise std, N");
  app.add_option("--box-size", b.box.size, "box edge lengths x y z, m");
  app.add_option("--box-mass", b.box.mass, "box mass, kg");
  app.add_option("--box-pose", b.box.pose, "box footprint centre x y and yaw (m, m, rad)");
  app.add_option("--box-com", b.box.com_offset, "box CoM offset from its centre, m");
  app.add_option("--box-friction", b.box.friction, "box-floor friction coefficient");
  bool no_box = false;
  app.add_flag("--no-box", no_box, "simulate the robot alone");
  CLI11_PARSE(app, argc, argv);
  b.box.enabled = !no_box;
  if (options.backend == "replay" && options.replay.file.empty()) {
    std::fprintf(stderr, "--backend replay needs --replay-file FILE.mcap\n");
    return 1;
  }
  Hrp2Gateway gateway(options);
  return RunService(gateway, common, "hrp2_gateway");
}
