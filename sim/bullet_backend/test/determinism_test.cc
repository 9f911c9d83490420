// Same seed + same inputs -> bit-identical output; bad options are refused with a message.
#include <cstring>
#include <vector>

#include "sim_test_util.h"

namespace pivot {
namespace sim {
namespace {

// Runs 1.5 s of a waving-arm motion and returns every sample and truth, raw.
std::vector<unsigned char> RunStream(std::uint64_t seed) {
  BulletOptions o;
  o.noise.seed = seed;
  auto b = testing::Start(o);
  std::vector<unsigned char> out;
  const auto hs = HalfSittingPosture();
  JointTargets t;
  RobotSample s;
  TruthSample tr;
  for (int k = 0; k < 300; ++k) {
    t.q = hs;
    const double a = 0.3 * std::sin(2.0 * M_PI * 0.5 * k * kControlPeriod);
    t.q[JointIndex("rsp")] += a;
    t.q[JointIndex("lsp")] -= a;
    t.q[JointIndex("re")] += 0.5 * a;
    EXPECT_TRUE(b->Write(t));
    EXPECT_TRUE(b->Advance());
    EXPECT_TRUE(b->Read(&s));
    EXPECT_TRUE(b->Truth(&tr));
    // Field-wise copy (structs may have padding, which is not part of the stream).
    auto put = [&out](const void* p, size_t n) {
      const auto* c = static_cast<const unsigned char*>(p);
      out.insert(out.end(), c, c + n);
    };
    put(&s.step, sizeof s.step);
    put(&s.stamp, sizeof s.stamp);
    put(s.q.data(), sizeof(double) * kNumJoints);
    put(s.dq.data(), sizeof(double) * kNumJoints);
    put(s.tau.data(), sizeof(double) * kNumJoints);
    for (const Wrench& w : s.ft) {
      put(&w.force, sizeof w.force);
      put(&w.torque, sizeof w.torque);
    }
    put(&s.imu_orientation, sizeof s.imu_orientation);
    put(&s.imu_gyro, sizeof s.imu_gyro);
    put(&s.imu_accel, sizeof s.imu_accel);
    put(&tr.base, sizeof tr.base);
    put(&tr.box, sizeof tr.box);
    put(&tr.com, sizeof tr.com);
  }
  return out;
}

TEST(SimBulletDeterminism, SameSeedSameInputsBitIdentical) {
  const auto a = RunStream(7);
  const auto b = RunStream(7);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size()));
  const auto c = RunStream(8);
  ASSERT_EQ(a.size(), c.size());
  EXPECT_NE(0, std::memcmp(a.data(), c.data(), a.size()));  // the noise does depend on the seed
}

void ExpectRefused(const BulletOptions& o, const std::string& needle) {
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find(needle), std::string::npos) << why;
  BulletBackend b(o);
  std::string err;
  EXPECT_FALSE(b.Configure(&err));
  EXPECT_NE(err.find(needle), std::string::npos) << err;
  EXPECT_EQ(b.state(), RobotBackend::State::kUnconfigured);
  RobotSample s;
  EXPECT_FALSE(b.Read(&s));
}

TEST(SimBulletOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(BulletOptions().IsValid(&why)) << why;
}

TEST(SimBulletOptions, BadOptionsRefusedWithMessage) {
  BulletOptions o;
  o.physics_dt = 0.0015;  // does not divide 5 ms
  ExpectRefused(o, "physics_dt");
  o = BulletOptions();
  o.box.mass = -1.0;
  ExpectRefused(o, "box.mass");
  o = BulletOptions();
  o.box.size[2] = 0.0;
  ExpectRefused(o, "box.size[2]");
  o = BulletOptions();
  o.box.com_offset[0] = 0.2;  // outside a 0.2 m deep box
  ExpectRefused(o, "box.com_offset[0]");
  o = BulletOptions();
  o.noise.force_std = std::nan("");
  ExpectRefused(o, "noise.force_std");
  o = BulletOptions();
  o.pad_stiffness = 0.0;
  ExpectRefused(o, "pad_stiffness");
  o = BulletOptions();
  o.solver_iterations = 0;
  ExpectRefused(o, "solver_iterations");
  o = BulletOptions();
  o.initial_q[3] = INFINITY;
  ExpectRefused(o, "initial_q[3]");
}

TEST(SimBulletOptions, MissingOrBadUrdfRefused) {
  BulletOptions o;
  o.urdf_path = "/nonexistent/hrp2.urdf";
  BulletBackend b(o);
  std::string err;
  EXPECT_FALSE(b.Configure(&err));
  EXPECT_NE(err.find("/nonexistent/hrp2.urdf"), std::string::npos) << err;
  // An initial posture outside the joint limits is refused by the command guard.
  BulletOptions o2;
  o2.initial_q[JointIndex("rk")] = -1.0;  // knee limit is -2 deg
  BulletBackend b2(o2);
  EXPECT_FALSE(b2.Configure(&err));
  EXPECT_NE(err.find("joint 3"), std::string::npos) << err;
}

TEST(SimBulletGuard, UnsafeCommandsRefusedAndPostureHeld) {
  auto b = testing::Start(BulletOptions());
  JointTargets t;
  t.q = HalfSittingPosture();
  ASSERT_TRUE(b->Write(t));
  JointTargets bad = t;
  bad.q[JointIndex("re")] += 0.5;  // 100 rad/s
  EXPECT_FALSE(b->Write(bad));
  bad = t;
  bad.q[JointIndex("rk")] = NAN;
  EXPECT_FALSE(b->Write(bad));
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(b->Advance());
  RobotSample s;
  ASSERT_TRUE(b->Read(&s));
  EXPECT_EQ(s.command_rejects, 2u);
  EXPECT_NEAR(s.q[JointIndex("re")], t.q[JointIndex("re")], 2e-3);
  b->SetHold(true);
  EXPECT_FALSE(b->Write(t));
  ASSERT_TRUE(b->Advance());
  ASSERT_TRUE(b->Read(&s));
  EXPECT_TRUE(s.holding);
  EXPECT_EQ(s.command_rejects, 3u);
}

}  // namespace
}  // namespace sim
}  // namespace pivot
