// Standing in half-sitting for 60 s of sim time with a position-hold commander (issue 3).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim_test_util.h"

namespace pivot {
namespace sim {
namespace {

using testing::AnkleZmp;
using testing::E;
using testing::MidFeet;

TEST(SimBulletStanding, HalfSittingSixtySeconds) {
  BulletOptions o;
  o.box.enabled = false;  // the robot alone; default sensor noise stays on
  auto b = testing::Start(o);
  TruthSample t0, t;
  ASSERT_TRUE(b->Truth(&t0));
  const double weight = b->robot_mass() * o.gravity;
  EXPECT_NEAR(b->robot_mass(), 58.0, 1e-9);

  JointTargets hold;
  hold.q = HalfSittingPosture();
  RobotSample s;
  const int steps = static_cast<int>(60.0 / kControlPeriod);
  const int settle = static_cast<int>(0.5 / kControlPeriod);
  double max_fz_err = 0.0, max_zmp_err = 0.0, mean_fz = 0.0;
  int n = 0;
  for (int k = 0; k < steps; ++k) {
    ASSERT_TRUE(b->Write(hold));
    ASSERT_TRUE(b->Advance());
    ASSERT_TRUE(b->Read(&s));
    if (k < settle) continue;
    double fz = 0.0;
    const Eigen::Vector2d zmp = AnkleZmp(*b, s, &fz);
    max_fz_err = std::max(max_fz_err, std::abs(fz - weight) / weight);
    max_zmp_err = std::max(max_zmp_err, (zmp - MidFeet(*b)).norm());
    mean_fz += fz;
    ++n;
  }
  mean_fz /= n;
  ASSERT_TRUE(b->Truth(&t));
  const double drift = (E(t.base.position) - E(t0.base.position)).norm();
  std::printf("standing 60 s: base drift %.3f mm, ankle Fz sum error max %.3f %% (mean %.2f N vs "
              "weight %.2f N), ZMP error max %.2f mm, rejects %llu\n",
              drift * 1e3, max_fz_err * 100.0, mean_fz, weight, max_zmp_err * 1e3,
              static_cast<unsigned long long>(s.command_rejects));
  EXPECT_FALSE(t.fell);
  EXPECT_LT(drift, 0.005);
  EXPECT_LT(max_fz_err, 0.02);
  EXPECT_LT(max_zmp_err, 0.01);
  EXPECT_EQ(s.command_rejects, 0u);
  // The IMU sees gravity as +z specific force and no rotation.
  EXPECT_NEAR(s.imu_accel.z, o.gravity, 0.2);
  EXPECT_NEAR(std::abs(s.imu_orientation.w), 1.0, 1e-4);
  EXPECT_NEAR(E(s.imu_gyro).norm(), 0.0, 0.01);
}

// Fall detection: bending at the chest is not a fall, tipping over is. The chest is pitched to
// 50 deg (within its 60 deg limit, past the 45 deg the detector once used for the chest), then
// the ankles are driven to 0.6 rad (within their limit) in 0.5 s, so the robot topples.
TEST(SimBulletStanding, ChestBentIsNotAFallTippingOverIs) {
  BulletOptions o;
  o.box.enabled = false;
  auto b = testing::Start(o);
  const int tp = JointIndex("tp"), rap = JointIndex("rap"), lap = JointIndex("lap");
  ASSERT_GE(tp, 0);
  JointTargets cmd;
  cmd.q = HalfSittingPosture();
  const double bend = 50.0 * M_PI / 180.0;
  RobotSample s;
  TruthSample t;
  const int ramp = static_cast<int>(2.0 / kControlPeriod);
  for (int k = 0; k < 2 * ramp; ++k) {
    cmd.q[tp] = bend * std::min(1.0, static_cast<double>(k) / ramp);
    ASSERT_TRUE(b->Write(cmd));
    ASSERT_TRUE(b->Advance());
    ASSERT_TRUE(b->Read(&s));
    ASSERT_TRUE(b->Truth(&t));
    ASSERT_FALSE(t.fell) << "bending the chest counted as a fall at t = " << k * kControlPeriod;
  }
  EXPECT_NEAR(s.q[tp], bend, 0.05);
  bool fell = false;
  const double ankle0 = cmd.q[rap];
  for (int k = 0; k < ramp && !fell; ++k) {
    const double w = std::min(1.0, static_cast<double>(k) / 100.0);
    cmd.q[rap] = cmd.q[lap] = ankle0 + (0.6 - ankle0) * w;
    ASSERT_TRUE(b->Write(cmd));
    ASSERT_TRUE(b->Advance());
    ASSERT_TRUE(b->Truth(&t));
    fell = t.fell;
  }
  EXPECT_TRUE(fell) << "the robot was driven over its toes and no fall was reported";
}

}  // namespace
}  // namespace sim
}  // namespace pivot
