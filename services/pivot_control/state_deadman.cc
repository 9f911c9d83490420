#include "state_deadman.h"

#include <cmath>

namespace pivot::pivot_control {

namespace {
double Seconds(StateDeadman::TimePoint::duration d) {
  return std::chrono::duration<double>(d).count();
}
StateDeadman::TimePoint::duration FromSeconds(double s) {
  return std::chrono::round<StateDeadman::TimePoint::duration>(std::chrono::duration<double>(s));
}
}  // namespace

bool StateDeadmanOptions::IsValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!std::isfinite(period_s) || period_s <= 0.0)
    return fail("deadman period must be finite and > 0");
  if (realtime_periods < 1) return fail("--deadman-periods must be >= 1");
  if (!std::isfinite(lockstep_timeout_s) || lockstep_timeout_s <= 0.0)
    return fail("--lockstep-deadman must be finite and > 0 s");
  if (why) why->clear();
  return true;
}

StateDeadman::StateDeadman(StateDeadmanOptions options)
    : options_(options), threshold_(FromSeconds(options.threshold_s())) {}

StateDeadman::Verdict StateDeadman::OnState(std::uint64_t step, TimePoint arrival) {
  if (!armed_) {
    // Armed once two states came within the threshold of each other: the stream runs at its
    // rate. Before that (a robot gateway starting up, discovery settling) gaps are no fault.
    if (seen_ && step == last_step_) return Verdict::kResent;
    if (seen_ && arrival - last_arrival_ < threshold_) armed_ = true;
    seen_ = true;
    last_step_ = step;
    last_arrival_ = arrival;
    return Verdict::kRun;
  }
  if (step == last_step_) return Verdict::kResent;
  const TimePoint last_arrival_before = last_arrival_;
  const double gap = arrival > last_arrival_ ? Seconds(arrival - last_arrival_) : 0.0;
  const bool next = step == last_step_ + 1;
  const std::uint64_t before = last_step_;
  last_step_ = step;
  if (arrival > last_arrival_) last_arrival_ = arrival;
  const bool realtime = options_.mode == RobotClockMode::kRealtime;
  if (sticky_) return Verdict::kStickyHold;
  if (holding_) {
    // A hold while silent: over at any new state if no plan runs; lockstep: only the very
    // next step shows the robot waited for us.
    if (next || !running_) {
      holding_ = false;
      return Verdict::kRun;
    }
    sticky_ = true;
    moved_on_step_ = before;
    return Verdict::kStickyHold;
  }
  if (running_ && arrival - last_arrival_before >= threshold_) {
    // The silence ended before the loop woke to see it. Realtime: the hold it would have
    // entered. Lockstep: harmless if this is the next step (the robot waited), else the robot
    // moved on without the controller.
    if (realtime) {
      Enter(gap, true);
      return Verdict::kStickyHold;
    }
    if (!next) {
      Enter(gap, true);
      moved_on_step_ = before;
      return Verdict::kStickyHold;
    }
  }
  return Verdict::kRun;
}

bool StateDeadman::OnSilence(TimePoint now) {
  if (!armed_) return false;
  if (holding_) return true;
  if (now - last_arrival_ >= threshold_)
    Enter(SilenceAt(now), running_ && options_.mode == RobotClockMode::kRealtime);
  return holding_;
}

StateDeadman::TimePoint StateDeadman::NextCheck(TimePoint now) const {
  if (!armed_) return now + std::chrono::milliseconds(100);
  if (holding_) return now + FromSeconds(options_.period_s);
  const TimePoint at = last_arrival_ + threshold_;
  return at > now ? at : now;
}

void StateDeadman::Clear() {
  holding_ = false;
  sticky_ = false;
  moved_on_step_ = 0;
}

double StateDeadman::SilenceAt(TimePoint now) const {
  if (!armed_ || now <= last_arrival_) return 0.0;
  return Seconds(now - last_arrival_);
}

void StateDeadman::Enter(double silence_s, bool sticky) {
  holding_ = true;
  sticky_ = sticky;
  hold_silence_s_ = silence_s;
}

}  // namespace pivot::pivot_control
