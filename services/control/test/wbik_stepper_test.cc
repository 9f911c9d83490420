// Whole-body IK tracking and resolved-momentum stepping, in a kinematic simulation (the IK
// output integrated as the robot's motion).
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "pivot/control/momentum_stepper.h"
#include "pivot/control/pivot_controller.h"
#include "pivot/control/pose_interpolation.h"
#include "pivot/control/support_polygon.h"
#include "pivot/control/whole_body_ik.h"
#include "pivot/pivot_geometry/pivot_motion.h"
#include "test_common.h"

namespace pivot::control {
namespace {

using robot_model::Model;
using robot_model::StandingConfiguration;

// Hand targets the fraction u of the way from (r0, l0) to (r1, l1): positions straight, orientations
// by slerp.
void BlendHands(const Eigen::Isometry3d& r0, const Eigen::Isometry3d& l0, const Eigen::Isometry3d& r1,
                const Eigen::Isometry3d& l1, double u, WholeBodyTargets* t) {
  t->right_hand = InterpolatePose(r0, r1, u);
  t->left_hand = InterpolatePose(l0, l1, u);
}

TEST(WholeBodyIk, TracksAMovingGraspTargetWithFeetFixed) {
  const auto& m = testing::TheModel();
  WholeBodyIk ik(m, WholeBodyIkOptions());
  ik.Reset(StandingConfiguration(m, Model::HalfSitting()));
  WholeBodyTargets t = testing::GraspTargets(ik, 0.38);
  const Eigen::Isometry3d rf = t.right_foot, lf = t.left_foot;
  const Eigen::Isometry3d r0 = ik.FramePose(ik.right_hand_frame());
  const Eigen::Isometry3d l0 = ik.FramePose(ik.left_hand_frame());
  const Eigen::Isometry3d r1 = t.right_hand, l1 = t.left_hand;
  WholeBodyIkSummary s;
  double max_foot = 0.0;
  // 2 s min-jerk from the hanging arms to the grasp, then 1 s hold; then the box (hands) turns
  // 15 deg about a vertical through the near-right vertex in 3 s, like Table 2 step 2.
  for (int i = 0; i < 600; ++i) {
    const double u = pivot_geometry::MinJerk(i * 0.005 / 2.0);
    BlendHands(r0, l0, r1, l1, u, &t);
    s = ik.Step(t);
    ASSERT_TRUE(s.ok);
    max_foot = std::max(max_foot, s.foot_position_error);
  }
  EXPECT_LT(s.right_hand_position_error, 1e-3);
  EXPECT_LT(s.left_hand_position_error, 1e-3);
  EXPECT_LT(s.right_hand_normal_error, 0.02);
  EXPECT_LT(s.left_hand_normal_error, 0.02);
  EXPECT_LT(s.com_error, 1e-3);
  double max_track = 0.0;
  const Eigen::Vector3d pivot(0.28, -0.175, 0.0);
  for (int i = 0; i <= 600; ++i) {
    const double a = -15.0 * M_PI / 180.0 * pivot_geometry::MinJerk(i * 0.005 / 3.0);
    const Eigen::AngleAxisd rz(a, Eigen::Vector3d::UnitZ());
    t.right_hand.translation() = pivot + rz * (r1.translation() - pivot);
    t.left_hand.translation() = pivot + rz * (l1.translation() - pivot);
    t.right_hand.linear() = rz * r1.linear();
    t.left_hand.linear() = rz * l1.linear();
    s = ik.Step(t);
    ASSERT_TRUE(s.ok);
    max_track = std::max({max_track, s.right_hand_position_error, s.left_hand_position_error});
    max_foot = std::max(max_foot, s.foot_position_error);
  }
  std::printf("hand tracking error while turning: max %.2f mm; feet max %.2e m\n", 1e3 * max_track,
              max_foot);
  EXPECT_LT(max_track, 3e-3);
  EXPECT_LT(max_foot, 1e-4);
  // Feet did not move, chest upright, joints within limits.
  EXPECT_LT((ik.FramePose(ik.right_foot_frame()).translation() - rf.translation()).norm(), 1e-4);
  EXPECT_LT((ik.FramePose(ik.left_foot_frame()).translation() - lf.translation()).norm(), 1e-4);
  // Chest lean below 0.55 rad. Reaching a box 0.38 m ahead with the hands holding the faces'
  // full orientation (the box is clamped between flat pads, so their orientation is the box's)
  // and the waist height held (no deep crouch) leans the chest ~28 deg here; the bound catches
  // a folding posture, not the lean the reach needs.
  EXPECT_GT(ik.FramePose(ik.chest_frame()).linear()(2, 2), std::cos(0.55));
  for (int j = 0; j < robot_model::kNumJoints; ++j) {
    EXPECT_GE(ik.q()[7 + j], m.lower_limits()[j]);
    EXPECT_LE(ik.q()[7 + j], m.upper_limits()[j]);
  }
}

// Holding the box while the CoM shifts onto one sole (a step's weight shift): the weak waist
// orientation weight lets the torso roll for the arms' sake; the controller's stepping scale
// (ControllerOptions::step_waist_orientation_scale) keeps it nearer upright.
double MaxWaistTiltDuringAShift(double waist_orientation_scale) {
  const auto& m = testing::TheModel();
  WholeBodyIk ik(m, WholeBodyIkOptions());
  ik.Reset(StandingConfiguration(m, Model::HalfSitting()));
  WholeBodyTargets t = testing::GraspTargets(ik, 0.38);
  const Eigen::Isometry3d r0 = ik.FramePose(ik.right_hand_frame());
  const Eigen::Isometry3d l0 = ik.FramePose(ik.left_hand_frame());
  const Eigen::Isometry3d r1 = t.right_hand, l1 = t.left_hand;
  for (int i = 0; i < 500; ++i) {
    const double u = pivot_geometry::MinJerk(i * 0.005 / 2.0);
    BlendHands(r0, l0, r1, l1, u, &t);
    EXPECT_TRUE(ik.Step(t).ok);
  }
  t.waist_orientation_scale = waist_orientation_scale;
  const Eigen::Vector2d c0 = t.com_reference;
  double max_tilt = 0.0;
  for (int i = 0; i < 400; ++i) {
    t.com_reference = c0 + Eigen::Vector2d(0.0, 0.07) * pivot_geometry::MinJerk(i * 0.005 / 1.6);
    EXPECT_TRUE(ik.Step(t).ok);
    const double up = ik.FramePose(ik.waist_frame()).linear()(2, 2);
    max_tilt = std::max(max_tilt, std::acos(std::min(1.0, up)));
  }
  return max_tilt;
}

TEST(WholeBodyIk, AFirmerWaistOrientationKeepsTheTorsoUprightWhileTheCoMShifts) {
  const double loose = MaxWaistTiltDuringAShift(1.0);
  const double scale = ControllerOptions().step_waist_orientation_scale;
  const double firm = MaxWaistTiltDuringAShift(scale);
  std::printf("waist tilt during a 7 cm CoM shift, hands on the box: scale 1 %.2f deg, %.0f %.2f deg\n",
              loose * 180.0 / M_PI, scale, firm * 180.0 / M_PI);
  EXPECT_LT(firm, 0.7 * loose);
}

TEST(WholeBodyIk, RejectsNonFiniteTargetsAndBadOptions) {
  const auto& m = testing::TheModel();
  WholeBodyIk ik(m, WholeBodyIkOptions());
  WholeBodyTargets t = testing::GraspTargets(ik, 0.38);
  const auto q0 = ik.q();
  t.right_hand.translation().x() = std::nan("");
  EXPECT_FALSE(ik.Step(t).ok);
  EXPECT_EQ(ik.q(), q0);
  WholeBodyTargets u = testing::GraspTargets(ik, 0.38);
  u.waist_orientation_scale = -1.0;
  EXPECT_FALSE(ik.Step(u).ok);
  EXPECT_EQ(ik.q(), q0);
  WholeBodyIkOptions o;
  o.momentum_gain = 1000.0;  // k dt > 1
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("momentum_gain"), std::string::npos);
  EXPECT_THROW(WholeBodyIk(m, o), std::invalid_argument);
}

// One full step pair with the hands on the (fixed) box: the paper's Fig. 12.
TEST(MomentumStepper, StepPairKeepsCoMInsideSupportAndHandsOnTheBox) {
  const auto& m = testing::TheModel();
  WholeBodyIk ik(m, WholeBodyIkOptions());
  ik.Reset(StandingConfiguration(m, Model::HalfSitting()));
  WholeBodyTargets t = testing::GraspTargets(ik, 0.38);
  for (int i = 0; i < 800; ++i) ASSERT_TRUE(ik.Step(t).ok);  // settle into the grasp
  const Eigen::Vector3d hr0 = t.right_hand.translation(), hl0 = t.left_hand.translation();
  const Eigen::Vector3d rf0 = ik.FramePose(ik.right_foot_frame()).translation();
  const Eigen::Vector3d lf0 = ik.FramePose(ik.left_foot_frame()).translation();

  MomentumStepper stepper;
  const char* why = "";
  ASSERT_TRUE(stepper.Start(t.right_foot, t.left_foot, 0.05, 0.0, 0.0, &why)) << why;
  double min_com_margin = 1.0, min_zmp_margin = 1.0, max_hand = 0.0, min_swing_z = 1.0;
  double max_swing_z = 0.0;
  std::vector<Eigen::Vector3d> com;
  std::vector<StepPhase> phases;
  int ticks = 0;
  bool left_lifted_first = false, saw_right_swing = false;
  while (stepper.active() && ticks < 4000) {
    const StepperTargets& st = stepper.Update(ik.com());
    t.right_foot = st.right_foot;
    t.left_foot = st.left_foot;
    t.com_reference = st.com_reference;
    t.heading = st.heading;
    const WholeBodyIkSummary s = ik.Step(t);
    ASSERT_TRUE(s.ok);
    ++ticks;
    if (!st.left_support && !saw_right_swing) left_lifted_first = true;
    if (!st.right_support) saw_right_swing = true;
    // Support polygon of the feet on the floor this tick (the IK's actual feet).
    SupportPolygon sp;
    sp.Clear();
    if (st.right_support) sp.AddFoot(ik.FramePose(ik.right_foot_frame()), 0.2172, 0.138);
    if (st.left_support) sp.AddFoot(ik.FramePose(ik.left_foot_frame()), 0.2172, 0.138);
    sp.Build();
    min_com_margin = std::min(min_com_margin, sp.Margin(ik.com().head<2>()));
    com.push_back(ik.com());
    if (com.size() >= 3) {
      // Cart-table ZMP of the previous tick, from the CoM's second difference.
      const size_t k = com.size() - 2;
      const Eigen::Vector3d acc = (com[k + 1] - 2.0 * com[k] + com[k - 1]) / (0.005 * 0.005);
      const Eigen::Vector2d zmp = com[k].head<2>() - com[k].z() / 9.81 * acc.head<2>();
      min_zmp_margin = std::min(min_zmp_margin, sp.Margin(zmp));
    }
    max_hand = std::max({max_hand, (ik.FramePose(ik.right_hand_frame()).translation() - hr0).norm(),
                         (ik.FramePose(ik.left_hand_frame()).translation() - hl0).norm()});
    for (bool sup_r : {true, false}) {
      const bool swinging = sup_r ? !st.right_support : !st.left_support;
      if (!swinging) continue;
      const double z = ik.FramePose(sup_r ? ik.right_foot_frame() : ik.left_foot_frame()).translation().z();
      min_swing_z = std::min(min_swing_z, z);
      max_swing_z = std::max(max_swing_z, z);
    }
  }
  ASSERT_EQ(stepper.phase(), StepPhase::kDone) << StepPhaseName(stepper.phase());
  // Let the final CoM shift settle.
  std::printf("step pair: %.2f s, min CoM margin %.1f mm, min ZMP margin %.1f mm, hands %.2f mm, "
              "swing z [%.4f, %.4f] m\n", ticks * 0.005, 1e3 * min_com_margin, 1e3 * min_zmp_margin,
              1e3 * max_hand, min_swing_z, max_swing_z);
  EXPECT_TRUE(left_lifted_first);
  EXPECT_TRUE(saw_right_swing);
  EXPECT_GT(min_com_margin, 0.01);  // CoM inside the support polygon with >= 1 cm margin
  EXPECT_GT(min_zmp_margin, 0.0);   // and the cart-table ZMP never leaves it
  EXPECT_LT(max_hand, 5e-3);        // hands held on the box
  EXPECT_GT(max_swing_z, 0.02);     // the swing foot lifts 2-3 cm
  EXPECT_LT(max_swing_z, 0.03);
  EXPECT_GE(min_swing_z, -1e-4);
  const Eigen::Vector3d rf1 = ik.FramePose(ik.right_foot_frame()).translation();
  const Eigen::Vector3d lf1 = ik.FramePose(ik.left_foot_frame()).translation();
  EXPECT_NEAR(rf1.x() - rf0.x(), 0.05, 5e-4);
  EXPECT_NEAR(lf1.x() - lf0.x(), 0.05, 5e-4);
  EXPECT_NEAR(rf1.y() - rf0.y(), 0.0, 5e-4);
  EXPECT_NEAR(lf1.z(), 0.0, 1e-4);
  EXPECT_GT(ik.FramePose(ik.left_foot_frame()).linear()(2, 2), 1.0 - 1e-6);  // flat
}

TEST(MomentumStepper, RefusesBadStepsAndWaitsForTheCoM) {
  MomentumStepper stepper;
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity(), l = Eigen::Isometry3d::Identity();
  r.translation() = Eigen::Vector3d(0, -0.06, 0);
  l.translation() = Eigen::Vector3d(0, 0.06, 0);
  const char* why = "";
  EXPECT_FALSE(stepper.Start(r, l, 0.5, 0.0, 0.0, &why));
  EXPECT_NE(std::string(why).find("max_step_length"), std::string::npos);
  EXPECT_FALSE(stepper.Start(r, l, std::nan(""), 0.0, 0.0, &why));
  EXPECT_FALSE(stepper.active());
  // A CoM that never follows the reference: the stepper must not lift the foot, then fail.
  ASSERT_TRUE(stepper.Start(r, l, 0.05, 0.0, 0.0, &why));
  const Eigen::Vector3d stuck(0.0, 0.0, 0.7);
  int ticks = 0;
  while (stepper.active() && ticks < 2000) {
    const StepperTargets& st = stepper.Update(stuck);
    EXPECT_TRUE(st.left_support && st.right_support);
    ++ticks;
  }
  EXPECT_EQ(stepper.phase(), StepPhase::kFailed);
  StepperOptions o;
  o.liftoff_margin = 0.1;
  EXPECT_FALSE(o.IsValid(nullptr));
}

}  // namespace
}  // namespace pivot::control
