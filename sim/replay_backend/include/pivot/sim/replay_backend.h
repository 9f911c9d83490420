// A RobotBackend that plays back a recorded robot-state stream (an MCAP file from
// `pivot record`) instead of simulating or driving hardware: `hrp2_gateway --backend replay`.
// Live services (controller, estimator) then see the recorded sensors exactly as the gateway
// published them, one control period per Advance(). Commands are validated by the usual
// CommandGuard and counted, but cannot change what was recorded.
#pragma once

#include <string>
#include <vector>

#include "pivot/sim/robot_backend.h"

namespace pivot {
namespace sim {

struct ReplayBackendOptions {
  std::string file;                          // MCAP recording
  std::string topic = "pivot/robot/state";   // channel holding pivot::robot::RobotState
  bool loop = false;                         // start again after the last sample (else hold it)
  std::string urdf_path;                     // joint limits for the guard; "" = default model
  bool IsValid(std::string* why) const;
};

class ReplayBackend final : public RobotBackend {
 public:
  explicit ReplayBackend(ReplayBackendOptions options);
  const char* Name() const override { return "replay"; }
  /// Samples loaded by Configure.
  size_t size() const { return samples_.size(); }
  /// True once the last sample has been served (without loop).
  bool finished() const { return !options_.loop && index_ + 1 >= samples_.size(); }

 protected:
  bool OnConfigure(JointLimitsTable* limits, std::array<double, kNumJoints>* initial,
                   std::string* error) override;
  void OnRead(RobotSample* sample) override;
  void OnTargets(const std::array<double, kNumJoints>&) override {}
  bool OnAdvance() override;

 private:
  ReplayBackendOptions options_;
  std::vector<RobotSample> samples_;  // loaded at Configure: no allocation per cycle
  size_t index_ = 0;
  std::uint64_t step_ = 0;
};

}  // namespace sim
}  // namespace pivot
