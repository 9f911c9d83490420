#include "pivot/sim/robot_backend.h"

#include <cmath>

namespace pivot {
namespace sim {

double Yaw(const Quat& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

const std::array<const char*, kNumJoints> kJointNames = {
    "rhy", "rhr", "rhp", "rk",  "rap", "rar",                 // right leg
    "lhy", "lhr", "lhp", "lk",  "lap", "lar",                 // left leg
    "ty",  "tp",                                              // chest
    "hy",  "hp",                                              // neck
    "rsp", "rsr", "rsy", "re",  "rwy", "rwp", "rh",           // right arm + hand
    "lsp", "lsr", "lsy", "le",  "lwy", "lwp", "lh"};          // left arm + hand

const std::array<const char*, kNumFtSensors> kFtFrameNames = {"r_wrist_ft", "l_wrist_ft",
                                                              "r_ankle_ft", "l_ankle_ft"};

int JointIndex(const std::string& name) {
  for (int i = 0; i < kNumJoints; ++i) {
    if (name == kJointNames[i]) return i;
  }
  return -1;
}

std::array<double, kNumJoints> HalfSittingPosture() {
  return {0, 0, -0.4538, 0.8727, -0.4189, 0,                //
          0, 0, -0.4538, 0.8727, -0.4189, 0,                //
          0, 0,                                             //
          0, 0,                                             //
          0.2618, -0.1745, 0, -0.5236, 0, 0, 0.1,           //
          0.2618, 0.1745, 0, -0.5236, 0, 0, 0.1};
}

bool RobotBackend::Configure(std::string* error) {
  if (state_ != State::kUnconfigured) {
    if (error) *error = std::string(Name()) + ": Configure called twice";
    return false;
  }
  JointLimitsTable limits{};
  std::array<double, kNumJoints> initial{};
  if (!OnConfigure(&limits, &initial, error)) return false;
  if (!guard_.Configure(limits, initial, error)) return false;
  OnTargets(guard_.command());
  holding_ = false;
  state_ = State::kInactive;
  return true;
}

bool RobotBackend::Activate(std::string* error) {
  if (state_ != State::kInactive) {
    if (error) *error = std::string(Name()) + ": Activate needs state inactive, is " + ToString(state_);
    return false;
  }
  if (!OnActivate(error)) return false;
  state_ = State::kActive;
  return true;
}

bool RobotBackend::Deactivate(std::string* error) {
  if (state_ != State::kActive) {
    if (error) *error = std::string(Name()) + ": Deactivate needs state active, is " + ToString(state_);
    return false;
  }
  if (!OnDeactivate(error)) return false;
  state_ = State::kInactive;
  return true;
}

bool RobotBackend::Read(RobotSample* sample) {
  if (state_ == State::kUnconfigured || sample == nullptr) return false;
  OnRead(sample);
  sample->command_rejects = guard_.rejects();
  sample->holding = holding_;
  return true;
}

bool RobotBackend::Write(const JointTargets& targets) {
  if (state_ != State::kActive) return false;
  if (holding_) {
    guard_.CountExternalReject(CommandGuard::Reason::kHolding);
    return false;
  }
  if (!guard_.Submit(targets.q)) return false;
  OnTargets(guard_.command());
  return true;
}

bool RobotBackend::Advance() {
  if (state_ != State::kActive) return false;
  return OnAdvance();
}

void RobotBackend::SetHold(bool hold) {
  if (state_ == State::kUnconfigured || hold == holding_) return;
  // Both edges re-anchor the guard on the measured posture: entering the hold freezes the
  // robot where it is; leaving it makes "where it is" the reference for the next command.
  OnRead(&scratch_);
  guard_.Reset(scratch_.q);
  holding_ = hold;
  OnTargets(guard_.command());
}

const char* ToString(RobotBackend::State s) {
  switch (s) {
    case RobotBackend::State::kUnconfigured: return "unconfigured";
    case RobotBackend::State::kInactive: return "inactive";
    case RobotBackend::State::kActive: return "active";
  }
  return "unknown";
}

}  // namespace sim
}  // namespace pivot
