// Model loading, dimensions, and kinematics/centroidal quantities against finite differences and
// direct sums computed from the URDF (urdfdom) independently of the library's body merging.
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include "pivot/robot_model/kinematics.h"
#include "pivot/robot_model/model.h"
#include "test_util.h"

namespace pivot::robot_model {
namespace {

using testing::RandomConfiguration;
using testing::RandomVelocity;
using testing::RotationDifference;

const Model& TheModel() {
  static const Model model = LoadModel(DefaultUrdfPath());
  return model;
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

void ExpectLoadFails(const std::string& path, const std::string& expected_fragment) {
  try {
    LoadModel(path);
    ADD_FAILURE() << "loading " << path << " should have thrown";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(expected_fragment), std::string::npos) << what;
    EXPECT_NE(what.find(path), std::string::npos) << "message should name the file: " << what;
  }
}

TEST(RobotModel, JointsInHrp2OrderWithPlausibleLimits) {
  const Model& m = TheModel();
  ASSERT_EQ(m.num_bodies(), 31);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(m.joint_name(j), kJointNames[j]);
    EXPECT_EQ(m.JointIndex(kJointNames[j]), j);
    const JointLimits& l = m.limits(j);
    EXPECT_LT(l.lower, l.upper) << kJointNames[j];
    EXPECT_GE(l.velocity, 3.0) << kJointNames[j];
    EXPECT_LE(l.velocity, 6.0) << kJointNames[j];
    EXPECT_GT(l.effort, 0.0) << kJointNames[j];
    EXPECT_EQ(m.bodies()[m.joint_body(j)].joint, j);
  }
  const JointVector hs = Model::HalfSitting();
  EXPECT_TRUE((hs.array() >= m.lower_limits().array()).all());
  EXPECT_TRUE((hs.array() <= m.upper_limits().array()).all());
  EXPECT_THROW(m.JointIndex("nope"), std::out_of_range);
}

TEST(RobotModel, TotalMassAndInertiasArePhysical) {
  const Model& m = TheModel();
  EXPECT_NEAR(m.total_mass(), 58.0, 1e-9);
  double sum = 0.0;
  for (const Body& b : m.bodies()) {
    sum += b.mass;
    EXPECT_GT(b.mass, 0.0) << b.name;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b.inertia);
    const Eigen::Vector3d e = es.eigenvalues();
    EXPECT_GT(e.minCoeff(), 0.0) << b.name;
    EXPECT_LE(e[2], e[0] + e[1] + 1e-12) << b.name << " violates the triangle inequality";
    EXPECT_LT((b.inertia - b.inertia.transpose()).norm(), 1e-15) << b.name;
  }
  EXPECT_NEAR(sum, 58.0, 1e-9);
}

TEST(RobotModel, AllContractFramesExist) {
  const Model& m = TheModel();
  for (const char* f : {"waist", "r_sole", "l_sole", "r_ankle_ft", "l_ankle_ft", "r_wrist_ft",
                        "l_wrist_ft", "r_hand_contact", "l_hand_contact", "chest", "head"}) {
    EXPECT_GE(m.FindFrame(f), 0) << f;
  }
  EXPECT_EQ(m.frames()[m.FrameIndex("waist")].body, 0);
  EXPECT_EQ(m.FindFrame("no_such_frame"), -1);
  EXPECT_THROW(m.FrameIndex("no_such_frame"), std::out_of_range);
  // Every URDF link is a frame.
  urdf::ModelInterfaceSharedPtr u = urdf::parseURDFFile(DefaultUrdfPath());
  ASSERT_TRUE(u);
  EXPECT_EQ(static_cast<size_t>(m.num_frames()), u->links_.size());
  for (const auto& kv : u->links_) EXPECT_GE(m.FindFrame(kv.first), 0) << kv.first;
}

