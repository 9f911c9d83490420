// Residual functors: gradient checks (ceres::GradientChecker) against numeric differentiation,
// zero residual at the truth of a synthetic sample, and the box-pose helpers.
#include "pivot/estimation/residuals.h"

#include <random>

#include <ceres/autodiff_cost_function.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "pivot/estimation/estimator.h"
#include "synthetic.h"

namespace pivot::estimation {
namespace {

HandData Hand(const EstimationModel& m, Hand h, const HandMeasurement& s) {
  HandData d;
  d.R_WH = s.orientation.normalized().toRotationMatrix();
  d.p_WH = s.position;
  d.R_BG = m.nominal_grasp_rotation[h];
  d.force = s.force;
  d.torque = s.torque;
  return d;
}

void Pack(const ObjectParameters& p, double* mass, double* com, double g[2][6]) {
  mass[0] = p.mass;
  for (int i = 0; i < 3; ++i) com[i] = p.mass * p.com[i];  // first moment h = M p_g
  for (int h = 0; h < 2; ++h) {
    for (int i = 0; i < 3; ++i) {
      g[h][i] = p.grasp[h].contact_point[i];
      g[h][3 + i] = p.grasp[h].rotation[i];
    }
  }
}

void ExpectGradientOk(const ceres::CostFunction& cost, std::vector<const double*> params) {
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = 1e-7;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, nd);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params.data(), 1e-6, &results)) << results.error_log;
}

class ResidualsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cfg_.force_std_n = 0.0;
    cfg_.torque_std_nm = 0.0;
    cfg_.position_std_m = 0.0;
    cfg_.rotation_std_rad = 0.0;
    samples_ = synthetic::Generate(cfg_);
    Pack(cfg_.truth, mass_, com_, grasp_);
    for (int i = 0; i < 4; ++i) {
      vertices_[i] = cfg_.model.BottomVertex(static_cast<Vertex>(i));
    }
  }
  // A sample in the middle of the first rotation (t = 1 + 1 + 1.5 s), pivoting on near_right.
  const Sample& Pivoting() const { return samples_[700]; }
  const Sample& Resting() const { return samples_[10]; }
  // nu in the world for a pivot sample (exact data: from the right hand at the truth).
  void Nu(const Sample& s, double nu[2]) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = s.hand[kRight].orientation.toRotationMatrix();
    T.translation() = s.hand[kRight].position;
    const Eigen::Vector3d v =
        BoxPoseFromHand(cfg_.model, kRight, T, cfg_.truth.grasp[kRight]) * vertices_[0];
    nu[0] = v.x();
    nu[1] = v.y();
  }
  synthetic::Config cfg_;
  std::vector<Sample> samples_;
  double mass_[1], com_[3], grasp_[2][6];
  std::array<Eigen::Vector3d, 4> vertices_;
};

TEST_F(ResidualsTest, ZeroAtTruthOnExactData) {
  const Sample& p = Pivoting();
  ASSERT_EQ(p.phase, Phase::kRotating);
  ASSERT_TRUE(p.vertex.has_value());
  ASSERT_EQ(*p.vertex, Vertex::kNearRight);
  const HandData r = Hand(cfg_.model, kRight, p.hand[kRight]);
  const HandData l = Hand(cfg_.model, kLeft, p.hand[kLeft]);
  double nu[2];
  Nu(p, nu);
  double res[9];
  PivotMomentResidual moment(r, l, 9.81, true, 1.0);
  ASSERT_TRUE(moment(mass_, com_, grasp_[0], nu, res));
  EXPECT_NEAR(res[0], 0.0, 1e-9);
  EXPECT_NEAR(res[1], 0.0, 1e-9);
  for (int h = 0; h < 2; ++h) {
    PivotPointResidual point(h == 0 ? r : l, vertices_[0], 0.001);
    ASSERT_TRUE(point(grasp_[h], nu, res));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(res[k], 0.0, 1e-9);
  }
  GraspConsistencyResidual cons(r, l, 0.001, 0.001);
  ASSERT_TRUE(cons(grasp_[0], grasp_[1], res));
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(res[k], 0.0, 1e-9);
  const Sample& s = Resting();
  ASSERT_EQ(s.phase, Phase::kResting);
  for (int h = 0; h < 2; ++h) {
    RestingFloorResidual rest(Hand(cfg_.model, static_cast<estimation::Hand>(h), s.hand[h]),
                              vertices_, 0.001);
    ASSERT_TRUE(rest(grasp_[h], res));
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(res[k], 0.0, 1e-9);
  }
  // A wrong mass breaks the moment balance by about the weight change times the lever arm.
  double heavier[1] = {mass_[0] + 1.0};
  ASSERT_TRUE(moment(heavier, com_, grasp_[0], nu, res));
  EXPECT_GT(std::hypot(res[0], res[1]), 1.0);
}

