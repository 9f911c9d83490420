// Damped-least-squares IK: the paper's grasp posture, floating-base solves, limits and locks.
#include <cstdio>

#include <gtest/gtest.h>

#include "grasp.h"
#include "pivot/robot_model/ik.h"
#include "test_util.h"

namespace pivot::robot_model {
namespace {

using testing::ArmsOnlyOptions;
using testing::GraspTargets;

const Model& TheModel() {
  static const Model model = LoadModel(DefaultUrdfPath());
  return model;
}

void ExpectWithinLimits(const Model& m, const ConfigVector& q) {
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_GE(q[7 + j], m.lower_limits()[j]) << m.joint_name(j);
    EXPECT_LE(q[7 + j], m.upper_limits()[j]) << m.joint_name(j);
  }
}

TEST(RobotModelIk, ReachesPaperGraspPostureWithLegsInHalfSitting) {
  const Model& m = TheModel();
  IkWorkspace ws(m);
  for (double x : {0.35, 0.38, 0.42}) {
    const ConfigVector q0 = StandingConfiguration(m, Model::HalfSitting());
    ConfigVector q = q0;
    const std::vector<IkTarget> targets = GraspTargets(m, x);
    const IkSummary s = SolveIk(m, targets, ArmsOnlyOptions(), &q, &ws);
    ASSERT_TRUE(s.converged) << "x=" << x << ": " << s.message << " pos err "
                             << s.max_position_error << " axis err " << s.max_orientation_error;

    Data d(m);
    ForwardKinematics(m, q, &d);
    const Eigen::Isometry3d& r = FramePose(m, d, m.FrameIndex("r_hand_contact"));
    const Eigen::Isometry3d& l = FramePose(m, d, m.FrameIndex("l_hand_contact"));
    EXPECT_LT((r.translation() - Eigen::Vector3d(x, -0.175, 0.62)).norm(), 1e-3);
    EXPECT_LT((l.translation() - Eigen::Vector3d(x, 0.175, 0.62)).norm(), 1e-3);
    EXPECT_NEAR(l.translation().y() - r.translation().y(), 0.35, 1e-3);
    // Palms face each other: right pad normal +y, left -y.
    EXPECT_GT(r.linear().col(2).dot(Eigen::Vector3d::UnitY()), 0.9999);
    EXPECT_GT(l.linear().col(2).dot(-Eigen::Vector3d::UnitY()), 0.9999);
    // Legs, chest, neck, base untouched; soles still flat on the floor.
    EXPECT_EQ(q.head<7 + 16>(), q0.head<7 + 16>());
    for (const char* sole : {"r_sole", "l_sole"}) {
      EXPECT_NEAR(FramePose(m, d, m.FrameIndex(sole)).translation().z(), 0.0, 1e-12);
    }
    ExpectWithinLimits(m, q);
    // The elbow is bent, not locked straight, so the pose has reach margin for the pivoting.
    EXPECT_LT(q[7 + m.JointIndex("re")], -0.1);
    std::printf("grasp x=%.2f (%d iterations), joints:", x, s.iterations);
    for (int j = 0; j < kNumJoints; ++j) std::printf(" %s=%.4f", kJointNames[j], q[7 + j]);
    std::printf("\n");
  }
}

TEST(RobotModelIk, FloatingBaseKeepsFeetAndMovesWaist) {
  const Model& m = TheModel();
  IkWorkspace ws(m);
  const ConfigVector q0 = StandingConfiguration(m, Model::HalfSitting());
  Data d0(m);
  ForwardKinematics(m, q0, &d0);
  const int rs = m.FrameIndex("r_sole"), ls = m.FrameIndex("l_sole"), w = m.FrameIndex("waist");
  // Feet fixed, waist 2 cm forward and 3 cm lower at the same orientation, hands at the grasp.
  Eigen::Isometry3d waist = d0.frame_pose[w];
  waist.translation() += Eigen::Vector3d(0.02, 0.0, -0.03);
  std::vector<IkTarget> targets = GraspTargets(m, 0.40);
  targets.push_back(IkTarget::Pose(rs, d0.frame_pose[rs]));
  targets.push_back(IkTarget::Pose(ls, d0.frame_pose[ls]));
  targets.push_back(IkTarget::Pose(w, waist));
  IkOptions o;
  o.locked.set(m.JointIndex("rh"));
  o.locked.set(m.JointIndex("lh"));
  ConfigVector q = q0;
  const IkSummary s = SolveIk(m, targets, o, &q, &ws);
  ASSERT_TRUE(s.converged) << s.message << " " << s.max_position_error << " "
                           << s.max_orientation_error;
  Data d(m);
  ForwardKinematics(m, q, &d);
  for (int f : {rs, ls}) {
    EXPECT_LT((d.frame_pose[f].translation() - d0.frame_pose[f].translation()).norm(), 1e-4);
    EXPECT_LT(testing::RotationDifference(d.frame_pose[f].linear(), d0.frame_pose[f].linear())
                  .norm(), 1e-4);
  }
  EXPECT_LT((d.frame_pose[w].translation() - waist.translation()).norm(), 1e-4);
  ExpectWithinLimits(m, q);
}

TEST(RobotModelIk, UnreachableTargetStopsAtLimitsAndReportsFailure) {
  const Model& m = TheModel();
  IkWorkspace ws(m);
  ConfigVector q = StandingConfiguration(m, Model::HalfSitting());
  const std::vector<IkTarget> targets = {
      IkTarget::Position(m.FrameIndex("r_hand_contact"), Eigen::Vector3d(2.0, -0.2, 0.6))};
  IkOptions o = ArmsOnlyOptions();
  o.max_iterations = 100;
  const IkSummary s = SolveIk(m, targets, o, &q, &ws);
  EXPECT_FALSE(s.converged);
  EXPECT_STRNE(s.message, "");
  EXPECT_GT(s.max_position_error, 1.0);
  ExpectWithinLimits(m, q);
}

TEST(RobotModelIk, LockedJointsAndLimitsAreRespectedFromRandomStarts) {
  const Model& m = TheModel();
  IkWorkspace ws(m);
  std::mt19937 rng(5);
  Data d(m);
  for (int trial = 0; trial < 5; ++trial) {
    // A target known to be reachable: the frame pose at another random configuration.
    const ConfigVector q_goal = testing::RandomConfiguration(m, &rng);
    ConfigVector q = testing::RandomConfiguration(m, &rng);
    IkOptions o;
    o.locked.set(m.JointIndex("ty"));
    o.locked.set(m.JointIndex("rk"));
    q[7 + m.JointIndex("ty")] = q_goal[7 + m.JointIndex("ty")];
    q[7 + m.JointIndex("rk")] = q_goal[7 + m.JointIndex("rk")];
    ForwardKinematics(m, q_goal, &d);
    const int f = m.FrameIndex("r_sole");
    const ConfigVector q_start = q;
    const IkSummary s = SolveIk(m, {IkTarget::Pose(f, d.frame_pose[f])}, o, &q, &ws);
    EXPECT_TRUE(s.converged) << "trial " << trial << " " << s.max_position_error;
    EXPECT_EQ(q[7 + m.JointIndex("ty")], q_start[7 + m.JointIndex("ty")]);
    EXPECT_EQ(q[7 + m.JointIndex("rk")], q_start[7 + m.JointIndex("rk")]);
    ExpectWithinLimits(m, q);
  }
}

TEST(RobotModelIk, InvalidInputIsRejectedWithoutTouchingQ) {
  const Model& m = TheModel();
  IkWorkspace ws(m);
  const ConfigVector q0 = StandingConfiguration(m, Model::HalfSitting());
  ConfigVector q = q0;
  IkOptions bad;
  bad.position_tolerance = 0.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("position_tolerance"), std::string::npos);
  IkSummary s = SolveIk(m, GraspTargets(m, 0.4), bad, &q, &ws);
  EXPECT_FALSE(s.converged);
  EXPECT_STRNE(s.message, "");
  EXPECT_EQ(q, q0);
  s = SolveIk(m, {IkTarget::Position(9999, Eigen::Vector3d::Zero())}, IkOptions(), &q, &ws);
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(q, q0);
  EXPECT_TRUE(IkOptions().IsValid(&why)) << why;
}

}  // namespace
}  // namespace pivot::robot_model