// Highest and lowest point of all collision solids in world coordinates.
std::pair<double, double> ZExtent(const Model& m, const Data& d) {
  double lo = 1e9, hi = -1e9;
  for (const CollisionShape& s : m.collision_shapes()) {
    const Eigen::Isometry3d x = d.body_pose[s.body] * s.placement;
    Eigen::Vector3d half;
    if (s.type == CollisionShape::Type::kBox) {
      half = 0.5 * s.size;
    } else if (s.type == CollisionShape::Type::kCylinder) {
      half = Eigen::Vector3d(s.size[0], s.size[0], 0.5 * s.size[1]);
    } else {
      half = Eigen::Vector3d::Constant(s.size[0]);
    }
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner((c & 1 ? 1 : -1) * half.x(), (c & 2 ? 1 : -1) * half.y(),
                                   (c & 4 ? 1 : -1) * half.z());
      const double z = (x * corner).z();
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  return {lo, hi};
}

TEST(RobotModel, StandingStraightIs154mTall) {
  const Model& m = TheModel();
  const ConfigVector q = StandingConfiguration(m, JointVector::Zero());
  Data d(m);
  ForwardKinematics(m, q, &d);
  const auto [lo, hi] = ZExtent(m, d);
  EXPECT_NEAR(lo, 0.0, 1e-9);
  EXPECT_NEAR(hi, 1.54, 1e-9);
  EXPECT_NEAR(q[2], 0.705, 1e-9);  // 0.105 + 0.30 + 0.30
}

TEST(RobotModel, HalfSittingWaistHeightAndFlatSoles) {
  const Model& m = TheModel();
  const ConfigVector q = StandingConfiguration(m, Model::HalfSitting());
  Data d(m);
  ForwardKinematics(m, q, &d);
  EXPECT_NEAR(q[2], 0.649, 0.005);
  for (const char* s : {"r_sole", "l_sole"}) {
    const Eigen::Isometry3d& x = FramePose(m, d, m.FrameIndex(s));
    EXPECT_NEAR(x.translation().z(), 0.0, 1e-12) << s;
    // sum of pitch angles is zero: flat foot to ~1e-4 rad
    EXPECT_LT(RotationDifference(x.linear(), Eigen::Matrix3d::Identity()).norm(), 1e-3) << s;
  }
  const double dy = FramePose(m, d, m.FrameIndex("l_sole")).translation().y() -
                    FramePose(m, d, m.FrameIndex("r_sole")).translation().y();
  EXPECT_NEAR(dy, 0.12, 1e-9);
  // The CoM is over the feet in half-sitting (well inside the 0.2172 m sole length).
  EXPECT_LT(std::abs(d.com.x()), 0.05);
  EXPECT_NEAR(d.com.y(), 0.0, 1e-9);
  EXPECT_NEAR(d.mass, 58.0, 1e-9);
}

TEST(RobotModel, FrameJacobiansMatchFiniteDifferences) {
  const Model& m = TheModel();
  Data d(m), dp(m), dm(m);
  std::mt19937 rng(7);
  Matrix6x36 J;
  const double eps = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    const ConfigVector q = RandomConfiguration(m, &rng);
    ForwardKinematics(m, q, &d);
    Eigen::Matrix<double, 6 * 64, kNv> numeric;  // frames x 6 rows
    ASSERT_LE(m.num_frames(), 64);
    for (int k = 0; k < kNv; ++k) {
      VelocityVector e = VelocityVector::Zero();
      e[k] = 1.0;
      ConfigVector qp, qm;
      Integrate(q, e, eps, &qp);
      Integrate(q, e, -eps, &qm);
      ForwardKinematics(m, qp, &dp);
      ForwardKinematics(m, qm, &dm);
      for (int f = 0; f < m.num_frames(); ++f) {
        numeric.block<3, 1>(6 * f, k) =
            (dp.frame_pose[f].translation() - dm.frame_pose[f].translation()) / (2 * eps);
        numeric.block<3, 1>(6 * f + 3, k) =
            RotationDifference(dp.frame_pose[f].linear(), dm.frame_pose[f].linear()) / (2 * eps);
      }
    }
    for (int f = 0; f < m.num_frames(); ++f) {
      FrameJacobian(m, d, f, &J);
      const double err = (J - numeric.block<6, kNv>(6 * f, 0)).cwiseAbs().maxCoeff();
      EXPECT_LT(err, 1e-6) << "frame " << m.frames()[f].name << " trial " << trial;
    }
  }
}

