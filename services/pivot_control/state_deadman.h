// StateDeadman: the controller's own deadman on the robot state stream (DESIGN §9, issue 8
// "SIGKILL of the robot gateway: the controller enters safe hold within 3 periods of silence").
// Plain C++ without DDS or a clock of its own: the caller passes the arrival times (the DDS
// listener's steady clock) and "now", so the unit test injects the clock and every decision is
// a function of those times. No allocation, no locks: it runs on the loop thread.
//
// The rule differs with the robot's clock (DESIGN §2), given by pivot_control --robot-mode:
//
// * realtime (hrp2_gateway --mode realtime, a real robot): the robot moves on its own clock.
//   No new state for `realtime_periods` periods (default 3 x 5 ms = 15 ms) -> safe hold, and
//   the hold is STICKY: the robot went on without the controller, so the plan's progress no
//   longer matches it; only an explicit reset or a new plan leaves it. A gap between two
//   arrivals longer than the threshold counts as well, so the verdict depends on when states
//   arrived, not on when the loop thread happened to wake.
//
// * lockstep (the default; tests, scenarios, the demo): the simulator does not advance while
//   nobody answers, so silence cannot move the robot, and a loaded 2-core machine stalls
//   processes for hundreds of ms without anything being dead. 15 ms there would hold and void
//   good goals. So: a longer wall-clock threshold (`lockstep_timeout_s`, default 0.5 s: above
//   the lockstep gateway's 200 ms re-send of a waiting state, below the operator gateway's 1 s
//   verdict on a silent robot), the hold is REPORTED while silent, and it ends by itself only
//   if the very next lockstep step (last step + 1) arrives: the robot did not move meanwhile,
//   the plan is still valid, and the run stays exactly what it would have been. Any other new
//   step after the hold (a jump, or a restarted robot counting from 0) means the robot moved
//   without the controller: the hold becomes sticky as in realtime.
//
// Only a running plan makes a hold sticky. While nothing runs (idle, done, held by command or
// e-stop) silence is reported the same way but ends at the next new state, whatever its step:
// no plan's progress depends on it, and a sticky fault there would only need a reset for
// nothing (a realtime gateway's start-up or a discovery hiccup did that, tests/faults).
//
// A re-sent state (the step already answered) is not new: it neither feeds the deadman nor
// ends a hold (it is answered with the hold posture, which is the same command).
//
// The deadman arms once two new states arrived within the threshold of each other: a realtime
// gateway starting up published step 0 and then paused 17 ms (discovery) before step 1, which
// would otherwise have held the controller before anything ran.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace pivot::pivot_control {

enum class RobotClockMode { kLockstep, kRealtime };

struct StateDeadmanOptions {
  RobotClockMode mode = RobotClockMode::kLockstep;
  double period_s = 0.005;          // robot state period (200 Hz, DESIGN §2)
  int realtime_periods = 3;         // realtime threshold, in periods
  double lockstep_timeout_s = 0.5;  // lockstep threshold, wall time [s]

  // Silence that enters the hold in this mode [s].
  double threshold_s() const {
    return mode == RobotClockMode::kRealtime ? realtime_periods * period_s : lockstep_timeout_s;
  }
  bool IsValid(std::string* why) const;
};

class StateDeadman {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  enum class Verdict {
    kRun,         // step the controller on this state
    kResent,      // the state already answered: answer it the same way (held or not)
    kHold,        // hold, ends at the next lockstep step (lockstep silence)
    kStickyHold,  // hold until Clear() (realtime silence, or lockstep robot moved on)
  };

  explicit StateDeadman(StateDeadmanOptions options);

  // Whether the controller is running a plan now (the loop says so before each call).
  void SetPlanRunning(bool running) { running_ = running; }
  // A robot state of `step` arrived at `arrival`. kRun or kResent when not holding.
  Verdict OnState(std::uint64_t step, TimePoint arrival);
  // Nothing arrived; it is `now`. Enters the hold when the silence reached the threshold.
  // Returns whether the controller is holding for silence.
  bool OnSilence(TimePoint now);
  // When the caller should call OnSilence next if nothing arrives: the instant the silence
  // reaches the threshold, or one period on while holding (the status rate while held).
  TimePoint NextCheck(TimePoint now) const;
  // The explicit command (reset, new plan) that leaves a sticky hold. A hold whose silence
  // goes on is entered again at the next OnSilence/OnState.
  void Clear();

  bool holding() const { return holding_; }
  bool sticky() const { return sticky_; }
  bool armed() const { return armed_; }
  std::uint64_t last_step() const { return last_step_; }
  // Wall time from the last new state to `now` [s] (0 before the deadman is armed).
  double SilenceAt(TimePoint now) const;
  // The silence when the current (or last) hold was entered [s].
  double hold_silence_s() const { return hold_silence_s_; }
  // The step after which the robot moved without the controller (sticky in lockstep), or 0.
  std::uint64_t moved_on_step() const { return moved_on_step_; }
  const StateDeadmanOptions& options() const { return options_; }

 private:
  void Enter(double silence_s, bool sticky);

  StateDeadmanOptions options_;
  TimePoint::duration threshold_;
  bool seen_ = false;   // a first state was seen
  bool armed_ = false;  // two states within the threshold were seen: the stream runs
  std::uint64_t last_step_ = 0;
  TimePoint last_arrival_{};
  bool running_ = false;
  bool holding_ = false;
  bool sticky_ = false;
  double hold_silence_s_ = 0.0;
  std::uint64_t moved_on_step_ = 0;
};

}  // namespace pivot::pivot_control