TEST_F(ResidualsTest, FreeBalanceZeroAtTruth) {
  synthetic::Config c = cfg_;
  c.lifted = true;
  const std::vector<Sample> lifted = synthetic::Generate(c);
  const Sample& s = lifted[300];
  ASSERT_EQ(s.phase, Phase::kFree);
  FreeBalanceResidual free(Hand(c.model, kRight, s.hand[kRight]), Hand(c.model, kLeft, s.hand[kLeft]),
                           9.81, true, 1.0, 1.0);
  double res[6];
  ASSERT_TRUE(free(mass_, com_, grasp_[0], res));
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(res[k], 0.0, 1e-8);
}

// The floor only pushes: a lift beyond the weight is a residual, one within it is none. The
// functor is smooth on either side of the bound (GradientChecker away from the kink).
TEST(UnilateralFloor, ZeroWithinTheWeightLinearBeyondIt) {
  HandData r, l;
  r.force = Eigen::Vector3d(3.0, 25.0, 16.0);
  l.force = Eigen::Vector3d(-3.0, -25.0, 14.0);  // 30 N of lift
  const UnilateralFloorResidual unilateral(r, l, 10.0, 2.0);
  double res[1];
  double heavy[1] = {3.5};  // 35 N weight: the floor carries 5 N
  ASSERT_TRUE(unilateral(heavy, res));
  EXPECT_EQ(res[0], 0.0);
  double light[1] = {2.5};  // 25 N: the hands would lift 5 N more than the box weighs
  ASSERT_TRUE(unilateral(light, res));
  EXPECT_NEAR(res[0], 2.5, 1e-12);  // 5 N / 2 N
  ExpectGradientOk(ceres::AutoDiffCostFunction<UnilateralFloorResidual, 1, 1>(
                       new UnilateralFloorResidual(r, l, 10.0, 2.0)),
                   {light});
  ExpectGradientOk(ceres::AutoDiffCostFunction<UnilateralFloorResidual, 1, 1>(
                       new UnilateralFloorResidual(r, l, 10.0, 2.0)),
                   {heavy});
}

TEST_F(ResidualsTest, GradientChecks) {
  // Probe away from the truth and away from zero rotation, with noisy data.
  synthetic::Config c = cfg_;
  c.force_std_n = 1.5;
  c.position_std_m = 0.001;
  c.rotation_std_rad = 0.001;
  const std::vector<Sample> noisy = synthetic::Generate(c);
  const Sample& p = noisy[700];
  const Sample& s = noisy[10];
  const HandData r = Hand(c.model, kRight, p.hand[kRight]);
  const HandData l = Hand(c.model, kLeft, p.hand[kLeft]);
  double mass[1] = {2.7}, com[3] = {0.03, -0.01, 0.55};
  double g[2][6];
  std::copy(grasp_[0], grasp_[0] + 6, g[0]);
  std::copy(grasp_[1], grasp_[1] + 6, g[1]);
  g[0][3] += 0.02;
  g[1][5] -= 0.03;
  g[0][0] += 0.005;
  double nu[2];
  Nu(p, nu);
  nu[0] += 0.003;

  ExpectGradientOk(ceres::AutoDiffCostFunction<PivotMomentResidual, 2, 1, 3, 6, 2>(
                       new PivotMomentResidual(r, l, 9.81, true, 1.0)),
                   {mass, com, g[0], nu});
  ExpectGradientOk(ceres::AutoDiffCostFunction<PivotPointResidual, 3, 6, 2>(
                       new PivotPointResidual(r, vertices_[0], 0.002)),
                   {g[0], nu});
  ExpectGradientOk(ceres::AutoDiffCostFunction<GraspConsistencyResidual, 9, 6, 6>(
                       new GraspConsistencyResidual(r, l, 0.002, 0.003)),
                   {g[0], g[1]});
  ExpectGradientOk(ceres::AutoDiffCostFunction<RestingFloorResidual, 4, 6>(
                       new RestingFloorResidual(Hand(c.model, kLeft, s.hand[kLeft]), vertices_, 0.002)),
                   {g[1]});
  ExpectGradientOk(ceres::AutoDiffCostFunction<FreeBalanceResidual, 6, 1, 3, 6>(
                       new FreeBalanceResidual(r, l, 9.81, true, 2.0, 1.0)),
                   {mass, com, g[0]});
  // At exactly zero rotation (the nominal start) the small-angle branch must be right too.
  double g0[6] = {0.0, -0.175, 0.62, 0.0, 0.0, 0.0};
  ExpectGradientOk(ceres::AutoDiffCostFunction<PivotPointResidual, 3, 6, 2>(
                       new PivotPointResidual(r, vertices_[0], 0.002)),
                   {g0, nu});
}