// Mass-weighted sum of the URDF links' CoMs, using only urdfdom and frame poses.
Eigen::Vector3d DirectCom(const Model& m, const Data& d, const urdf::ModelInterface& u,
                          double* mass) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  *mass = 0.0;
  for (const auto& kv : u.links_) {
    if (!kv.second->inertial) continue;
    const urdf::Pose& o = kv.second->inertial->origin;
    const Eigen::Vector3d c =
        FramePose(m, d, m.FrameIndex(kv.first)) * Eigen::Vector3d(o.position.x, o.position.y,
                                                                  o.position.z);
    sum += kv.second->inertial->mass * c;
    *mass += kv.second->inertial->mass;
  }
  return sum / *mass;
}

TEST(RobotModel, CenterOfMassMatchesDirectSum) {
  const Model& m = TheModel();
  urdf::ModelInterfaceSharedPtr u = urdf::parseURDFFile(DefaultUrdfPath());
  ASSERT_TRUE(u);
  Data d(m);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    ForwardKinematics(m, RandomConfiguration(m, &rng), &d);
    double mass = 0.0;
    const Eigen::Vector3d direct = DirectCom(m, d, *u, &mass);
    EXPECT_NEAR(mass, 58.0, 1e-9);
    EXPECT_LT((CenterOfMass(m, d) - direct).norm(), 1e-12);
  }
}

TEST(RobotModel, ComJacobianMatchesFiniteDifferences) {
  const Model& m = TheModel();
  Data d(m), dp(m), dm(m);
  std::mt19937 rng(13);
  Matrix3x36 J;
  const double eps = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const ConfigVector q = RandomConfiguration(m, &rng);
    ForwardKinematics(m, q, &d);
    ComJacobian(m, d, &J);
    for (int k = 0; k < kNv; ++k) {
      VelocityVector e = VelocityVector::Zero();
      e[k] = 1.0;
      ConfigVector qp, qm;
      Integrate(q, e, eps, &qp);
      Integrate(q, e, -eps, &qm);
      ForwardKinematics(m, qp, &dp);
      ForwardKinematics(m, qm, &dm);
      const Eigen::Vector3d num = (dp.com - dm.com) / (2 * eps);
      EXPECT_LT((J.col(k) - num).cwiseAbs().maxCoeff(), 1e-6) << "column " << k;
    }
  }
}

