// Static balancing point eqs. (5)-(6), support polygon, and the waist-shift loop.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "pivot/control/static_balance.h"
#include "pivot/control/support_polygon.h"
#include "pivot/control/whole_body_ik.h"
#include "test_common.h"

namespace pivot::control {
namespace {

// p_s by a direct moment balance: forces on the robot (gravity at the CoM, -f_i at p_i) and the
// floor reaction R at p = (x, y, 0) must have zero horizontal moment about the origin.
Eigen::Vector2d DirectMoment(const Eigen::Vector3d& com, double mass, const HandForce* h, int n,
                             double g) {
  Eigen::Vector3d F = Eigen::Vector3d(0, 0, -mass * g);
  Eigen::Vector3d tau = com.cross(F);
  for (int i = 0; i < n; ++i) {
    F += -h[i].force;
    tau += h[i].position.cross(-h[i].force);
  }
  const Eigen::Vector3d R = -F;
  // tau + p x R = 0 (x, y components): y R_z = -tau_x, -x R_z = -tau_y.
  return Eigen::Vector2d(tau.y() / R.z(), -tau.x() / R.z());
}

TEST(StaticBalance, MatchesADirectMomentComputation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d com(0.05 * u(rng), 0.05 * u(rng), 0.7 + 0.1 * u(rng));
    HandForce h[2];
    for (auto& hand : h) {
      hand.position = Eigen::Vector3d(0.4 + 0.1 * u(rng), 0.2 * u(rng), 0.6 + 0.1 * u(rng));
      hand.force = Eigen::Vector3d(40 * u(rng), 40 * u(rng), 30 * u(rng));
    }
    const StaticBalanceResult r = ComputeStaticBalancePoint(com, 58.0, h, 2, 9.81);
    ASSERT_TRUE(r.valid);
    const Eigen::Vector2d d = DirectMoment(com, 58.0, h, 2, 9.81);
    EXPECT_NEAR(r.p_s.x(), d.x(), 1e-12);
    EXPECT_NEAR(r.p_s.y(), d.y(), 1e-12);
    EXPECT_NEAR(r.normal_load, 58.0 * 9.81 + h[0].force.z() + h[1].force.z(), 1e-9);
  }
}

TEST(StaticBalance, SignsArePhysical) {
  const Eigen::Vector3d com(0, 0, 0.7);
  HandForce h[1];
  h[0].position = Eigen::Vector3d(0.4, 0, 0.6);
  // No force: p_s under the CoM.
  EXPECT_NEAR(ComputeStaticBalancePoint(com, 58, h, 1).p_s.norm(), 0.0, 1e-15);
  // Pushing the box forward: the reaction pushes the robot back at 0.6 m, p_s moves back.
  h[0].force = Eigen::Vector3d(20, 0, 0);
  EXPECT_LT(ComputeStaticBalancePoint(com, 58, h, 1).p_s.x(), -0.01);
  // Lifting part of the box weight in front: p_s moves forward, towards the box.
  h[0].force = Eigen::Vector3d(0, 0, 15);
  EXPECT_GT(ComputeStaticBalancePoint(com, 58, h, 1).p_s.x(), 0.005);
  // Pressing down on the box: p_s moves back.
  h[0].force = Eigen::Vector3d(0, 0, -15);
  EXPECT_LT(ComputeStaticBalancePoint(com, 58, h, 1).p_s.x(), -0.005);
  // An equal and opposite squeeze at equal heights does not move p_s.
  HandForce sq[2];
  sq[0].position = Eigen::Vector3d(0.4, -0.175, 0.62);
  sq[0].force = Eigen::Vector3d(0, 25, 0);
  sq[1].position = Eigen::Vector3d(0.4, 0.175, 0.62);
  sq[1].force = Eigen::Vector3d(0, -25, 0);
  EXPECT_NEAR(ComputeStaticBalancePoint(com, 58, sq, 2).p_s.norm(), 0.0, 1e-15);
  // Invalid input.
  h[0].force.x() = std::nan("");
  EXPECT_FALSE(ComputeStaticBalancePoint(com, 58, h, 1).valid);
  EXPECT_FALSE(ComputeStaticBalancePoint(com, 0.0, h, 0).valid);
}

TEST(SupportPolygon, TwoFeetHullMarginAndCentroid) {
  SupportPolygon p;
  p.Clear();
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity(), l = Eigen::Isometry3d::Identity();
  r.translation() = Eigen::Vector3d(0, -0.06, 0);
  l.translation() = Eigen::Vector3d(0.05, 0.06, 0);
  p.AddFoot(r, 0.2, 0.1);
  p.AddFoot(l, 0.2, 0.1);
  p.Build();
  EXPECT_EQ(p.size(), 6);
  EXPECT_NEAR(p.Margin(Eigen::Vector2d(0.025, 0.0)), 0.1 - 0.025 * 0 - 0.0, 0.1);
  EXPECT_GT(p.Margin(Eigen::Vector2d(0.025, 0.0)), 0.05);
  EXPECT_NEAR(p.Margin(Eigen::Vector2d(-0.1, -0.06)), 0.0, 1e-12);  // on the back edge corner
  EXPECT_LT(p.Margin(Eigen::Vector2d(0.2, 0.0)), 0.0);
  EXPECT_NEAR(p.Margin(Eigen::Vector2d(0.0, -0.13)), -0.02, 1e-12);
  const Eigen::Vector2d c = p.Centroid();
  EXPECT_NEAR(c.x(), 0.025, 1e-3);
  EXPECT_NEAR(c.y(), 0.0, 1e-3);
  SupportPolygon one;
  one.Clear();
  one.AddFoot(r, 0.2, 0.1);
  one.Build();
  EXPECT_NEAR(one.Margin(r.translation().head<2>()), 0.05, 1e-12);
  EXPECT_NEAR((one.Centroid() - r.translation().head<2>()).norm(), 0.0, 1e-12);
}

TEST(WaistShift, LoopConvergesWithConstantForces) {
  // Plant: CoM = c0 + offset, hands pulled down by 15 N each 0.45 m in front.
  WaistShiftController ctl;
  HandForce h[2];
  h[0].position = Eigen::Vector3d(0.45, -0.175, 0.62);
  h[1].position = Eigen::Vector3d(0.45, 0.175, 0.62);
  h[0].force = h[1].force = Eigen::Vector3d(0, 5, 15);
  h[1].force.y() = -5;
  const Eigen::Vector3d c0(0.0, 0.0, 0.7);
  double err = 1.0;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d com = c0 + Eigen::Vector3d(ctl.offset().x(), ctl.offset().y(), 0);
    const StaticBalanceResult r = ComputeStaticBalancePoint(com, 58.0, h, 2);
    err = r.p_s.norm();
    ctl.Update(r.p_s, Eigen::Vector2d::Zero());
  }
  EXPECT_LT(err, 1e-5);
  // The CoM has to move back by sum(x f_z) / (M g) = 0.45 * 30 / 569 = 0.0237 m.
  EXPECT_NEAR(ctl.offset().x(), -0.45 * 30.0 / (58.0 * 9.81), 1e-4);
  BalanceOptions bad;
  bad.gain = 1000;
  EXPECT_FALSE(bad.IsValid(nullptr));
}

