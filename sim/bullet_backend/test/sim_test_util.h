// Helpers shared by the sim_bullet_* tests.
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "pivot/sim/bullet_backend.h"

namespace pivot {
namespace sim {
namespace testing {

inline Eigen::Vector3d E(const Vec3& v) { return Eigen::Vector3d(v.x, v.y, v.z); }
inline Eigen::Quaterniond E(const Quat& q) { return Eigen::Quaterniond(q.w, q.x, q.y, q.z); }
inline Eigen::Isometry3d E(const Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = E(p.orientation).normalized().toRotationMatrix();
  t.translation() = E(p.position);
  return t;
}

// Configured and activated backend; fails the test on error.
inline std::unique_ptr<BulletBackend> Start(const BulletOptions& o) {
  auto b = std::make_unique<BulletBackend>(o);
  std::string err;
  EXPECT_TRUE(b->Configure(&err)) << err;
  EXPECT_TRUE(b->Activate(&err)) << err;
  return b;
}

// Zero-order-hold position commander: writes `q` and advances `steps` periods.
inline void Hold(BulletBackend* b, const std::array<double, kNumJoints>& q, int steps) {
  JointTargets t;
  t.q = q;
  for (int k = 0; k < steps; ++k) {
    ASSERT_TRUE(b->Write(t));
    ASSERT_TRUE(b->Advance());
  }
}

// Moves linearly in joint space from `from` to `to` over `steps` periods (min-jerk timing).
inline void Move(BulletBackend* b, const std::array<double, kNumJoints>& from,
                 const std::array<double, kNumJoints>& to, int steps) {
  JointTargets t;
  for (int k = 1; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    const double a = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    for (int j = 0; j < kNumJoints; ++j) t.q[j] = from[j] + a * (to[j] - from[j]);
    ASSERT_TRUE(b->Write(t)) << "guard refused step " << k << ": "
                             << ToString(b->guard().last_reject()) << " joint "
                             << b->guard().last_reject_joint();
    ASSERT_TRUE(b->Advance());
  }
}

// Wrench of sensor `s` as world-frame force and moment about the sensor origin.
inline void WorldWrench(const BulletBackend& b, const RobotSample& smp, int s,
                        Eigen::Vector3d* origin, Eigen::Vector3d* f, Eigen::Vector3d* m) {
  const Eigen::Isometry3d X = E(b.FramePose(b.FrameIndex(kFtFrameNames[s])));
  *origin = X.translation();
  *f = X.linear() * E(smp.ft[s].force);
  *m = X.linear() * E(smp.ft[s].torque);
}

// ZMP on the floor z = 0 from both ankle sensors (what a controller computes from F/T and
// kinematics). Also returns the total vertical force.
inline Eigen::Vector2d AnkleZmp(const BulletBackend& b, const RobotSample& smp, double* fz_sum) {
  double num_x = 0.0, num_y = 0.0, fz = 0.0;
  for (int s : {kRightAnkle, kLeftAnkle}) {
    Eigen::Vector3d o, f, m;
    WorldWrench(b, smp, s, &o, &f, &m);
    // Moment about the floor point below... solved for the point p (z = 0) where the horizontal
    // moment vanishes: m_p = m + (o - p) x f, with p = (px, py, 0).
    num_x += -m.y() - o.z() * f.x() + o.x() * f.z();
    num_y += m.x() - o.z() * f.y() + o.y() * f.z();
    fz += f.z();
  }
  *fz_sum = fz;
  return Eigen::Vector2d(num_x / fz, num_y / fz);
}

inline Eigen::Vector2d MidFeet(const BulletBackend& b) {
  const Eigen::Vector3d r = E(b.FramePose(b.FrameIndex("r_sole")).position);
  const Eigen::Vector3d l = E(b.FramePose(b.FrameIndex("l_sole")).position);
  return Eigen::Vector2d(0.5 * (r.x() + l.x()), 0.5 * (r.y() + l.y()));
}

}  // namespace testing
}  // namespace sim
}  // namespace pivot

#ifdef PIVOT_HAVE_ROBOT_MODEL
#include "pivot/robot_model/ik.h"
#include "pivot/robot_model/kinematics.h"

namespace pivot {
namespace sim {
namespace testing {

inline const robot_model::Model& RobotModel() {
  static const robot_model::Model m = robot_model::LoadModel(robot_model::DefaultUrdfPath());
  return m;
}

// Arm joints (legs, chest, neck, hands kept at half-sitting) that put the hand pads at height z,
// x in front of mid-feet, pad surfaces at y = -/+half_gap, palms facing each other.
inline std::array<double, kNumJoints> GraspPosture(double x, double half_gap, double z) {
  const robot_model::Model& m = RobotModel();
  using robot_model::IkTarget;
  robot_model::ConfigVector q =
      robot_model::StandingConfiguration(m, robot_model::Model::HalfSitting());
  std::vector<IkTarget> targets = {
      IkTarget::PositionAxis(m.FrameIndex("r_hand_contact"), Eigen::Vector3d(x, -half_gap, z),
                             Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()),
      IkTarget::PositionAxis(m.FrameIndex("l_hand_contact"), Eigen::Vector3d(x, half_gap, z),
                             Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY())};
  robot_model::IkOptions o;
  o.fixed_base = true;
  for (int j = 0; j < 16; ++j) o.locked.set(j);
  o.locked.set(22);
  o.locked.set(29);
  robot_model::IkWorkspace ws(m);
  const robot_model::IkSummary s = robot_model::SolveIk(m, targets, o, &q, &ws);
  EXPECT_TRUE(s.converged) << s.message;
  std::array<double, kNumJoints> out{};
  for (int j = 0; j < kNumJoints; ++j) out[j] = q[7 + j];
  return out;
}

}  // namespace testing
}  // namespace sim
}  // namespace pivot
#endif
