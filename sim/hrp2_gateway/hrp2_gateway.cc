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
// An engaged e-stop (pivot/safety/estop, any source) holds the robot in both modes, from the
// period in which it arrives: the hold is applied before the next command (lockstep: the command
// answering the state published when the e-stop came in; realtime: the next 5 ms tick).
//
// Resume (e-stop released by every source that engaged it, or commands back after a deadman
// hold) is an interpolated recovery, never a jump: the servo targets start at the posture held
// and move toward the commander's latest targets by at most --recovery-speed (rad/s, also at
// most half of each joint's speed limit) per joint per period, until they meet; then commands
// pass straight through again. Without it the commander's targets, which went on while the
// robot held, would be a step the CommandGuard refuses (the robot would stay frozen) or, if
// small enough to pass, a jerk.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>
#include <pivot_idl/safety.h>
#include <pivot_idl/safetyPubSubTypes.h>

#include "pivot/mesh/profiles.h"
#include "pivot/mesh/service.h"
#include "pivot/mesh/test_transport.h"
#include "pivot/mesh/tolerant_type.h"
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
  // Largest joint speed of the interpolated recovery after a hold, rad/s (0.25: 1.25 mrad per
  // period; a 0.3 rad gap closes in 1.2 s). Valid > 0.
  double recovery_speed = 0.25;
};

using pivot::sim::ToIdl;

class Hrp2Gateway : public Service {
 public:
  explicit Hrp2Gateway(GatewayOptions options) : options_(std::move(options)) {}

  void OnConfigure(ServiceContext& context) override {
    if (options_.mode != "lockstep" && options_.mode != "realtime") {
      throw MeshError("--mode must be lockstep or realtime, not '" + options_.mode + "'");
    }
    if (!std::isfinite(options_.recovery_speed) || options_.recovery_speed <= 0.0) {
      throw MeshError("--recovery-speed must be a finite number > 0 rad/s");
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
    context.node.CreateReader<pivot::mesh::Tolerant<msg::JointCommandPubSubType>>(
        "pivot/robot/command", profile::kStream, [this](const msg::JointCommand& c, const SampleMeta&) {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            command_ = c;
            have_command_ = true;
            command_time_ = Clock::now();
          }
          cv_.notify_all();
        });
    context.node.CreateReader<pivot::mesh::Tolerant<pivot::safety::EStopPubSubType>>(
        "pivot/safety/estop", profile::kLatched, [this](const pivot::safety::EStop& e, const SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          const bool was = EStopEngagedLocked();
          estops_[e.source().to_string()] = e.engaged();
          const bool now = EStopEngagedLocked();
          const std::uint64_t step = published_step_.load(std::memory_order_acquire);
          if (now && !was) estop_received_step_ = step;
          if (e.engaged()) {
            spdlog::warn("e-stop engaged by '{}' at step {}: {}", e.source().to_string(), step,
                         e.reason().to_string());
          } else {
            spdlog::warn("e-stop released by '{}' at step {}{}", e.source().to_string(), step,
                         now ? " (still engaged by another source)" : "");
          }
        });
    estop_holds_ = &context.counters.Get("estop_holds");
    recoveries_ = &context.counters.Get("recoveries");
    context_detail_ = context.set_detail;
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
    published_step_.store(sample_.step, std::memory_order_release);
    state_writer_->Write(state_);
    if (backend_->Truth(&truth_sample_)) {
      ToIdl(truth_sample_, &truth_);
      truth_writer_->Write(truth_);
    }
  }

  bool Done() const {
    return options_.duration_s > 0 && sample_.stamp >= options_.duration_s - 1e-9;
  }

