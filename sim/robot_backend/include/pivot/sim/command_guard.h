// CommandGuard: the safety filter on the joint command path.
//
// A joint target vector is accepted only if every entry is finite, inside [lower, upper] of its
// joint, and reachable from the last accepted vector within one period at no more than the
// joint's speed limit. A refused vector is dropped whole (never clipped: a partially applied
// posture is a different posture) and the last accepted vector stays in force. Rejects are
// counted and the first offending joint and reason of the latest reject are kept for health
// reporting. No allocation after construction.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace pivot {
namespace sim {

constexpr int kGuardJoints = 30;

struct JointLimits {
  double lower = 0.0;     // rad
  double upper = 0.0;     // rad
  double velocity = 0.0;  // rad/s, > 0
};
using JointLimitsTable = std::array<JointLimits, kGuardJoints>;

class CommandGuard {
 public:
  struct Options {
    // Control period the speed check assumes, s.
    double period = 0.005;
    // Accepted speed = velocity limit * speed_factor. 1 = exactly the model's limit.
    double speed_factor = 1.0;
    // Slack on the position limits, rad (absorbs round-off of targets computed at a limit).
    double position_slack = 1e-9;
    bool IsValid(std::string* why) const;
  };

  enum class Reason { kNone, kNonFinite, kBelowLower, kAboveUpper, kTooFast, kHolding };

  CommandGuard() = default;
  // Limits must be valid (lower <= upper, velocity > 0, all finite) and `initial` inside them;
  // returns false with a message otherwise and leaves the guard unconfigured (refusing all).
  bool Configure(const JointLimitsTable& limits, const std::array<double, kGuardJoints>& initial,
                 const Options& options, std::string* error);
  bool Configure(const JointLimitsTable& limits, const std::array<double, kGuardJoints>& initial,
                 std::string* error) {
    return Configure(limits, initial, Options(), error);
  }

  // Checks `q`; if accepted it becomes the command in force. Returns whether accepted.
  bool Submit(const std::array<double, kGuardJoints>& q);

  // Counts a refusal made by the caller for a reason outside the guard (e.g. holding).
  void CountExternalReject(Reason reason);

  // Replaces the command in force without the speed check (used when a hold starts/ends: the
  // measured posture becomes the reference). Non-finite entries are ignored.
  void Reset(const std::array<double, kGuardJoints>& q);

  const std::array<double, kGuardJoints>& command() const { return last_; }
  std::uint64_t rejects() const { return rejects_; }
  std::uint64_t accepted() const { return accepted_; }
  Reason last_reject() const { return last_reason_; }
  int last_reject_joint() const { return last_joint_; }  // -1 if not joint-specific
  bool configured() const { return configured_; }
  const JointLimitsTable& limits() const { return limits_; }

 private:
  bool configured_ = false;
  Options options_;
  JointLimitsTable limits_{};
  std::array<double, kGuardJoints> last_{};
  std::uint64_t rejects_ = 0;
  std::uint64_t accepted_ = 0;
  Reason last_reason_ = Reason::kNone;
  int last_joint_ = -1;
};

const char* ToString(CommandGuard::Reason r);

}  // namespace sim
}  // namespace pivot
