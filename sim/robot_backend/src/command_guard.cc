#include "pivot/sim/command_guard.h"

#include <cmath>
#include <sstream>

namespace pivot {
namespace sim {

bool CommandGuard::Options::IsValid(std::string* why) const {
  std::ostringstream err;
  if (!(std::isfinite(period) && period > 0.0)) err << "period must be finite and > 0; ";
  if (!(std::isfinite(speed_factor) && speed_factor > 0.0))
    err << "speed_factor must be finite and > 0; ";
  if (!(std::isfinite(position_slack) && position_slack >= 0.0))
    err << "position_slack must be finite and >= 0; ";
  if (why) *why = err.str();
  return err.str().empty();
}

bool CommandGuard::Configure(const JointLimitsTable& limits,
                             const std::array<double, kGuardJoints>& initial,
                             const Options& options, std::string* error) {
  configured_ = false;
  std::string why;
  if (!options.IsValid(&why)) {
    if (error) *error = "CommandGuard options: " + why;
    return false;
  }
  for (int i = 0; i < kGuardJoints; ++i) {
    const JointLimits& l = limits[i];
    std::ostringstream err;
    if (!std::isfinite(l.lower) || !std::isfinite(l.upper) || l.lower > l.upper)
      err << "joint " << i << ": position limits [" << l.lower << ", " << l.upper
          << "] are not a finite interval";
    else if (!(std::isfinite(l.velocity) && l.velocity > 0.0))
      err << "joint " << i << ": velocity limit " << l.velocity << " must be finite and > 0";
    else if (!std::isfinite(initial[i]) || initial[i] < l.lower - options.position_slack ||
             initial[i] > l.upper + options.position_slack)
      err << "joint " << i << ": initial position " << initial[i] << " outside [" << l.lower
          << ", " << l.upper << "]";
    if (!err.str().empty()) {
      if (error) *error = "CommandGuard: " + err.str();
      return false;
    }
  }
  options_ = options;
  limits_ = limits;
  last_ = initial;
  rejects_ = 0;
  accepted_ = 0;
  last_reason_ = Reason::kNone;
  last_joint_ = -1;
  configured_ = true;
  return true;
}

bool CommandGuard::Submit(const std::array<double, kGuardJoints>& q) {
  if (!configured_) {
    ++rejects_;
    last_reason_ = Reason::kHolding;
    last_joint_ = -1;
    return false;
  }
  Reason reason = Reason::kNone;
  int joint = -1;
  for (int i = 0; i < kGuardJoints && reason == Reason::kNone; ++i) {
    const JointLimits& l = limits_[i];
    const double v = q[i];
    if (!std::isfinite(v)) {
      reason = Reason::kNonFinite;
    } else if (v < l.lower - options_.position_slack) {
      reason = Reason::kBelowLower;
    } else if (v > l.upper + options_.position_slack) {
      reason = Reason::kAboveUpper;
    } else if (std::abs(v - last_[i]) >
               l.velocity * options_.speed_factor * options_.period) {
      reason = Reason::kTooFast;
    }
    if (reason != Reason::kNone) joint = i;
  }
  if (reason != Reason::kNone) {
    ++rejects_;
    last_reason_ = reason;
    last_joint_ = joint;
    return false;
  }
  last_ = q;
  ++accepted_;
  return true;
}

void CommandGuard::CountExternalReject(Reason reason) {
  ++rejects_;
  last_reason_ = reason;
  last_joint_ = -1;
}

void CommandGuard::Reset(const std::array<double, kGuardJoints>& q) {
  for (int i = 0; i < kGuardJoints; ++i) {
    if (std::isfinite(q[i])) last_[i] = q[i];
  }
}

const char* ToString(CommandGuard::Reason r) {
  switch (r) {
    case CommandGuard::Reason::kNone: return "none";
    case CommandGuard::Reason::kNonFinite: return "non-finite target";
    case CommandGuard::Reason::kBelowLower: return "target below lower joint limit";
    case CommandGuard::Reason::kAboveUpper: return "target above upper joint limit";
    case CommandGuard::Reason::kTooFast: return "target implies joint speed above limit";
    case CommandGuard::Reason::kHolding: return "holding position";
  }
  return "unknown";
}

}  // namespace sim
}  // namespace pivot
