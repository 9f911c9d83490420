#include "pivot/sim/command_guard.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace pivot {
namespace sim {
namespace {

JointLimitsTable Limits() {
  JointLimitsTable t{};
  for (auto& l : t) l = {-1.0, 2.0, 3.0};  // 3 rad/s -> 0.015 rad per 5 ms
  return t;
}

class CommandGuardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    initial_.fill(0.5);
    std::string err;
    ASSERT_TRUE(guard_.Configure(Limits(), initial_, &err)) << err;
  }
  std::array<double, kGuardJoints> initial_{};
  CommandGuard guard_;
};

TEST_F(CommandGuardTest, AcceptsSmallSteps) {
  auto q = initial_;
  for (int k = 1; k <= 10; ++k) {
    q[3] = 0.5 + 0.014 * k;
    EXPECT_TRUE(guard_.Submit(q));
  }
  EXPECT_EQ(guard_.rejects(), 0u);
  EXPECT_EQ(guard_.accepted(), 10u);
  EXPECT_DOUBLE_EQ(guard_.command()[3], 0.5 + 0.14);
}

TEST_F(CommandGuardTest, RefusesNonFiniteAndHoldsLast) {
  auto q = initial_;
  q[7] = 0.51;
  ASSERT_TRUE(guard_.Submit(q));
  auto bad = q;
  bad[12] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(guard_.Submit(bad));
  bad[12] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(guard_.Submit(bad));
  EXPECT_EQ(guard_.rejects(), 2u);
  EXPECT_EQ(guard_.last_reject(), CommandGuard::Reason::kNonFinite);
  EXPECT_EQ(guard_.last_reject_joint(), 12);
  EXPECT_EQ(guard_.command(), q);  // the whole last valid vector is kept
}

TEST_F(CommandGuardTest, RefusesOutsideLimits) {
  CommandGuard g;
  std::array<double, kGuardJoints> init{};
  init.fill(1.995);
  std::string err;
  ASSERT_TRUE(g.Configure(Limits(), init, &err)) << err;
  auto q = init;
  q[0] = 2.001;  // slow enough, but above the upper limit
  EXPECT_FALSE(g.Submit(q));
  EXPECT_EQ(g.last_reject(), CommandGuard::Reason::kAboveUpper);
  EXPECT_EQ(g.last_reject_joint(), 0);
  q[0] = 2.0;
  EXPECT_TRUE(g.Submit(q));

  init.fill(-0.995);
  ASSERT_TRUE(g.Configure(Limits(), init, &err)) << err;
  q = init;
  q[29] = -1.001;
  EXPECT_FALSE(g.Submit(q));
  EXPECT_EQ(g.last_reject(), CommandGuard::Reason::kBelowLower);
  EXPECT_EQ(g.last_reject_joint(), 29);
}

TEST_F(CommandGuardTest, RefusesTooFastRelativeToLastAccepted) {
  auto q = initial_;
  q[5] = 0.5 + 0.016;  // 3.2 rad/s > 3 rad/s
  EXPECT_FALSE(guard_.Submit(q));
  EXPECT_EQ(guard_.last_reject(), CommandGuard::Reason::kTooFast);
  EXPECT_EQ(guard_.last_reject_joint(), 5);
  // A refused vector does not move the reference: the same target is still too fast...
  EXPECT_FALSE(guard_.Submit(q));
  // ...but a step from the last accepted one is fine.
  q[5] = 0.5 + 0.01;
  EXPECT_TRUE(guard_.Submit(q));
  q[5] = 0.5 + 0.016;
  EXPECT_TRUE(guard_.Submit(q));
  EXPECT_EQ(guard_.rejects(), 2u);
}

TEST_F(CommandGuardTest, ResetMovesReferenceWithoutSpeedCheck) {
  auto q = initial_;
  q.fill(1.5);
  EXPECT_FALSE(guard_.Submit(q));
  guard_.Reset(q);
  EXPECT_EQ(guard_.command(), q);
  EXPECT_TRUE(guard_.Submit(q));
}

TEST(CommandGuardConfig, RefusesBadLimitsWithMessage) {
  CommandGuard g;
  std::array<double, kGuardJoints> init{};
  auto lim = Limits();
  lim[4].velocity = 0.0;
  std::string err;
  EXPECT_FALSE(g.Configure(lim, init, &err));
  EXPECT_NE(err.find("joint 4"), std::string::npos) << err;
  EXPECT_FALSE(g.configured());
  lim = Limits();
  lim[2] = {1.0, -1.0, 1.0};
  EXPECT_FALSE(g.Configure(lim, init, &err));
  EXPECT_NE(err.find("joint 2"), std::string::npos) << err;
  lim = Limits();
  init[9] = 5.0;
  EXPECT_FALSE(g.Configure(lim, init, &err));
  EXPECT_NE(err.find("initial"), std::string::npos) << err;
  init[9] = 0.0;
  CommandGuard::Options o;
  o.period = -1;
  EXPECT_FALSE(g.Configure(lim, init, o, &err));
  EXPECT_NE(err.find("period"), std::string::npos) << err;
  // An unconfigured guard refuses everything.
  EXPECT_FALSE(g.Submit(init));
}

}  // namespace
}  // namespace sim
}  // namespace pivot
