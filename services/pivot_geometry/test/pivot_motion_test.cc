#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "pivot/pivot_geometry/box_geometry.h"
#include "pivot/pivot_geometry/pivot_motion.h"

namespace pivot::pivot_geometry {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The paper's box: 0.2 deep (x), 0.35 wide (y), 1.2 high.
BoxGeometry PaperBox() { return BoxGeometry(0.2, 0.35, 1.2); }

// Lowest corner index and height, and the height of the second-lowest corner.
struct Lowest {
  int index = -1;
  double z = 0.0, second_z = 0.0;
};
Lowest LowestCorner(const BoxGeometry& box, const BoxPose3& pose) {
  Lowest l;
  l.z = l.second_z = std::numeric_limits<double>::infinity();
  const auto corners = box.Corners();
  for (int i = 0; i < 8; ++i) {
    const double z = (pose * corners[static_cast<size_t>(i)]).z();
    if (z < l.z) {
      l.second_z = l.z;
      l.z = z;
      l.index = i;
    } else if (z < l.second_z) {
      l.second_z = z;
    }
  }
  return l;
}

int CornerIndex(Vertex v) { return static_cast<int>(v); }  // Corners() order = Vertex order

TEST(PivotGeometryBox, VertexNamesAndPositions) {
  const BoxGeometry box = PaperBox();
  EXPECT_TRUE(box.BottomVertex(Vertex::kNearRight).isApprox(Eigen::Vector3d(-0.1, -0.175, 0)));
  EXPECT_TRUE(box.BottomVertex(Vertex::kNearLeft).isApprox(Eigen::Vector3d(-0.1, 0.175, 0)));
  EXPECT_TRUE(box.BottomVertex(Vertex::kFarRight).isApprox(Eigen::Vector3d(0.1, -0.175, 0)));
  EXPECT_TRUE(box.BottomVertex(Vertex::kFarLeft).isApprox(Eigen::Vector3d(0.1, 0.175, 0)));
  for (Vertex v : {Vertex::kNearRight, Vertex::kNearLeft, Vertex::kFarRight, Vertex::kFarLeft}) {
    Vertex parsed = Vertex::kFarLeft;
    ASSERT_TRUE(ParseVertex(VertexName(v), &parsed));
    EXPECT_EQ(parsed, v);
  }
  for (StepType t : {StepType::kIncline, StepType::kRotate, StepType::kStep}) {
    StepType parsed = StepType::kStep;
    ASSERT_TRUE(ParseStepType(StepTypeName(t), &parsed));
    EXPECT_EQ(parsed, t);
  }
  StepType st = StepType::kRotate;
  EXPECT_FALSE(ParseStepType("tilt", &st));
  EXPECT_EQ(st, StepType::kRotate);
  Vertex untouched = Vertex::kNearLeft;
  EXPECT_FALSE(ParseVertex("NR", &untouched));
  EXPECT_EQ(untouched, Vertex::kNearLeft);
  EXPECT_THROW(BoxGeometry(0.2, -1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(BoxGeometry(std::nan(""), 1.0, 1.0), std::invalid_argument);
  std::string why;
  EXPECT_FALSE(BoxGeometry::Validate(0.2, 0.35, 0.0, &why));
  EXPECT_NE(why.find("dz"), std::string::npos);
}

TEST(PivotGeometryBox, MinJerkBoundaryConditions) {
  double d = 1, dd = 1;
  EXPECT_DOUBLE_EQ(MinJerk(0.0, &d, &dd), 0.0);
  EXPECT_DOUBLE_EQ(d, 0.0);
  EXPECT_DOUBLE_EQ(dd, 0.0);
  EXPECT_DOUBLE_EQ(MinJerk(1.0, &d, &dd), 1.0);
  EXPECT_NEAR(d, 0.0, 1e-12);
  EXPECT_NEAR(dd, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(MinJerk(0.5), 0.5);
  // Derivative matches finite differences and the profile is monotone.
  double prev = 0.0;
  for (double t = 0.01; t < 1.0; t += 0.01) {
    MinJerk(t, &d, &dd);
    const double h = 1e-6;
    EXPECT_NEAR(d, (MinJerk(t + h) - MinJerk(t - h)) / (2 * h), 1e-6);
    EXPECT_GT(MinJerk(t), prev);
    prev = MinJerk(t);
  }
}

TEST(PivotGeometryBox, LiftingSignFollowsPaperAxes) {
  const BoxGeometry box = PaperBox();
  // Table 2: +5 deg about a1 at near_right and -5 deg about a2 at near_left lift the box.
  EXPECT_EQ(LiftingSign(box, Vertex::kNearRight, Eigen::Vector3d(3, -1, 0)), 1);
  EXPECT_EQ(LiftingSign(box, Vertex::kNearLeft, Eigen::Vector3d(3, 1, 0)), -1);
  for (Vertex v : {Vertex::kNearRight, Vertex::kNearLeft, Vertex::kFarRight, Vertex::kFarLeft})
    EXPECT_NE(LiftingSign(box, v, PaperInclineAxis(v)), 0) << VertexName(v);
  // Along an edge (line contact) or into the footprint: no point contact possible.
  EXPECT_EQ(LiftingSign(box, Vertex::kNearRight, Eigen::Vector3d(1, 0, 0)), 0);
  EXPECT_EQ(LiftingSign(box, Vertex::kNearRight, Eigen::Vector3d(1, 1, 0)), 0);
}

TEST(PivotGeometryBox, GraspPadsPressIntoTheSideFacesWithTheirXUp) {
  const BoxGeometry box = PaperBox();
  for (bool right : {true, false}) {
    const Eigen::Matrix3d r = GraspPadRotation(right);
    EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12) << "a proper rotation, not a mirror";
    EXPECT_TRUE(r.col(0).isApprox(Eigen::Vector3d::UnitZ())) << "pad x along the vertical edges";
    // The normal points from the pad's face towards the box's centre line.
    const Eigen::Vector3d into = -box.GraspPoint(right, 0.62).cwiseProduct(Eigen::Vector3d(0, 1, 0));
    EXPECT_TRUE(r.col(2).isApprox(into.normalized())) << (right ? "right" : "left");
  }
}

// The whole Table 2 sequence: nu fixed, point contact at nu while inclined, flat after.
TEST(PivotGeometryMotion, PrimitivesKeepVertexFixedAndPointContact) {
  const BoxGeometry box = PaperBox();
  const FloorPose start{0.5, -0.2, 0.3};
  const SequencePrediction pred = PredictSequence(box, start, PaperTable2Sequence());
  ASSERT_TRUE(pred.ok) << pred.error;
  const auto& segs = pred.trajectory.segments();
  ASSERT_EQ(segs.size(), 6u);
  for (const Segment& seg : segs) {
    const Vertex v = seg.step.vertex;
    const Eigen::Vector3d nu_box = box.BottomVertex(v);
    const Eigen::Vector3d nu0 = seg.start_pose * nu_box;
    EXPECT_NEAR(nu0.z(), 0.0, 1e-12);
    const double T = seg.t_end - seg.t_start;
    for (int k = 0; k <= 50; ++k) {
      const double t = T * k / 50.0;
      const BoxPose3 pose = BoxPoseAt(seg, t);
      // The contact vertex does not move during any primitive.
      EXPECT_LT((pose * nu_box - nu0).norm(), 1e-12) << "segment " << seg.index << " t " << t;
      // Rotation stays a rotation.
      EXPECT_LT((pose.rotation.transpose() * pose.rotation - Eigen::Matrix3d::Identity()).norm(),
                1e-12);
      const Lowest low = LowestCorner(box, pose);
      const bool strictly_inclined =
          seg.step.type == StepType::kRotate || (k > 0 && k < 50) ||
          (k == 50 && seg.end.inclined) || (k == 0 && seg.start.inclined);
      EXPECT_NEAR(low.z, 0.0, 1e-12);
      if (strictly_inclined) {
        // Only nu touches the floor: nu is the lowest corner, all others strictly above.
        EXPECT_EQ(low.index, CornerIndex(v)) << "segment " << seg.index << " t " << t;
        EXPECT_GT(low.second_z, 0.0) << "segment " << seg.index << " t " << t;
      }
    }
  }
  // While rotating, the tilt stays exactly the incline angle (5 deg between box z and world z).
  const Segment& rot = segs[1];
  for (double t : {0.0, 1.0, 2.2, 3.0}) {
    const BoxPose3 pose = BoxPoseAt(rot, t);
    EXPECT_NEAR(std::acos(pose.rotation(2, 2)), 5.0 * kDeg, 1e-12);
  }
}

TEST(PivotGeometryMotion, InclineBackReturnsBottomFaceFlat) {
  const BoxGeometry box = PaperBox();
  const SequencePrediction pred = PredictSequence(box, FloorPose{}, PaperTable2Sequence());
  ASSERT_TRUE(pred.ok) << pred.error;
  for (int idx : {2, 5}) {
    const Segment& back = pred.trajectory.segments()[static_cast<size_t>(idx)];
    EXPECT_FALSE(back.end.inclined);
    const BoxPose3 pose = BoxPoseAt(back, back.t_end - back.t_start);
    for (Vertex v :
         {Vertex::kNearRight, Vertex::kNearLeft, Vertex::kFarRight, Vertex::kFarLeft})
      EXPECT_NEAR((pose * box.BottomVertex(v)).z(), 0.0, 1e-12);
    EXPECT_NEAR(pose.rotation(2, 2), 1.0, 1e-14);
    const BoxPose3 rest = BoxPose3::FromFloor(back.end.rest);
    EXPECT_LT((pose.rotation - rest.rotation).norm(), 1e-12);
    EXPECT_LT((pose.translation - rest.translation).norm(), 1e-12);
  }
}

// DESIGN §5: pure rigid-body geometry of Table 2 predicts 0.0906 m of x displacement.
TEST(PivotGeometryMotion, Table2Prediction) {
  const BoxGeometry box = PaperBox();
  const SequencePrediction pred = PredictSequence(box, FloorPose{}, PaperTable2Sequence());
  ASSERT_TRUE(pred.ok) << pred.error;
  EXPECT_NEAR(pred.final_pose.x, 0.0906, 5e-5);
  EXPECT_NEAR(pred.final_pose.y, -0.0119, 5e-5);
  EXPECT_NEAR(pred.final_pose.yaw, 0.0, 1e-12);  // "parallel position with the initial one"
  EXPECT_DOUBLE_EQ(pred.trajectory.duration(), 10.0);
  EXPECT_EQ(pred.pivots, 2);
  EXPECT_NEAR(pred.max_abs_incline_rad, 5.0 * kDeg, 1e-15);
  // Closed form: two planar rotations about the near vertices, whatever alpha is.
  const double c = std::cos(15 * kDeg), s = std::sin(15 * kDeg);
  const double hx = 0.1, hy = 0.175;
  const double x1 = hx * c + hy * s - hx;                 // about near_right by -15 deg
  const double x2 = (-hx * c + hy * s) + hx;              // then about near_left by +15 deg
  EXPECT_NEAR(pred.final_pose.x, x1 + x2, 1e-12);
  // Fig. 9: inclining about a1 first moves the CoM projection back (x) and right (y).
  const Eigen::Vector3d com0 = pred.trajectory.PoseAt(0.0) * box.Centre();
  const Eigen::Vector3d com1 = pred.trajectory.PoseAt(1.0) * box.Centre();
  // The CoM (0.6 m up) leans 0.6 sin(5 deg) = 0.052 m along -(1, 3)/sqrt(10).
  EXPECT_NEAR(com1.x() - com0.x(), -0.6 * std::sin(5 * kDeg) / std::sqrt(10.0), 1e-3);
  EXPECT_NEAR(com1.y() - com0.y(), -1.8 * std::sin(5 * kDeg) / std::sqrt(10.0), 1e-3);
  // The CoM projection of the resting box ends at the footprint centre.
  const Eigen::Vector3d com_end = pred.trajectory.PoseAt(10.0) * box.Centre();
  EXPECT_NEAR(com_end.x(), pred.final_pose.x, 1e-12);
}

TEST(PivotGeometryMotion, RigidMotionInvarianceAndWorldAxes) {
  const BoxGeometry box = PaperBox();
  const FloorPose start{1.0, 2.0, 0.7};
  const SequencePrediction a = PredictSequence(box, FloorPose{}, PaperTable2Sequence());
  const SequencePrediction b = PredictSequence(box, start, PaperTable2Sequence());
  ASSERT_TRUE(a.ok && b.ok);
  const Eigen::Vector2d d = Eigen::Rotation2Dd(start.yaw) *
                            Eigen::Vector2d(a.final_pose.x, a.final_pose.y);
  EXPECT_NEAR(b.final_pose.x, start.x + d.x(), 1e-12);
  EXPECT_NEAR(b.final_pose.y, start.y + d.y(), 1e-12);
  EXPECT_NEAR(WrapAngle(b.final_pose.yaw - start.yaw), 0.0, 1e-12);
  // Giving the axes in the world frame (rotated by the resting yaw at each step) is the same.
  std::vector<PivotStep> world = PaperTable2Sequence();
  double yaw = start.yaw;
  for (PivotStep& s : world) {
    if (s.type == StepType::kIncline) {
      s.axis = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * s.axis;
      s.axis_frame = AxisFrame::kWorld;
    } else if (s.type == StepType::kRotate) {
      yaw += s.angle_rad;
    }
  }
  const SequencePrediction c = PredictSequence(box, start, world);
  ASSERT_TRUE(c.ok) << c.error;
  EXPECT_NEAR(c.final_pose.x, b.final_pose.x, 1e-12);
  EXPECT_NEAR(c.final_pose.y, b.final_pose.y, 1e-12);
  for (double t = 0.0; t <= 10.0; t += 0.37)
    EXPECT_LT((c.trajectory.PoseAt(t).translation - b.trajectory.PoseAt(t).translation).norm(),
              1e-12);
}

TEST(PivotGeometryMotion, VelocityMatchesFiniteDifference) {
  const BoxGeometry box = PaperBox();
  const SequencePrediction pred = PredictSequence(box, FloorPose{0, 0, 0.2}, PaperTable2Sequence());
  ASSERT_TRUE(pred.ok);
  const Eigen::Vector3d grasp = box.GraspPoint(true, 0.62);
  for (double t = 0.05; t < 10.0; t += 0.29) {
    const BoxMotion m = pred.trajectory.MotionAt(t);
    const double h = 1e-6;
    const Eigen::Vector3d p_plus = pred.trajectory.PoseAt(t + h) * grasp;
    const Eigen::Vector3d p_minus = pred.trajectory.PoseAt(t - h) * grasp;
    const Eigen::Vector3d v_fd = (p_plus - p_minus) / (2 * h);
    EXPECT_LT((m.PointVelocity(m.pose * grasp) - v_fd).norm(), 1e-6) << "t " << t;
  }
  // Smooth joins: velocity vanishes at every segment boundary.
  for (const Segment& s : pred.trajectory.segments())
    EXPECT_LT(BoxMotionAt(s, 0.0).angular_velocity.norm(), 1e-12);
}

TEST(PivotGeometryMotion, RobotStepDoesNotMoveBox) {
  const BoxGeometry box = PaperBox();
  std::vector<PivotStep> seq = PaperTable2Sequence();
  seq.push_back(PivotStep::RobotStep(0.05, 0.0));
  const SequencePrediction pred = PredictSequence(box, FloorPose{}, seq);
  ASSERT_TRUE(pred.ok) << pred.error;
  EXPECT_EQ(pred.robot_steps, 1);
  EXPECT_DOUBLE_EQ(pred.trajectory.duration(), 12.0);  // default step duration 2 s
  const BoxPose3 a = pred.trajectory.PoseAt(10.0), b = pred.trajectory.PoseAt(11.3);
  EXPECT_LT((a.translation - b.translation).norm(), 1e-15);
}

TEST(PivotGeometryMotion, RefusesInvalidSequencesWithReasons) {
  const BoxGeometry box = PaperBox();
  const Vertex nr = Vertex::kNearRight, nl = Vertex::kNearLeft;
  const Eigen::Vector3d a1(3, -1, 0);
  struct Case {
    const char* what;
    std::vector<PivotStep> steps;
    int failed;
    const char* needle;
  };
  const std::vector<Case> cases = {
      {"rotate while flat", {PivotStep::Rotate(nr, 0.1, 1.0)}, 0, "resting flat"},
      {"wrong sign", {PivotStep::Incline(nr, a1, -5 * kDeg, 1.0)}, 0, "into the floor"},
      {"axis along edge", {PivotStep::Incline(nr, Eigen::Vector3d(1, 0, 0), 5 * kDeg, 1.0)}, 0,
       "footprint"},
      {"ends inclined", {PivotStep::Incline(nr, a1, 5 * kDeg, 1.0)}, 0, "ends with the box"},
      {"rotate other vertex",
       {PivotStep::Incline(nr, a1, 5 * kDeg, 1.0), PivotStep::Rotate(nl, 0.1, 1.0)}, 1,
       "not on near_left"},
      {"step while inclined",
       {PivotStep::Incline(nr, a1, 5 * kDeg, 1.0), PivotStep::RobotStep(0.05, 1.0)}, 1,
       "inclined"},
      {"overshoot",
       {PivotStep::Incline(nr, a1, 5 * kDeg, 1.0), PivotStep::Incline(nr, a1, -8 * kDeg, 1.0)}, 1,
       "overshoots"},
      {"tilted axis", {PivotStep::Incline(nr, Eigen::Vector3d(3, -1, 1), 5 * kDeg, 1.0)}, 0,
       "horizontal"},
      {"too steep", {PivotStep::Incline(nr, a1, 40 * kDeg, 1.0)}, 0, "max_incline"},
      {"zero duration", {PivotStep::Incline(nr, a1, 5 * kDeg, 0.0)}, 0, "duration"},
      {"nan angle", {PivotStep::Incline(nr, a1, std::nan(""), 1.0)}, 0, "non-finite"},
  };
  for (const Case& c : cases) {
    const SequencePrediction p = PredictSequence(box, FloorPose{}, c.steps);
    EXPECT_FALSE(p.ok) << c.what;
    EXPECT_EQ(p.failed_step, c.failed) << c.what;
    EXPECT_NE(p.error.find(c.needle), std::string::npos) << c.what << ": " << p.error;
  }
  const SequencePrediction bad_start =
      PredictSequence(box, FloorPose{std::nan(""), 0, 0}, PaperTable2Sequence());
  EXPECT_FALSE(bad_start.ok);
  EXPECT_FALSE(bad_start.error.empty());
}

}  // namespace
}  // namespace pivot::pivot_geometry