TEST(EstimationBoxPose, HandRoundTripAndFusion) {
  EstimationModel m;
  m.nominal_grasp_rotation[kLeft] =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // any convention
  const ObjectParameters truth = synthetic::PaperTruth(m);
  Eigen::Isometry3d T_WB = Eigen::Isometry3d::Identity();
  T_WB.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(0.08, Eigen::Vector3d(3, -1, 0).normalized()))
                      .toRotationMatrix();
  T_WB.translation() = Eigen::Vector3d(0.5, -0.1, 0.02);
  const Eigen::Isometry3d TR = HandPoseFromBox(m, kRight, T_WB, truth.grasp[kRight]);
  const Eigen::Isometry3d TL = HandPoseFromBox(m, kLeft, T_WB, truth.grasp[kLeft]);
  for (const Eigen::Isometry3d& T :
       {BoxPoseFromHand(m, kRight, TR, truth.grasp[kRight]),
        BoxPoseFromHand(m, kLeft, TL, truth.grasp[kLeft]), BoxPoseFromHands(m, TR, TL, truth.grasp)}) {
    EXPECT_LT((T.matrix() - T_WB.matrix()).norm(), 1e-12);
  }
  // With the nominal offsets the box pose is off by about the offsets (a few mm).
  const Eigen::Isometry3d nominal = BoxPoseFromHands(m, TR, TL, m.Nominal().grasp);
  EXPECT_GT((nominal.translation() - T_WB.translation()).norm(), 1e-3);
  EXPECT_LT((nominal.translation() - T_WB.translation()).norm(), 0.02);
  // Fusion is the midpoint: hands that disagree by a rotation about z give the half rotation.
  Eigen::Isometry3d TL2 = TL;
  TL2.linear() = TL.linear() * Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Isometry3d a = BoxPoseFromHand(m, kRight, TR, truth.grasp[kRight]);
  const Eigen::Isometry3d b = BoxPoseFromHand(m, kLeft, TL2, truth.grasp[kLeft]);
  const Eigen::Isometry3d f = BoxPoseFromHands(m, TR, TL2, truth.grasp);
  EXPECT_NEAR(Eigen::AngleAxisd(Eigen::Matrix3d(a.linear().transpose() * f.linear())).angle(), 0.01, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(Eigen::Matrix3d(f.linear().transpose() * b.linear())).angle(), 0.01, 1e-9);
}

TEST(EstimationOptions, IsValidNamesTheField) {
  std::string why;
  EXPECT_TRUE(EstimatorOptions().IsValid(&why)) << why;
  EstimatorOptions o;
  o.window_duration_s = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("window_duration_s"), std::string::npos) << why;
  o = EstimatorOptions();
  o.decimation = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("decimation"), std::string::npos) << why;
  o = EstimatorOptions();
  o.mass_excited_std_kg = 5.0;  // above the prior std: the prior alone would "excite" it
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("mass_excited_std_kg"), std::string::npos) << why;
  o = EstimatorOptions();
  o.moment_std_nm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("moment_std_nm"), std::string::npos) << why;
  EstimationModel m;
  EXPECT_TRUE(m.IsValid(&why)) << why;
  m.grasp_height = 2.0;
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_NE(why.find("grasp_height"), std::string::npos) << why;
  m = EstimationModel();
  m.nominal_grasp_rotation[kLeft] = 2.0 * Eigen::Matrix3d::Identity();
  EXPECT_FALSE(m.IsValid(&why));
  EXPECT_THROW(Estimator(m, EstimatorOptions()), std::invalid_argument);
}

}  // namespace
}  // namespace pivot::estimation
