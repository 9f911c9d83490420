// hold_commander: the simplest controller, for tests and benchmarks. Answers every
// RobotState with a JointCommand: hold half-sitting, or move linearly to a posture given
// with --target over --ramp seconds. It can also send bad commands on purpose (--bad-at)
// to exercise the gateway's command safety. At exit it prints what it saw: steps, sim time,
// wall time, real-time factor, a hash of every received state, rejects and holding.
#include <CLI/CLI.hpp>

#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>

#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/mesh/profiles.h"
#include "pivot/mesh/service.h"
#include "pivot/sim/robot_backend.h"

namespace {

using namespace pivot::mesh;
namespace msg = pivot::robot;

class HoldCommander : public Service {
 public:
  struct Options {
    std::vector<double> target;
    double ramp_s = 2.0;
    double duration_s = 5.0;        // sim seconds, then exit
    double silent_after_s = 0.0;    // stop commanding (deadman test) after this sim time
    std::vector<uint64_t> bad_at;   // steps at which to send a NaN command
  };
  explicit HoldCommander(Options o) : o_(std::move(o)) {}

  void OnConfigure(ServiceContext& context) override {
    writer_ = &context.node.CreateWriter<msg::JointCommandPubSubType>("pivot/robot/command", profile::kStream);
    context.node.CreateReader<msg::RobotStatePubSubType>(
        "pivot/robot/state", profile::kStream, [this](const msg::RobotState& s, const SampleMeta&) { OnState(s); });
    const auto half = pivot::sim::HalfSittingPosture();
    start_.assign(half.begin(), half.end());
    if (o_.target.empty()) o_.target = start_;
    if (o_.target.size() != 30) throw MeshError("--target needs 30 joint values");
  }

  int Run(ServiceContext& context) override {
    const auto t0 = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(mutex_);
    while (!context.stop.stop_requested() && !done_) {
      cv_.wait_for(lock, std::chrono::milliseconds(100));
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0 - first_wait_).count();
    std::printf("steps %lu sim_time %.3f wall_time %.3f rtf %.2f hash %016lx rejects %lu holding %d\n",
                static_cast<unsigned long>(steps_), last_stamp_, wall, wall > 0 ? last_stamp_ / wall : 0.0,
                static_cast<unsigned long>(hash_), static_cast<unsigned long>(rejects_), holding_ ? 1 : 0);
    std::fflush(stdout);
    return 0;
  }

 private:
  void OnState(const msg::RobotState& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (s.step() < next_step_) {
      // The lockstep gateway re-sends state k while it waits for command k. If that state is the
      // last one answered, the answer was lost (written before the command writer had matched
      // the gateway's reader, at start-up): write it again, or both sides wait forever.
      if (answered_ && s.step() == command_.step() && !done_) writer_->Write(command_);
      return;
    }
    if (steps_ == 0) first_wait_ = std::chrono::steady_clock::now() - created_;
    next_step_ = s.step() + 1;
    ++steps_;
    last_stamp_ = s.stamp();
    rejects_ = s.command_rejects();
    holding_ = s.holding();
    // FNV-1a over the fields that physics and noise produce: equal hashes = equal streams.
    auto mix = [this](const void* p, size_t n) {
      const auto* b = static_cast<const uint8_t*>(p);
      for (size_t i = 0; i < n; ++i) hash_ = (hash_ ^ b[i]) * 1099511628211ULL;
    };
    mix(s.q().data(), sizeof(double) * 30);
    mix(s.dq().data(), sizeof(double) * 30);
    for (const auto& w : s.ft()) {
      const double v[6] = {w.force().x(), w.force().y(), w.force().z(), w.torque().x(), w.torque().y(), w.torque().z()};
      mix(v, sizeof(v));
    }
    if (s.stamp() >= o_.duration_s - 1e-9) {
      done_ = true;
      cv_.notify_all();
      return;
    }
    if (o_.silent_after_s > 0 && s.stamp() >= o_.silent_after_s) return;
    const double a = o_.ramp_s > 0 ? std::min(1.0, s.stamp() / o_.ramp_s) : 1.0;
    for (int i = 0; i < 30; ++i) command_.q()[i] = start_[i] + a * (o_.target[i] - start_[i]);
    for (uint64_t bad : o_.bad_at) {
      if (bad == s.step()) command_.q()[3] = std::numeric_limits<double>::quiet_NaN();
    }
    command_.step(s.step());
    command_.stamp(s.stamp());
    writer_->Write(command_);
    answered_ = true;
  }

  Options o_;
  Writer<msg::JointCommandPubSubType>* writer_ = nullptr;
  std::vector<double> start_;
  msg::JointCommand command_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  bool answered_ = false;  // command_ holds the answer to state command_.step()
  uint64_t next_step_ = 0, steps_ = 0, rejects_ = 0, hash_ = 1469598103934665603ULL;
  double last_stamp_ = 0;
  bool holding_ = false;
  std::chrono::steady_clock::time_point created_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::duration first_wait_{};
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hold_commander: answers every robot state with a joint command"};
  CommonOptions common;
  HoldCommander::Options o;
  AddCommonOptions(app, &common);
  app.add_option("--target", o.target, "30 joint angles to move to (default: hold half-sitting)");
  app.add_option("--ramp", o.ramp_s, "seconds to reach the target");
  app.add_option("--duration", o.duration_s, "sim seconds to run");
  app.add_option("--silent-after", o.silent_after_s, "stop sending commands after this sim time");
  app.add_option("--bad-at", o.bad_at, "steps at which to send a NaN command");
  CLI11_PARSE(app, argc, argv);
  HoldCommander commander(o);
  return RunService(commander, common, "hold_commander");
}