  // Enters or leaves the hold; `estop` says whether an e-stop is the cause (else the deadman).
  // Called by the loop thread only, before the period's command is applied.
  void UpdateHold(bool hold, bool estop) {
    if (hold == backend_->holding()) return;
    backend_->SetHold(hold);
    if (hold) {
      recovering_ = false;
      if (estop) {
        ++*estop_holds_;
        std::uint64_t received = 0;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          received = estop_received_step_;
        }
        // The "within one period" evidence the fault tests read.
        spdlog::warn("e-stop hold: received at step {}, holding from step {}", received, sample_.step);
        if (context_detail_) context_detail_("e-stop: holding");
      }
      return;
    }
    // Resume: the interpolation starts at the posture held (the guard's reference after
    // SetHold(false)).
    recovering_ = true;
    recovery_steps_ = 0;
    recovery_max_gap_ = 0.0;
    ramp_ = backend_->guard().command();
    ++*recoveries_;
    spdlog::info("hold released at step {}: interpolated recovery toward the commanded posture at {} rad/s",
                 sample_.step, options_.recovery_speed);
    if (context_detail_) context_detail_("recovering");
  }

  void Apply(const msg::JointCommand& c, ServiceContext& context) {
    bool finite = true;
    for (int i = 0; i < pivot::sim::kNumJoints; ++i) {
      targets_.q[i] = c.q()[i];
      finite = finite && std::isfinite(c.q()[i]);
    }
    if (recovering_ && finite) {
      // Move the servo targets toward the command by at most one recovery step per joint.
      const auto& limits = backend_->guard().limits();
      double gap = 0.0;
      for (int i = 0; i < pivot::sim::kNumJoints; ++i) {
        const double max_step =
            std::min(options_.recovery_speed, 0.5 * limits[static_cast<std::size_t>(i)].velocity) *
            pivot::sim::kControlPeriod;
        const double d = c.q()[i] - ramp_[i];
        ramp_[i] = std::abs(d) <= max_step ? c.q()[i] : ramp_[i] + std::copysign(max_step, d);
        gap = std::max(gap, std::abs(c.q()[i] - ramp_[i]));
        targets_.q[i] = ramp_[i];
      }
      recovery_max_gap_ = std::max(recovery_max_gap_, gap);
      ++recovery_steps_;
      if (gap <= 0.0) {
        recovering_ = false;
        spdlog::info("recovery done at step {} after {} periods; commands pass straight through again",
                     sample_.step, recovery_steps_);
        if (context_detail_) context_detail_("running");
      }
    }
    if (!backend_->Write(targets_)) {
      ++context.counters.Get("command_rejects");
      if (recovering_) ramp_ = backend_->guard().command();  // stay on what the servos have
    }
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
      bool estop = false;
      while (!got && !context.stop.stop_requested()) {
        std::unique_lock<std::mutex> lock(mutex_);
        got = cv_.wait_for(lock, std::chrono::milliseconds(200),
                           [&] { return have_command_ && command_.step() >= sample_.step; });
        if (got) {
          command = command_;
          estop = EStopEngagedLocked();
        } else {
          lock.unlock();
          state_writer_->Write(state_);  // a commander that joined late still gets state k
        }
      }
      if (context.stop.stop_requested()) break;
      UpdateHold(estop, estop);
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
      UpdateHold(hold, estop);
      // While recovering, every period moves the ramp on, even without a new command.
      if (!hold && (recovering_ || command.step() != applied_step)) {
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
  std::uint64_t estop_received_step_ = 0;     // guarded by mutex_
  std::atomic<std::uint64_t> published_step_{0};
  std::atomic<std::uint64_t>* estop_holds_ = nullptr;
  std::atomic<std::uint64_t>* recoveries_ = nullptr;
  std::function<void(const std::string&)> context_detail_;
  // Interpolated recovery (loop thread only).
  bool recovering_ = false;
  std::array<double, pivot::sim::kNumJoints> ramp_{};
  std::uint64_t recovery_steps_ = 0;
  double recovery_max_gap_ = 0.0;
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
  app.add_option("--recovery-speed", options.recovery_speed,
                 "largest joint speed of the interpolated recovery after an e-stop or deadman hold, rad/s (0.25)");
  int drop_data = 0;
  app.add_option("--test-drop-data", drop_data,
                 "fault injection for tests: register Fast DDS's test UDP transport dropping this percentage of "
                 "sent DATA as transport id pivot_test_lossy_udp (a --profile must use it; tests/faults)");
  bool no_box = false;
  app.add_flag("--no-box", no_box, "simulate the robot alone");
  CLI11_PARSE(app, argc, argv);
  b.box.enabled = !no_box;
  if (options.backend == "replay" && options.replay.file.empty()) {
    std::fprintf(stderr, "--backend replay needs --replay-file FILE.mcap\n");
    return 1;
  }
  try {
    if (drop_data != 0) pivot::mesh::RegisterLossyTransport(drop_data);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hrp2_gateway: %s\n", e.what());
    return 1;
  }
  Hrp2Gateway gateway(options);
  return RunService(gateway, common, "hrp2_gateway");
}
