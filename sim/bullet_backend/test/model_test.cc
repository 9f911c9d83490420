// Bullet frame poses vs. pivot_robot_model FK, and the arms moved to the paper's grasp posture.
#include <cstdio>
#include <random>

#include "sim_test_util.h"

namespace pivot {
namespace sim {
namespace {

using testing::E;

#ifdef PIVOT_HAVE_ROBOT_MODEL
// Compares every URDF frame of the simulation state with the model's FK of the same
// configuration (base pose and joint angles read from the simulator state).
void CompareFrames(const BulletBackend& b, const std::array<double, kNumJoints>& joints,
                   const Pose& base, double* max_pos, double* max_rot) {
  const robot_model::Model& m = testing::RobotModel();
  robot_model::Data d(m);
  robot_model::ConfigVector q;
  q.head<3>() = E(base.position);
  q[3] = base.orientation.w;
  q[4] = base.orientation.x;
  q[5] = base.orientation.y;
  q[6] = base.orientation.z;
  for (int j = 0; j < kNumJoints; ++j) q[7 + j] = joints[j];
  robot_model::ForwardKinematics(m, q, &d);
  *max_pos = 0.0;
  *max_rot = 0.0;
  int compared = 0;
  for (const robot_model::Frame& f : m.frames()) {
    const int i = b.FrameIndex(f.name);
    ASSERT_GE(i, 0) << f.name;
    const Eigen::Isometry3d xs = E(b.FramePose(i));
    const Eigen::Isometry3d& xm = robot_model::FramePose(m, d, m.FrameIndex(f.name));
    *max_pos = std::max(*max_pos, (xs.translation() - xm.translation()).norm());
    *max_rot = std::max(*max_rot, Eigen::AngleAxisd(xs.linear().transpose() * xm.linear()).angle());
    ++compared;
  }
  EXPECT_GE(compared, 39);
}

TEST(SimBulletModel, FramePosesMatchRobotModelFk) {
  std::mt19937_64 rng(3);
  const robot_model::Model& m = testing::RobotModel();
  for (int trial = 0; trial < 3; ++trial) {
    BulletOptions o;
    o.noise = NoiseOptions();
    o.noise.encoder_std = 0.0;
    if (trial > 0) {  // random postures inside the limits (the robot may then fall: fine)
      for (int j = 0; j < kNumJoints; ++j) {
        std::uniform_real_distribution<double> u(m.limits(j).lower, m.limits(j).upper);
        o.initial_q[j] = u(rng);
      }
    }
    auto b = testing::Start(o);
    // At configure and after 0.25 s of dynamics (then the pose comes from Bullet's integrated
    // state, read back through the sensors: exact encoders, truth base pose).
    for (int phase = 0; phase < 2; ++phase) {
      if (phase == 1) testing::Hold(b.get(), o.initial_q, 50);
      RobotSample s;
      TruthSample t;
      ASSERT_TRUE(b->Read(&s));
      ASSERT_TRUE(b->Truth(&t));
      double dp = 0.0, dr = 0.0;
      CompareFrames(*b, s.q, t.base, &dp, &dr);
      std::printf("trial %d phase %d: max frame position error %.2e m, rotation %.2e rad\n", trial,
                  phase, dp, dr);
      EXPECT_LT(dp, 1e-6);
      EXPECT_LT(dr, 1e-6);
    }
  }
}

class SimBulletGrasp : public ::testing::TestWithParam<BulletOptions::ServoMode> {};

TEST_P(SimBulletGrasp, ArmsToGraspPostureWithoutFalling) {
  BulletOptions o;
  o.box.enabled = false;
  o.servo_mode = GetParam();
  // kHybrid's explicit PD arms sag under gravity (documented); the motors hold ~0.2 mm.
  const double tol = GetParam() == BulletOptions::ServoMode::kMotor ? 0.002 : 0.02;
  auto b = testing::Start(o);
  const auto hs = HalfSittingPosture();
  const auto grasp = testing::GraspPosture(0.38, 0.175, 0.62);
  testing::Move(b.get(), hs, grasp, static_cast<int>(2.0 / kControlPeriod));
  testing::Hold(b.get(), grasp, static_cast<int>(2.0 / kControlPeriod));
  TruthSample t;
  ASSERT_TRUE(b->Truth(&t));
  EXPECT_FALSE(t.fell);
  const Eigen::Vector3d r = E(b->FramePose(b->FrameIndex("r_hand_contact")).position);
  const Eigen::Vector3d l = E(b->FramePose(b->FrameIndex("l_hand_contact")).position);
  std::printf("grasp posture: right pad (%.4f %.4f %.4f), left pad (%.4f %.4f %.4f), waist z %.4f\n",
              r.x(), r.y(), r.z(), l.x(), l.y(), l.z(), t.base.position.z);
  EXPECT_NEAR(r.z(), 0.62, tol);
  EXPECT_NEAR(l.z(), 0.62, tol);
  EXPECT_NEAR(l.y() - r.y(), 0.35, tol);
  EXPECT_NEAR(r.x(), 0.38, tol);
  EXPECT_NEAR(l.x(), 0.38, tol);
  EXPECT_NEAR(t.base.position.z, 0.6487, 0.005);
  RobotSample s;
  ASSERT_TRUE(b->Read(&s));
  double vmax = 0.0;  // settled: no servo ringing
  for (double v : s.dq) vmax = std::max(vmax, std::abs(v));
  EXPECT_LT(vmax, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Servos, SimBulletGrasp,
                         ::testing::Values(BulletOptions::ServoMode::kMotor,
                                           BulletOptions::ServoMode::kHybrid));
#else
TEST(SimBulletModel, NeedsRobotModel) { GTEST_SKIP() << "pivot_robot_model not in the build"; }
#endif

}  // namespace
}  // namespace sim
}  // namespace pivot
