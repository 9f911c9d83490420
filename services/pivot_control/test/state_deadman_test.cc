// StateDeadman with an injected clock: every time below is a made-up steady_clock instant, so
// the verdicts are exact and the test is deterministic (no sleeping, no timing).
#include "state_deadman.h"

#include <gtest/gtest.h>

namespace pivot::pivot_control {
namespace {

using V = StateDeadman::Verdict;
using TP = StateDeadman::TimePoint;
using std::chrono::microseconds;
using std::chrono::milliseconds;

const TP t0 = TP() + std::chrono::hours(1);

StateDeadmanOptions Realtime() {
  StateDeadmanOptions o;
  o.mode = RobotClockMode::kRealtime;
  return o;
}
StateDeadmanOptions Lockstep() { return StateDeadmanOptions(); }

// Two states 5 ms apart, the second (`step`) at `at`: the stream runs, the deadman is armed.
void Arm(StateDeadman* d, std::uint64_t step, TP at) {
  d->SetPlanRunning(true);
  ASSERT_EQ(d->OnState(step - 1, at - milliseconds(5)), V::kRun);
  ASSERT_EQ(d->OnState(step, at), V::kRun);
  ASSERT_TRUE(d->armed());
}

TEST(StateDeadman, DefaultsAreThreePeriodsRealtimeAndHalfASecondLockstep) {
  EXPECT_DOUBLE_EQ(Realtime().threshold_s(), 0.015);
  EXPECT_DOUBLE_EQ(Lockstep().threshold_s(), 0.5);
  std::string why;
  EXPECT_TRUE(Realtime().IsValid(&why)) << why;
  auto bad = Realtime();
  bad.realtime_periods = 0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("deadman-periods"), std::string::npos) << why;
  bad = Lockstep();
  bad.lockstep_timeout_s = -1.0;
  EXPECT_FALSE(bad.IsValid(&why));
}

TEST(StateDeadman, NeverHoldsBeforeTheStreamRuns) {
  StateDeadman d(Realtime());
  EXPECT_FALSE(d.OnSilence(t0 + std::chrono::seconds(10)));
  EXPECT_EQ(d.NextCheck(t0), t0 + milliseconds(100));
  // A gateway starting up: step 0, a 17 ms pause, step 1; then 5 ms apart.
  EXPECT_EQ(d.OnState(0, t0), V::kRun);
  EXPECT_FALSE(d.OnSilence(t0 + milliseconds(16)));
  EXPECT_EQ(d.OnState(1, t0 + milliseconds(17)), V::kRun);
  EXPECT_FALSE(d.armed());
  EXPECT_FALSE(d.holding());
  EXPECT_EQ(d.OnState(1, t0 + milliseconds(18)), V::kResent);
  EXPECT_EQ(d.OnState(2, t0 + milliseconds(22)), V::kRun);
  EXPECT_TRUE(d.armed());
  EXPECT_TRUE(d.OnSilence(t0 + milliseconds(37)));
}

TEST(StateDeadman, RealtimeStatesEveryPeriodRun) {
  StateDeadman d(Realtime());
  for (int k = 1; k < 100; ++k) {
    // 5 ms apart with up to 9.9 ms of jitter on one arrival: never three periods.
    const TP at = t0 + milliseconds(5 * k) + (k == 50 ? microseconds(9900) : microseconds(0));
    EXPECT_EQ(d.OnState(static_cast<std::uint64_t>(k), at), V::kRun) << k;
    EXPECT_FALSE(d.OnSilence(at + microseconds(100)));
  }
}

TEST(StateDeadman, RealtimeSilenceOfThreePeriodsIsAStickyHold) {
  StateDeadman d(Realtime());
  Arm(&d, 100, t0);
  // The loop sleeps until the deadline NextCheck gives and not longer.
  EXPECT_EQ(d.NextCheck(t0 + milliseconds(1)), t0 + milliseconds(15));
  EXPECT_FALSE(d.OnSilence(t0 + microseconds(14999)));
  EXPECT_TRUE(d.OnSilence(t0 + milliseconds(15)));
  EXPECT_TRUE(d.holding());
  EXPECT_TRUE(d.sticky());
  EXPECT_DOUBLE_EQ(d.hold_silence_s(), 0.015);
  EXPECT_EQ(d.last_step(), 100u);
  // While held the status goes out once a period.
  EXPECT_EQ(d.NextCheck(t0 + milliseconds(15)), t0 + milliseconds(20));
  // The robot coming back does not end it: the plan is void.
  EXPECT_EQ(d.OnState(101, t0 + milliseconds(30)), V::kStickyHold);
  EXPECT_EQ(d.OnState(102, t0 + milliseconds(35)), V::kStickyHold);
  EXPECT_EQ(d.OnState(102, t0 + milliseconds(36)), V::kResent);
  EXPECT_TRUE(d.OnSilence(t0 + milliseconds(37)));
  // Only the explicit command does.
  d.Clear();
  EXPECT_FALSE(d.holding());
  EXPECT_EQ(d.OnState(103, t0 + milliseconds(40)), V::kRun);
}

TEST(StateDeadman, RealtimeGapSeenOnlyAtTheNextArrivalStillHolds) {
  // The loop thread did not wake in the silence (descheduled); the late state shows the gap.
  StateDeadman d(Realtime());
  Arm(&d, 1, t0);
  EXPECT_EQ(d.OnState(5, t0 + milliseconds(21)), V::kStickyHold);
  EXPECT_DOUBLE_EQ(d.hold_silence_s(), 0.021);
}

TEST(StateDeadman, WithoutARunningPlanSilenceIsReportedAndEndsAtTheNextState) {
  for (const auto& options : {Realtime(), Lockstep()}) {
    StateDeadman d(options);
    Arm(&d, 10, t0);
    d.SetPlanRunning(false);  // idle, done, or held by command
    const auto silent = t0 + std::chrono::seconds(1);
    EXPECT_TRUE(d.OnSilence(silent));
    EXPECT_FALSE(d.sticky());
    EXPECT_EQ(d.OnState(500, silent + milliseconds(1)), V::kRun);  // any step: nothing to void
    EXPECT_FALSE(d.holding());
    // A gap seen only at the arrival is no hold at all.
    EXPECT_EQ(d.OnState(900, silent + std::chrono::seconds(2)), V::kRun);
    EXPECT_FALSE(d.holding());
  }
}

TEST(StateDeadman, ClearWhileStillSilentHoldsAgain) {
  StateDeadman d(Realtime());
  Arm(&d, 1, t0);
  ASSERT_TRUE(d.OnSilence(t0 + milliseconds(20)));
  d.Clear();  // a reset with no robot there
  EXPECT_TRUE(d.OnSilence(t0 + milliseconds(21)));
  EXPECT_TRUE(d.sticky());
}

TEST(StateDeadman, LockstepStallsUnderTheTimeoutDoNotHold) {
  StateDeadman d(Lockstep());
  Arm(&d, 1, t0);
  EXPECT_EQ(d.NextCheck(t0), t0 + milliseconds(500));
  EXPECT_FALSE(d.OnSilence(t0 + milliseconds(499)));
  // A re-sent waiting state (200 ms) is not new and does not feed the deadman.
  EXPECT_EQ(d.OnState(1, t0 + milliseconds(200)), V::kResent);
  EXPECT_EQ(d.OnState(2, t0 + milliseconds(450)), V::kRun);
  EXPECT_FALSE(d.holding());
}

TEST(StateDeadman, LockstepHoldIsReportedAndEndsAtTheNextStep) {
  StateDeadman d(Lockstep());
  Arm(&d, 41, t0);
  EXPECT_TRUE(d.OnSilence(t0 + milliseconds(500)));
  EXPECT_FALSE(d.sticky());
  EXPECT_DOUBLE_EQ(d.hold_silence_s(), 0.5);
  EXPECT_EQ(d.OnState(41, t0 + milliseconds(600)), V::kResent);  // the waiting state re-sent
  EXPECT_TRUE(d.holding());
  EXPECT_EQ(d.OnState(42, t0 + milliseconds(2000)), V::kRun);  // the robot waited for us
  EXPECT_FALSE(d.holding());
}

TEST(StateDeadman, LockstepLongStallEndingAtTheNextStepNeverHolds) {
  // Seen only at the arrival (no wake in between): the robot waited, nothing to hold.
  StateDeadman d(Lockstep());
  Arm(&d, 41, t0);
  EXPECT_EQ(d.OnState(42, t0 + std::chrono::seconds(3)), V::kRun);
  EXPECT_FALSE(d.holding());
}

TEST(StateDeadman, LockstepRobotThatMovedOnMakesTheHoldSticky) {
  StateDeadman d(Lockstep());
  Arm(&d, 41, t0);
  ASSERT_TRUE(d.OnSilence(t0 + milliseconds(700)));
  // A restarted robot counts from 0: not the step the controller waits for.
  EXPECT_EQ(d.OnState(0, t0 + std::chrono::seconds(2)), V::kStickyHold);
  EXPECT_TRUE(d.sticky());
  EXPECT_EQ(d.moved_on_step(), 41u);
  EXPECT_EQ(d.OnState(1, t0 + std::chrono::seconds(2) + milliseconds(5)), V::kStickyHold);
  d.Clear();
  EXPECT_EQ(d.OnState(2, t0 + std::chrono::seconds(2) + milliseconds(10)), V::kRun);
}

TEST(StateDeadman, LockstepJumpAfterALongGapIsSticky) {
  StateDeadman d(Lockstep());
  Arm(&d, 41, t0);
  EXPECT_EQ(d.OnState(60, t0 + milliseconds(800)), V::kStickyHold);
  EXPECT_EQ(d.moved_on_step(), 41u);
  // A jump within the timeout is left alone (lockstep never skips; no silence to blame).
  StateDeadman e(Lockstep());
  Arm(&e, 41, t0);
  EXPECT_EQ(e.OnState(43, t0 + milliseconds(10)), V::kRun);
}

}  // namespace
}  // namespace pivot::pivot_control
