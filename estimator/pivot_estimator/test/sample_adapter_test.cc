// The sample adapter against hand-computed measurements, the phase mapping and the step joiner.
#include <gtest/gtest.h>

#include <random>

#include "pivot/pivot_estimator/sample_adapter.h"
#include "pivot/pivot_estimator/step_joiner.h"
#include "pivot/robot_model/ik.h"

namespace pivot::pivot_estimator {
namespace {

using estimation::Phase;
using pivot_geometry::Vertex;
using robot_model::IkTarget;

const robot_model::Model& Robot() {
  static const robot_model::Model m = robot_model::LoadModel(robot_model::DefaultUrdfPath());
  return m;
}

// Whole-body configuration holding a box at T_WB with the given grasp offsets (feet fixed).
robot_model::ConfigVector HoldBox(const estimation::EstimationModel& em, const Eigen::Isometry3d& T_WB,
                                  const std::array<estimation::GraspOffset, 2>& grasp) {
  const auto& m = Robot();
  robot_model::ConfigVector q = robot_model::StandingConfiguration(m, robot_model::Model::HalfSitting());
  robot_model::Data d(m);
  robot_model::ForwardKinematics(m, q, &d);
  std::vector<IkTarget> targets = {
      IkTarget::Pose(m.FrameIndex("r_sole"), d.frame_pose[m.FrameIndex("r_sole")]),
      IkTarget::Pose(m.FrameIndex("l_sole"), d.frame_pose[m.FrameIndex("l_sole")]),
      IkTarget::Pose(m.FrameIndex("r_hand_contact"), estimation::HandPoseFromBox(em, estimation::kRight, T_WB, grasp[0])),
      IkTarget::Pose(m.FrameIndex("l_hand_contact"), estimation::HandPoseFromBox(em, estimation::kLeft, T_WB, grasp[1]))};
  robot_model::IkOptions o;
  o.position_tolerance = o.orientation_tolerance = 1e-9;
  o.max_iterations = 1000;
  for (int j : {14, 15, 22, 29}) o.locked.set(j);
  robot_model::IkWorkspace ws(m);
  const auto s = robot_model::SolveIk(m, targets, o, &q, &ws);
  EXPECT_TRUE(s.converged) << s.message << " " << s.max_position_error;
  return q;
}

TEST(SampleAdapter, GivesHandPosesAndWrenchesOnTheBoxAboutTheContactPoints) {
  const auto& m = Robot();
  PlanInfo plan;
  const estimation::EstimationModel em = ModelForPlan(plan);
  // A box inclined 4 degrees about a horizontal axis and yawed, in front of the robot.
  Eigen::Isometry3d T_WB = Eigen::Isometry3d::Identity();
  T_WB.translation() = Eigen::Vector3d(0.34, 0.02, 0.01);
  T_WB.linear() = (Eigen::AngleAxisd(0.08, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(0.07, Eigen::Vector3d(1, -0.3, 0).normalized()))
                      .toRotationMatrix();
  std::array<estimation::GraspOffset, 2> grasp;
  grasp[0].contact_point = em.NominalContactPoint(estimation::kRight) + Eigen::Vector3d(0.01, 0, 0.02);
  grasp[0].rotation = Eigen::Vector3d(0.02, -0.01, 0.03);
  grasp[1].contact_point = em.NominalContactPoint(estimation::kLeft) + Eigen::Vector3d(-0.01, 0, -0.01);
  grasp[1].rotation = Eigen::Vector3d(-0.01, 0.02, 0.0);
  const robot_model::ConfigVector q = HoldBox(em, T_WB, grasp);

  // Known wrenches on the box: world force and torque about each contact point.
  const std::array<Eigen::Vector3d, 2> f = {Eigen::Vector3d(3.0, 24.0, 9.5), Eigen::Vector3d(-2.0, -26.0, 7.0)};
  const std::array<Eigen::Vector3d, 2> tau = {Eigen::Vector3d(0.2, -0.1, 0.05), Eigen::Vector3d(-0.3, 0.0, 0.1)};

  // What the sensors would read: minus the box wrench, moved to the sensor origin, sensor axes.
  robot_model::Data d(m);
  robot_model::ForwardKinematics(m, q, &d);
  StateInput state;
  StatusInput status;
  state.step = status.step = 42;
  state.stamp = status.stamp = 0.21;
  state.q = q.tail<robot_model::kNumJoints>();
  status.base_position = q.head<3>();
  status.base_orientation = Eigen::Quaterniond(q(3), q(4), q(5), q(6)).normalized();
  const char* sensors[2] = {"r_wrist_ft", "l_wrist_ft"};
  const char* contacts[2] = {"r_hand_contact", "l_hand_contact"};
  for (int h = 0; h < 2; ++h) {
    const Eigen::Isometry3d& S = d.frame_pose[m.FrameIndex(sensors[h])];
    const Eigen::Vector3d p_c = d.frame_pose[m.FrameIndex(contacts[h])].translation();
    // On the robot about p_s: -tau - (p_c - p_s) x f.
    const Eigen::Vector3d t_robot = -tau[h] - (p_c - S.translation()).cross(f[h]);
    state.wrist_force[h] = S.linear().transpose() * (-f[h]);
    state.wrist_torque[h] = S.linear().transpose() * t_robot;
  }

  SampleAdapter adapter(m);
  PhaseMapping mapping;
  mapping.holding = true;
  mapping.phase = Phase::kInclined;
  mapping.vertex = Vertex::kNearRight;
  estimation::Sample s;
  adapter.Convert(state, status, mapping, &s);
  EXPECT_DOUBLE_EQ(s.t, 0.21);
  EXPECT_EQ(s.phase, Phase::kInclined);
  ASSERT_TRUE(s.vertex.has_value());
  EXPECT_EQ(*s.vertex, Vertex::kNearRight);
  for (int h = 0; h < 2; ++h) {
    const Eigen::Isometry3d want = estimation::HandPoseFromBox(em, static_cast<estimation::Hand>(h), T_WB, grasp[h]);
    EXPECT_LT((s.hand[h].position - want.translation()).norm(), 1e-7) << h;
    EXPECT_LT(Eigen::AngleAxisd(s.hand[h].orientation.toRotationMatrix().transpose() * want.linear()).angle(), 1e-7) << h;
    EXPECT_LT((s.hand[h].force - f[h]).norm(), 1e-9) << h;
    EXPECT_LT((s.hand[h].torque - tau[h]).norm(), 1e-9) << h;
  }
  // The box seen through the measured hands with the true offsets is the box.
  Eigen::Isometry3d T_WR = Eigen::Isometry3d::Identity(), T_WL = Eigen::Isometry3d::Identity();
  T_WR.translation() = s.hand[0].position;
  T_WR.linear() = s.hand[0].orientation.toRotationMatrix();
  T_WL.translation() = s.hand[1].position;
  T_WL.linear() = s.hand[1].orientation.toRotationMatrix();
  const Eigen::Isometry3d box = estimation::BoxPoseFromHands(em, T_WR, T_WL, grasp);
  EXPECT_LT((box.translation() - T_WB.translation()).norm(), 1e-7);
  EXPECT_LT(Eigen::AngleAxisd(box.linear().transpose() * T_WB.linear()).angle(), 1e-7);
}

TEST(SampleAdapter, NominalHandRotationsAreTheControllersPadFrames) {
  // Right pad normal (z) points +y_box into the box from the -y face, left -y_box; pad x up.
  const Eigen::Matrix3d r = NominalHandRotationInBox(estimation::kRight);
  const Eigen::Matrix3d l = NominalHandRotationInBox(estimation::kLeft);
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(l.col(2).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(r.col(0).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(l.col(0).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(l.determinant(), 1.0, 1e-12);
}

TEST(SampleAdapter, NonFiniteInputsGiveNonFiniteMeasurementsNotACrash) {
  SampleAdapter adapter(Robot());
  StateInput state;
  StatusInput status;
  state.q = robot_model::Model::HalfSitting();
  state.q(20) = std::numeric_limits<double>::quiet_NaN();
  estimation::Sample s;
  adapter.Convert(state, status, PhaseMapping{true, Phase::kResting, {}}, &s);
  EXPECT_FALSE(s.hand[0].position.allFinite());
  EXPECT_TRUE(s.hand[1].position.allFinite());
}

StatusInput Status(ControllerPhase phase, int contact, int vertex, double fr = 25, double fl = 25) {
  StatusInput s;
  s.phase = phase;
  s.contact_state = contact;
  s.vertex = vertex;
  s.normal_force_right = fr;
  s.normal_force_left = fl;
  return s;
}

TEST(MapPhase, HoldingOnlyInManipulateStepOrASettledGrasp) {
  AdapterOptions o;
  for (ControllerPhase p : {ControllerPhase::kIdle, ControllerPhase::kApproach, ControllerPhase::kRelease,
                            ControllerPhase::kDone, ControllerPhase::kFault}) {
    EXPECT_FALSE(MapPhase(Status(p, 0, -1), o).holding) << static_cast<int>(p);
  }
  EXPECT_TRUE(MapPhase(Status(ControllerPhase::kManipulate, 0, -1), o).holding);
  EXPECT_TRUE(MapPhase(Status(ControllerPhase::kStep, 0, -1), o).holding);
  EXPECT_FALSE(MapPhase(Status(ControllerPhase::kGrasp, 0, -1, 9.0, 25.0), o).holding);
  EXPECT_FALSE(MapPhase(Status(ControllerPhase::kGrasp, 0, -1, 25.0, 10.0), o).holding);
  EXPECT_FALSE(MapPhase(Status(ControllerPhase::kGrasp, 0, -1, std::nan(""), 25.0), o).holding);
  const PhaseMapping g = MapPhase(Status(ControllerPhase::kGrasp, 0, -1, 10.5, 11.0), o);
  EXPECT_TRUE(g.holding);
  EXPECT_EQ(g.phase, Phase::kResting);
  o.min_grasp_force_n = 12.0;
  EXPECT_FALSE(MapPhase(Status(ControllerPhase::kGrasp, 0, -1, 10.5, 11.0), o).holding);
}

TEST(MapPhase, ContactStateAndVertex) {
  AdapterOptions o;
  const PhaseMapping rest = MapPhase(Status(ControllerPhase::kManipulate, 0, -1), o);
  EXPECT_EQ(rest.phase, Phase::kResting);
  EXPECT_FALSE(rest.vertex.has_value());
  const Vertex order[4] = {Vertex::kNearRight, Vertex::kNearLeft, Vertex::kFarRight, Vertex::kFarLeft};
  for (int v = 0; v < 4; ++v) {
    const PhaseMapping inc = MapPhase(Status(ControllerPhase::kManipulate, 1, v), o);
    EXPECT_EQ(inc.phase, Phase::kInclined);
    ASSERT_TRUE(inc.vertex.has_value());
    EXPECT_EQ(*inc.vertex, order[v]);
    const PhaseMapping rot = MapPhase(Status(ControllerPhase::kManipulate, 2, v), o);
    EXPECT_EQ(rot.phase, Phase::kRotating);
    ASSERT_TRUE(rot.vertex.has_value());
    EXPECT_EQ(*rot.vertex, order[v]);
  }
  // Pivoting without a usable vertex: left to the estimator's inference.
  EXPECT_FALSE(MapPhase(Status(ControllerPhase::kManipulate, 1, -1), o).vertex.has_value());
  EXPECT_FALSE(MapPhase(Status(ControllerPhase::kManipulate, 2, 7), o).vertex.has_value());
  EXPECT_EQ(MapPhase(Status(ControllerPhase::kManipulate, 2, 7), o).phase, Phase::kRotating);
  // Unknown contact state: only grasp consistency.
  EXPECT_EQ(MapPhase(Status(ControllerPhase::kManipulate, 5, 0), o).phase, Phase::kUnknown);
  // Resting ignores a stray vertex.
  EXPECT_FALSE(MapPhase(Status(ControllerPhase::kManipulate, 0, 2), o).vertex.has_value());
}

StateInput State(std::uint64_t step) {
  StateInput s;
  s.step = step;
  s.stamp = step * 0.005;
  return s;
}
StatusInput StatusAt(std::uint64_t step) {
  StatusInput s;
  s.step = step;
  s.stamp = step * 0.005;
  s.plan_id = "p" + std::to_string(step);
  return s;
}

TEST(StepJoiner, PairsByStepWhateverTheArrivalOrder) {
  StepJoiner j(8);
  JoinedSample out;
  std::vector<std::uint64_t> done;
  // state 0, status 0 | status 1 before state 1 | states 2, 3 then statuses 2, 3 |
  // state 4 re-sent twice, status 4.
  EXPECT_FALSE(j.AddState(State(0), &out));
  ASSERT_TRUE(j.AddStatus(StatusAt(0), &out));
  done.push_back(out.state.step);
  EXPECT_FALSE(j.AddStatus(StatusAt(1), &out));
  ASSERT_TRUE(j.AddState(State(1), &out));
  EXPECT_EQ(out.status.plan_id, "p1");
  done.push_back(out.status.step);
  EXPECT_FALSE(j.AddState(State(2), &out));
  EXPECT_FALSE(j.AddState(State(3), &out));
  ASSERT_TRUE(j.AddStatus(StatusAt(2), &out));
  done.push_back(out.state.step);
  ASSERT_TRUE(j.AddStatus(StatusAt(3), &out));
  done.push_back(out.state.step);
  EXPECT_FALSE(j.AddState(State(4), &out));
  EXPECT_FALSE(j.AddState(State(4), &out));
  ASSERT_TRUE(j.AddStatus(StatusAt(4), &out));
  EXPECT_EQ(out.state.step, 4u);
  EXPECT_EQ(out.status.step, 4u);
  done.push_back(out.state.step);
  EXPECT_EQ(done, (std::vector<std::uint64_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(j.unmatched(), 0u);
}

TEST(StepJoiner, ALostPartnerIsCountedWhenItsSlotIsReused) {
  StepJoiner j(4);
  JoinedSample out;
  EXPECT_FALSE(j.AddState(State(1), &out));  // its status never comes
  for (std::uint64_t k = 2; k < 6; ++k) {
    EXPECT_FALSE(j.AddState(State(k), &out));
    EXPECT_TRUE(j.AddStatus(StatusAt(k), &out));
  }
  EXPECT_EQ(j.unmatched(), 1u);  // step 5 took step 1's slot
  // A status for an old step whose state was evicted pairs with nothing.
  EXPECT_FALSE(j.AddStatus(StatusAt(1), &out));
  EXPECT_THROW(StepJoiner(0), std::invalid_argument);
}

}  // namespace
}  // namespace pivot::pivot_estimator