TEST(WaistShift, PaperBoxWithWholeBodyIkShiftsTheWaistAboutFifteenMillimetres) {
  // The robot holds the paper's box (3 kg, 25 N squeeze) in the grasp posture; the whole box
  // weight is carried by the hands, as when it pivots on a vertex under its CoM line's near side.
  const auto& m = testing::TheModel();
  WholeBodyIk ik(m, WholeBodyIkOptions());
  ik.Reset(robot_model::StandingConfiguration(m, robot_model::Model::HalfSitting()));
  WholeBodyTargets t = testing::GraspTargets(ik, 0.40);
  const Eigen::Vector2d centre = t.com_reference;
  // First the grasp posture without forces (CoM over the support centre), then the forces: the
  // paper's waist shift is the motion caused by the forces (Fig. 11).
  for (int i = 0; i < 600; ++i) ASSERT_TRUE(ik.Step(t).ok);
  const Eigen::Vector3d waist0 = ik.FramePose(ik.waist_frame()).translation();
  WaistShiftController ctl;
  StaticBalanceResult r;
  for (int i = 0; i < 1600; ++i) {  // 8 s
    const Eigen::Vector3d pr = ik.FramePose(ik.right_hand_frame()).translation();
    const Eigen::Vector3d pl = ik.FramePose(ik.left_hand_frame()).translation();
    HandForce h[2];
    h[0].position = pr;
    h[0].force = Eigen::Vector3d(0, 25, 0.5 * 3.0 * 9.81);
    h[1].position = pl;
    h[1].force = Eigen::Vector3d(0, -25, 0.5 * 3.0 * 9.81);
    r = ComputeStaticBalancePoint(ik.com(), m.total_mass(), h, 2);
    ASSERT_TRUE(r.valid);
    ctl.Update(r.p_s, centre);
    t.com_reference = centre + ctl.offset();
    const WholeBodyIkSummary s = ik.Step(t);
    ASSERT_TRUE(s.ok);
  }
  EXPECT_LT((r.p_s - centre).norm(), 1e-3);
  const Eigen::Vector3d shift = ik.FramePose(ik.waist_frame()).translation() - waist0;
  std::printf("paper box: CoM offset %.4f m, waist shift x %.4f m (paper ~0.015 m)\n",
              ctl.offset().x(), shift.x());
  // "In the order of" the paper's 0.015 m: between 5 mm and 5 cm, backwards (the waist height
  // is held firmly, so the reach comes partly from leaning, which moves the waist back too).
  EXPECT_LT(shift.x(), -0.005);
  EXPECT_GT(shift.x(), -0.05);
}

}  // namespace
}  // namespace pivot::control
