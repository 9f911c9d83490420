// Lifecycle and guard wiring of RobotBackend, exercised through a minimal first-order servo
// model (a test double for the base class, not a robot backend).
#include "pivot/sim/robot_backend.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace pivot {
namespace sim {
namespace {

class FirstOrderServo : public RobotBackend {
 public:
  const char* Name() const override { return "first_order_servo"; }
  std::array<double, kNumJoints> target{};
  std::array<double, kNumJoints> q{};
  int steps = 0;

 protected:
  bool OnConfigure(JointLimitsTable* limits, std::array<double, kNumJoints>* initial,
                   std::string*) override {
    for (auto& l : *limits) l = {-2.0, 2.0, 2.0};
    q = HalfSittingPosture();
    *initial = q;
    return true;
  }
  void OnRead(RobotSample* s) override {
    s->step = steps;
    s->q = q;
  }
  void OnTargets(const std::array<double, kNumJoints>& t) override { target = t; }
  bool OnAdvance() override {
    for (int i = 0; i < kNumJoints; ++i) q[i] += 0.5 * (target[i] - q[i]);
    ++steps;
    return true;
  }
};

TEST(RobotBackend, JointTablesAreConsistent) {
  EXPECT_EQ(JointIndex("rhy"), 0);
  EXPECT_EQ(JointIndex("lar"), 11);
  EXPECT_EQ(JointIndex("hp"), 15);
  EXPECT_EQ(JointIndex("re"), 19);
  EXPECT_EQ(JointIndex("lh"), 29);
  EXPECT_EQ(JointIndex("nope"), -1);
  const auto hs = HalfSittingPosture();
  EXPECT_DOUBLE_EQ(hs[JointIndex("lk")], 0.8727);
  EXPECT_DOUBLE_EQ(hs[JointIndex("rsr")], -0.1745);
  EXPECT_DOUBLE_EQ(hs[JointIndex("lsr")], 0.1745);
}

TEST(RobotBackend, LifecycleOrderIsEnforced) {
  FirstOrderServo b;
  std::string err;
  RobotSample s;
  JointTargets t;
  EXPECT_FALSE(b.Read(&s));
  EXPECT_FALSE(b.Activate(&err));
  EXPECT_NE(err.find("unconfigured"), std::string::npos) << err;
  ASSERT_TRUE(b.Configure(&err)) << err;
  EXPECT_FALSE(b.Configure(&err));
  EXPECT_EQ(b.state(), RobotBackend::State::kInactive);
  EXPECT_TRUE(b.Read(&s));
  t.q = HalfSittingPosture();
  EXPECT_FALSE(b.Write(t));  // inactive
  EXPECT_FALSE(b.Advance());
  ASSERT_TRUE(b.Activate(&err)) << err;
  EXPECT_TRUE(b.Write(t));
  EXPECT_TRUE(b.Advance());
  ASSERT_TRUE(b.Deactivate(&err)) << err;
  EXPECT_FALSE(b.Advance());
  EXPECT_FALSE(b.Deactivate(&err));
}

TEST(RobotBackend, GuardRefusalKeepsLastTargetAndIsReported) {
  FirstOrderServo b;
  std::string err;
  ASSERT_TRUE(b.Configure(&err)) << err;
  ASSERT_TRUE(b.Activate(&err)) << err;
  JointTargets t;
  t.q = HalfSittingPosture();
  t.q[0] += 0.005;
  ASSERT_TRUE(b.Write(t));
  const auto good = b.target;
  JointTargets bad = t;
  bad.q[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(b.Write(bad));
  bad = t;
  bad.q[4] += 0.5;  // 100 rad/s
  EXPECT_FALSE(b.Write(bad));
  EXPECT_EQ(b.target, good);
  RobotSample s;
  ASSERT_TRUE(b.Read(&s));
  EXPECT_EQ(s.command_rejects, 2u);
}

TEST(RobotBackend, HoldFreezesMeasuredPostureAndRefusesCommands) {
  FirstOrderServo b;
  std::string err;
  ASSERT_TRUE(b.Configure(&err)) << err;
  ASSERT_TRUE(b.Activate(&err)) << err;
  JointTargets t;
  t.q = HalfSittingPosture();
  t.q[16] += 0.009;
  ASSERT_TRUE(b.Write(t));
  ASSERT_TRUE(b.Advance());  // q moves half way
  const double mid = b.q[16];
  b.SetHold(true);
  EXPECT_DOUBLE_EQ(b.target[16], mid);
  EXPECT_FALSE(b.Write(t));
  RobotSample s;
  ASSERT_TRUE(b.Read(&s));
  EXPECT_TRUE(s.holding);
  EXPECT_EQ(s.command_rejects, 1u);
  b.SetHold(false);
  EXPECT_TRUE(b.Write(t));
}

}  // namespace
}  // namespace sim
}  // namespace pivot