TEST(RobotModel, CentroidalMomentumMatrixMatchesLinkMomenta) {
  const Model& m = TheModel();
  urdf::ModelInterfaceSharedPtr u = urdf::parseURDFFile(DefaultUrdfPath());
  ASSERT_TRUE(u);
  Data d(m), dp(m), dm(m);
  std::mt19937 rng(17);
  Matrix6x36 A;
  Matrix3x36 Jc;
  const double eps = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const ConfigVector q = RandomConfiguration(m, &rng);
    const VelocityVector v = RandomVelocity(&rng);
    ForwardKinematics(m, q, &d);
    CentroidalMomentumMatrix(m, d, &A);
    ComJacobian(m, d, &Jc);
    EXPECT_LT((A.topRows<3>() - 58.0 * Jc).cwiseAbs().maxCoeff(), 1e-12);

    // Momenta from each URDF link's velocity, by central differences along v.
    ConfigVector qp, qm;
    Integrate(q, v, eps, &qp);
    Integrate(q, v, -eps, &qm);
    ForwardKinematics(m, qp, &dp);
    ForwardKinematics(m, qm, &dm);
    Eigen::Vector3d P = Eigen::Vector3d::Zero(), L = Eigen::Vector3d::Zero();
    for (const auto& kv : u->links_) {
      if (!kv.second->inertial) continue;
      const urdf::Inertial& in = *kv.second->inertial;
      const int f = m.FrameIndex(kv.first);
      const Eigen::Vector3d c_local(in.origin.position.x, in.origin.position.y,
                                    in.origin.position.z);
      const Eigen::Vector3d c = d.frame_pose[f] * c_local;
      const Eigen::Vector3d cdot =
          (dp.frame_pose[f] * c_local - dm.frame_pose[f] * c_local) / (2 * eps);
      const Eigen::Vector3d w =
          RotationDifference(dp.frame_pose[f].linear(), dm.frame_pose[f].linear()) / (2 * eps);
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Eigen::Matrix3d Ro =
          Eigen::Quaterniond(in.origin.rotation.w, in.origin.rotation.x, in.origin.rotation.y,
                             in.origin.rotation.z).toRotationMatrix();
      const Eigen::Matrix3d R = d.frame_pose[f].linear() * Ro;
      P += in.mass * cdot;
      L += in.mass * (c - d.com).cross(cdot) + R * I * R.transpose() * w;
    }
    const Eigen::Matrix<double, 6, 1> h = A * v;
    EXPECT_LT((h.head<3>() - P).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
    EXPECT_LT((h.tail<3>() - L).cwiseAbs().maxCoeff(), 1e-6) << "trial " << trial;
  }
}

TEST(RobotModel, IntegrateKeepsUnitQuaternion) {
  std::mt19937 rng(3);
  const Model& m = TheModel();
  ConfigVector q = RandomConfiguration(m, &rng);
  for (int i = 0; i < 100; ++i) Integrate(q, RandomVelocity(&rng), 0.05, &q);
  EXPECT_NEAR(q.segment<4>(3).norm(), 1.0, 1e-12);
}

TEST(RobotModel, BadFilesThrowClearErrors) {
  ExpectLoadFails(::testing::TempDir() + "/does_not_exist.urdf", "cannot open");
  ExpectLoadFails(WriteTemp("malformed.urdf", "<robot name='x'><link name='waist'>"), "XML");

  const std::string good = ReadFile(DefaultUrdfPath());
  ASSERT_FALSE(good.empty());
  auto replace_once = [](std::string s, const std::string& a, const std::string& b) {
    const size_t at = s.find(a);
    EXPECT_NE(at, std::string::npos) << a;
    return at == std::string::npos ? s : s.replace(at, a.size(), b);
  };
  // Swap the names (and hence the declaration order) of two joints.
  std::string swapped = replace_once(good, "name=\"rhy\"", "name=\"TMP\"");
  swapped = replace_once(swapped, "name=\"rhr\"", "name=\"rhy\"");
  swapped = replace_once(swapped, "name=\"TMP\"", "name=\"rhr\"");
  ExpectLoadFails(WriteTemp("swapped.urdf", swapped), "joint order mismatch");
  ExpectLoadFails(WriteTemp("renamed.urdf", replace_once(good, "name=\"lh\"", "name=\"lhand\"")),
                  "not an HRP-2 joint name");
  ExpectLoadFails(WriteTemp("fixed.urdf", replace_once(good, "<joint name=\"lh\" type=\"revolute\"",
                                                        "<joint name=\"lh\" type=\"fixed\"")),
                  "expected 30 moving joints");
  ExpectLoadFails(
      WriteTemp("prismatic.urdf", replace_once(good, "<joint name=\"tp\" type=\"revolute\"",
                                               "<joint name=\"tp\" type=\"prismatic\"")),
      "revolute");
}

}  // namespace
}  // namespace pivot::robot_model
