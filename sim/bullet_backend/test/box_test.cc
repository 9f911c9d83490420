// The box alone stands still; hands pressing it read a pad-stiffness-consistent wrench.
#include <algorithm>
#include <cstdio>

#include "sim_test_util.h"

namespace pivot {
namespace sim {
namespace {

using testing::E;

TEST(SimBulletBox, BoxAloneStandsStill) {
  BulletOptions o;  // default box (the paper's: 0.2 x 0.35 x 1.2 m, 3 kg) in front of the robot
  o.box.pose = {0.6, 0.1, 0.3};
  o.box.com_offset = {0.02, -0.03, 0.1};
  auto b = testing::Start(o);
  TruthSample t0, t;
  ASSERT_TRUE(b->Truth(&t0));
  EXPECT_NEAR(t0.box.position.x, 0.6, 1e-12);
  EXPECT_NEAR(t0.box.position.y, 0.1, 1e-12);
  EXPECT_NEAR(t0.box.position.z, 0.0, 1e-12);
  EXPECT_NEAR(2.0 * std::atan2(t0.box.orientation.z, t0.box.orientation.w), 0.3, 1e-12);
  EXPECT_NEAR(t0.box_com.z, 0.7, 1e-12);
  EXPECT_EQ(t0.box_mass, 3.0);
  testing::Hold(b.get(), HalfSittingPosture(), static_cast<int>(5.0 / kControlPeriod));
  ASSERT_TRUE(b->Truth(&t));
  const double drift = (E(t.box.position) - E(t0.box.position)).norm();
  const double tilt = E(t.box.orientation).angularDistance(E(t0.box.orientation));
  std::printf("box alone 5 s: drift %.4f mm, rotation %.2e rad, %d floor contacts\n", drift * 1e3,
              tilt, t.num_box_floor_contacts);
  EXPECT_LT(drift, 0.001);
  EXPECT_LT(tilt, 1e-3);
  EXPECT_EQ(t.num_box_floor_contacts, 4);
  for (int i = 0; i < t.num_box_floor_contacts; ++i) {
    EXPECT_NEAR(t.box_floor_contacts[i].z, 0.0, 1e-3);
  }
}

// A box against the shins touches links no force sensor measures: the truth says how hard and
// which link, since the controller and estimator, seeing the box through the wrists only,
// cannot know about that force.
TEST(SimBulletBox, BoxAgainstTheLegsIsAnUnsensedBodyContact) {
  BulletOptions o;
  o.box.size = {0.2, 0.3, 0.4};
  auto far = testing::Start(o);
  TruthSample t;
  testing::Hold(far.get(), HalfSittingPosture(), 20);
  ASSERT_TRUE(far->Truth(&t));
  EXPECT_EQ(t.box_body_contact_force, 0.0);
  // The shank's collision box (URDF: 0.10 deep, 0.22 long, centred 0.15 below the knee) leans
  // forward in half-sitting; the box's near face goes 2 mm into its front corner at the knee.
  const Eigen::Isometry3d shank = testing::E(far->FramePose(far->FrameIndex("r_shank")));
  double front = -1.0;
  for (double dz : {-0.04, -0.26}) front = std::max(front, (shank * Eigen::Vector3d(0.05, 0.0, dz)).x());
  o.box.pose = {front - 0.002 + 0.5 * o.box.size[0], 0.0, 0.0};
  auto near = testing::Start(o);
  double max_force = 0.0;
  std::string link;
  JointTargets q;
  q.q = HalfSittingPosture();
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(near->Write(q));
    ASSERT_TRUE(near->Advance());
    ASSERT_TRUE(near->Truth(&t));
    if (t.box_body_contact_force > max_force) {
      max_force = t.box_body_contact_force;
      link = t.box_body_contact_link.data();
    }
  }
  std::printf("box against the legs: %.1f N on %s\n", max_force, link.c_str());
  EXPECT_GT(max_force, 10.0);
  EXPECT_TRUE(link.find("thigh") != std::string::npos || link.find("shank") != std::string::npos ||
              link.find("knee") != std::string::npos)
      << link;
}

#ifdef PIVOT_HAVE_ROBOT_MODEL
// Both hands squeeze the box from the sides (one hand alone would push the 3 kg box away), so
// the wrist sensors must read k * compression along the pad normal, with the lever arm of the
// pad centre in the torque.
TEST(SimBulletBox, PadPressReadsPadStiffness) {
  BulletOptions o;
  o.noise.force_std = 0.0;  // compare the physics, not the noise
  o.noise.torque_std = 0.0;
  auto b = testing::Start(o);
  const double x = o.box.pose[0], z = 0.62, half = 0.5 * o.box.size[1];
  const auto hs = HalfSittingPosture();
  const auto pre = testing::GraspPosture(x, half + 0.05, z);
  const double squeeze = 0.004;  // commanded pad compression, m
  const auto press = testing::GraspPosture(x, half - squeeze, z);
  testing::Move(b.get(), hs, pre, static_cast<int>(1.5 / kControlPeriod));
  testing::Move(b.get(), pre, press, static_cast<int>(1.0 / kControlPeriod));
  testing::Hold(b.get(), press, static_cast<int>(1.0 / kControlPeriod));

  // Average 0.5 s of readings and the compression from truth geometry.
  const int n = static_cast<int>(0.5 / kControlPeriod);
  Eigen::Vector3d f_r = Eigen::Vector3d::Zero(), m_r = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_l = Eigen::Vector3d::Zero();
  double comp_r = 0.0, comp_l = 0.0;
  JointTargets t;
  t.q = press;
  RobotSample s;
  TruthSample tr;
  for (int k = 0; k < n; ++k) {
    ASSERT_TRUE(b->Write(t));
    ASSERT_TRUE(b->Advance());
    ASSERT_TRUE(b->Read(&s));
    ASSERT_TRUE(b->Truth(&tr));
    f_r += E(s.ft[kRightWrist].force) / n;
    m_r += E(s.ft[kRightWrist].torque) / n;
    f_l += E(s.ft[kLeftWrist].force) / n;
    // Pad surface centre vs. the box side face, along the box's y axis.
    const Eigen::Isometry3d box = E(tr.box);
    const Eigen::Vector3d pr = box.inverse() * E(b->FramePose(b->FrameIndex("r_hand_contact")).position);
    const Eigen::Vector3d pl = box.inverse() * E(b->FramePose(b->FrameIndex("l_hand_contact")).position);
    comp_r += (pr.y() - (-half)) / n;
    comp_l += (half - pl.y()) / n;
  }
  const double k = o.pad_stiffness;
  std::printf("pad press: compression r %.3f mm l %.3f mm; wrist F r (%.2f %.2f %.2f) N, "
              "l (%.2f %.2f %.2f) N; k*compression r %.2f l %.2f N; torque r (%.3f %.3f %.3f)\n",
              comp_r * 1e3, comp_l * 1e3, f_r.x(), f_r.y(), f_r.z(), f_l.x(), f_l.y(), f_l.z(),
              k * comp_r, k * comp_l, m_r.x(), m_r.y(), m_r.z());
  ASSERT_GT(comp_r, 0.001);
  ASSERT_GT(comp_l, 0.001);
  ASSERT_FALSE(tr.fell);
  // Only the pads (below the wrist sensors) touch the box: no unsensed link does.
  EXPECT_EQ(tr.box_body_contact_force, 0.0) << tr.box_body_contact_link.data();
  EXPECT_STREQ(tr.box_body_contact_link.data(), "");
  // Sensor axes = hand axes; the pad normal is hand +y (right) / hand -y (left) and the box
  // pushes the hand back along -normal.
  EXPECT_NEAR(-f_r.y(), k * comp_r, 0.1 * k * comp_r);
  EXPECT_NEAR(f_l.y(), k * comp_l, 0.1 * k * comp_l);
  // In-plane components are friction (the pads may carry part of the box's weight): inside the
  // friction cone of the pad.
  EXPECT_LE(std::hypot(f_r.x(), f_r.z()), o.pad_friction * std::abs(f_r.y()) * 1.02);
  EXPECT_LE(std::hypot(f_l.x(), f_l.z()), o.pad_friction * std::abs(f_l.y()) * 1.02);
  // The torque is that of the force applied on the pad face: the pad centre is at (0, 0.04,
  // -0.11) in the sensor frame (URDF); the centre of pressure lies within 2 cm of it.
  const Eigen::Vector3d r_pad(0.0, 0.04, -0.11);
  const Eigen::Vector3d tau_expected = r_pad.cross(f_r);
  EXPECT_LT((m_r - tau_expected).norm(), 0.02 * f_r.norm());
}
#endif

}  // namespace
}  // namespace sim
}  // namespace pivot
