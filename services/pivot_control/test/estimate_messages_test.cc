// The object estimate's IDL conversion and the step schedule that makes its application
// repeatable in lockstep runs (estimate_messages.h).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "estimate_messages.h"

namespace pivot::pivot_control {
namespace {

pivot::estimator::ObjectEstimate Message(std::uint64_t step) {
  pivot::estimator::ObjectEstimate m;
  m.step(step);
  m.stamp(0.005 * static_cast<double>(step));
  m.valid(true);
  m.mass(3.2);
  m.mass_observable(true);
  m.residual_rms(1.1);
  m.grasp_right().position({0.01, -0.002, 0.003});
  m.grasp_right().rotation({0.0, 0.01, 0.0});
  m.grasp_right().observable(true);
  m.grasp_left().position({0.0, 0.0, 0.0});
  m.grasp_left().observable(false);
  return m;
}

TimedEstimate At(std::uint64_t step) { return EstimateFromIdl(Message(step)); }

TEST(EstimateMessages, ConvertsFieldByFieldAndRefusesNonFiniteParts) {
  const TimedEstimate t = At(400);
  EXPECT_EQ(t.step, 400u);
  EXPECT_DOUBLE_EQ(t.stamp, 2.0);
  EXPECT_TRUE(t.estimate.valid);
  EXPECT_TRUE(t.estimate.mass_observable);
  EXPECT_DOUBLE_EQ(t.estimate.mass, 3.2);
  EXPECT_DOUBLE_EQ(t.estimate.residual_rms, 1.1);
  EXPECT_TRUE(t.estimate.grasp_observable[0]);
  EXPECT_FALSE(t.estimate.grasp_observable[1]);
  EXPECT_DOUBLE_EQ(t.estimate.grasp_position[0].x(), 0.01);
  EXPECT_DOUBLE_EQ(t.estimate.grasp_rotation[0].y(), 0.01);

  pivot::estimator::ObjectEstimate bad = Message(400);
  bad.mass(std::numeric_limits<double>::quiet_NaN());
  bad.grasp_right().position({0.0, std::numeric_limits<double>::infinity(), 0.0});
  const TimedEstimate b = EstimateFromIdl(bad);
  EXPECT_FALSE(b.estimate.mass_observable);
  EXPECT_FALSE(b.estimate.grasp_observable[0]);
  EXPECT_TRUE(b.estimate.grasp_position[0].allFinite());
  bad.residual_rms(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(EstimateFromIdl(bad).estimate.valid);
}

TEST(EstimateSchedule, AnEstimateTakesEffectExactlyDelayStepsAfterItsNewestSample) {
  EstimateSchedule s(200);
  TimedEstimate out;
  s.Push(At(100));
  s.Push(At(120));
  EXPECT_FALSE(s.Take(299, &out));
  ASSERT_TRUE(s.Take(300, &out));
  EXPECT_EQ(out.step, 100u);
  EXPECT_FALSE(s.Take(319, &out));
  ASSERT_TRUE(s.Take(320, &out));
  EXPECT_EQ(out.step, 120u);
  EXPECT_FALSE(s.Take(321, &out));
  EXPECT_EQ(s.late(), 0u);
  // Whether the estimates were pushed long before or just in time makes no difference.
  EstimateSchedule t(200);
  t.Push(At(100));
  EXPECT_FALSE(t.Take(299, &out));
  t.Push(At(120));
  ASSERT_TRUE(t.Take(300, &out));
  EXPECT_EQ(out.step, 100u);
}

TEST(EstimateSchedule, SeveralDueAtOnceGiveTheNewestAndALateOneIsCounted) {
  EstimateSchedule s(200);
  TimedEstimate out;
  EXPECT_FALSE(s.Take(500, &out));
  s.Push(At(100));  // due at 300, pushed after step 500: late
  s.Push(At(250));  // due at 450: late
  s.Push(At(400));  // due at 600
  EXPECT_EQ(s.late(), 2u);
  ASSERT_TRUE(s.Take(501, &out));
  EXPECT_EQ(out.step, 250u);
  EXPECT_EQ(s.waiting(), 1);
  // Out of order or repeated estimates are dropped.
  s.Push(At(390));
  s.Push(At(400));
  EXPECT_EQ(s.dropped(), 2u);
  EXPECT_EQ(s.waiting(), 1);
}

TEST(EstimateSchedule, AFullScheduleDropsItsOldest) {
  EstimateSchedule s(1000);
  for (int i = 0; i < EstimateSchedule::kCapacity + 3; ++i) s.Push(At(10 * (i + 1)));
  EXPECT_EQ(s.waiting(), EstimateSchedule::kCapacity);
  EXPECT_EQ(s.dropped(), 3u);
  TimedEstimate out;
  ASSERT_TRUE(s.Take(1040, &out));  // only the fourth (step 40) and older are due; 1..3 dropped
  EXPECT_EQ(out.step, 40u);
}

}  // namespace
}  // namespace pivot::pivot_control
