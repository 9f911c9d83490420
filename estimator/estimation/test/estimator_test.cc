// Estimator tests on synthetic pivot data generated from rigid-body truth (synthetic.h).
#include "pivot/estimation/estimator.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>

#include "synthetic.h"

namespace pivot::estimation {
namespace {

// Feeds all samples, updating at 10 Hz of sample time (every 20 samples of 5 ms).
EstimateSummary RunAll(Estimator* est, const std::vector<Sample>& samples, int update_every = 20) {
  EstimateSummary last;
  int n = 0;
  for (const Sample& s : samples) {
    std::string why;
    EXPECT_TRUE(est->AddSample(s, &why)) << why;
    if (++n % update_every == 0) last = est->Update();
  }
  return est->Update();
}

void Print(const char* name, const EstimateSummary& s, const ObjectParameters& truth) {
  std::printf("[%s] %s\n", name, s.BriefReport().c_str());
  std::printf("  mass %.4f (truth %.4f, std %.4f)  com (%.4f %.4f %.4f) truth (%.4f %.4f %.4f) "
              "std (%.4f %.4f %.4f)\n",
              s.estimate.mass, truth.mass, s.std.mass, s.estimate.com.x(), s.estimate.com.y(),
              s.estimate.com.z(), truth.com.x(), truth.com.y(), truth.com.z(), s.std.com.x(),
              s.std.com.y(), s.std.com.z());
  for (int h = 0; h < 2; ++h) {
    const GraspOffset& g = s.estimate.grasp[h];
    const GraspOffset& t = truth.grasp[h];
    std::printf("  %s contact err (mm) %.2f %.2f %.2f rot err (mrad) %.2f %.2f %.2f std mm %.2f "
                "%.2f %.2f mrad %.2f %.2f %.2f\n",
                HandName(static_cast<Hand>(h)), 1e3 * (g.contact_point - t.contact_point).x(),
                1e3 * (g.contact_point - t.contact_point).y(),
                1e3 * (g.contact_point - t.contact_point).z(), 1e3 * (g.rotation - t.rotation).x(),
                1e3 * (g.rotation - t.rotation).y(), 1e3 * (g.rotation - t.rotation).z(),
                1e3 * s.std.grasp[h][0], 1e3 * s.std.grasp[h][1], 1e3 * s.std.grasp[h][2],
                1e3 * s.std.grasp[h][3], 1e3 * s.std.grasp[h][4], 1e3 * s.std.grasp[h][5]);
  }
}

EstimatorOptions TestOptions() {
  EstimatorOptions o;
  o.covariance_every_n_updates = 1;  // so the final summary's covariance is fresh
  return o;
}

void ExpectAccurate(const EstimateSummary& s, const ObjectParameters& truth, double mass_tol,
                    double grasp_tol_m) {
  ASSERT_EQ(s.status, EstimateStatus::kOk) << s.message;
  ASSERT_TRUE(s.covariance_available);
  EXPECT_NEAR(s.estimate.mass, truth.mass, mass_tol * truth.mass);
  EXPECT_LT((s.estimate.com - truth.com).head<2>().norm(), 0.01);
  for (int h = 0; h < 2; ++h) {
    EXPECT_LT((s.estimate.grasp[h].contact_point - truth.grasp[h].contact_point).norm(),
              grasp_tol_m);
    EXPECT_LT((s.estimate.grasp[h].rotation - truth.grasp[h].rotation).norm(), 0.0175);  // 1 deg
  }
}

// Table 2 sequence (both near vertices), 1 s rest before and after, force noise 1.5 N, pose
// noise 1 mm / 1 mrad. Everything is identified and excited.
TEST(EstimationEstimator, PaperSequenceIdentifiesMassComAndGrasp) {
  synthetic::Config cfg;
  const std::vector<Sample> samples = synthetic::Generate(cfg);
  Estimator est(cfg.model, TestOptions());
  const EstimateSummary s = RunAll(&est, samples);
  Print("paper", s, cfg.truth);
  ExpectAccurate(s, cfg.truth, 0.05, 0.003);
  EXPECT_TRUE(s.excited.mass);
  EXPECT_TRUE(s.excited.ComHorizontal());
  EXPECT_TRUE(s.excited.AllGrasp());
  EXPECT_GT(s.std.mass, 0.0);
  EXPECT_TRUE(std::isfinite(s.std.com.z()));
  // The reported std is honest: the error is within a few sigma.
  EXPECT_LT(std::abs(s.estimate.mass - cfg.truth.mass), 4.0 * s.std.mass);
  EXPECT_LT(s.residual_rms, 2.0);
  EXPECT_GT(s.marginalized_samples, 0);
}

// Exact data: the estimate is the truth (no model error in the residuals).
TEST(EstimationEstimator, NoiseFreeDataGiveTheTruth) {
  synthetic::Config cfg;
  cfg.force_std_n = 0.0;
  cfg.torque_std_nm = 0.0;
  cfg.position_std_m = 0.0;
  cfg.rotation_std_rad = 0.0;
  Estimator est(cfg.model, TestOptions());
  const EstimateSummary s = RunAll(&est, synthetic::Generate(cfg));
  Print("noise-free", s, cfg.truth);
  EXPECT_NEAR(s.estimate.mass, cfg.truth.mass, 1e-3 * cfg.truth.mass);
  EXPECT_LT((s.estimate.com - cfg.truth.com).norm(), 1e-3);
}

TEST(EstimationEstimator, OtherSeedsAndUnlabelledVertex) {
  for (uint32_t seed : {2u, 3u}) {
    synthetic::Config cfg;
    cfg.seed = seed;
    cfg.give_vertex = seed == 3u;  // seed 2: the estimator infers nu (lowest vertex) itself
    Estimator est(cfg.model, TestOptions());
    const EstimateSummary s = RunAll(&est, synthetic::Generate(cfg));
    Print(seed == 2u ? "seed2-unlabelled" : "seed3", s, cfg.truth);
    ExpectAccurate(s, cfg.truth, 0.05, 0.003);
    EXPECT_TRUE(s.excited.ComHorizontal());
    // Unlabelled, the nearly flat start of each incline is not used (vertex not yet clear), so
    // the mass std is larger; it is still honest.
    if (cfg.give_vertex) {
      EXPECT_TRUE(s.excited.mass);
    }
    EXPECT_LT(std::abs(s.estimate.mass - cfg.truth.mass), 4.0 * s.std.mass);
  }
}

// A heavier box with the CoM off-centre and grasps 3 cm off the nominal points.
TEST(EstimationEstimator, HeavyOffCentreBoxAndOffsetGrasp) {
  synthetic::Config cfg;
  cfg.truth.mass = 6.0;
  cfg.truth.com = Eigen::Vector3d(0.03, 0.04, 0.55);
  cfg.truth.grasp[kRight].contact_point += Eigen::Vector3d(0.03, 0.0, -0.02);
  cfg.truth.grasp[kLeft].contact_point += Eigen::Vector3d(0.02, 0.0, 0.03);
  Estimator est(cfg.model, TestOptions());  // nominal: 3 kg, centred, nominal grasp
  const EstimateSummary s = RunAll(&est, synthetic::Generate(cfg));
  Print("heavy", s, cfg.truth);
  ExpectAccurate(s, cfg.truth, 0.05, 0.005);
  EXPECT_TRUE(s.excited.mass);
  EXPECT_TRUE(s.excited.ComHorizontal());
}

// At rest the floor carries an unknown share of the weight anywhere in the footprint, so the
// hand wrenches say nothing about M or the CoM, even though the hands lift 5 N each here. The
// bottom face on the floor fixes the grasp height and the two tilts of each grasp; the grasp
// position along the face and the yaw are not excited. Unexcited parameters stay at the prior.
TEST(EstimationEstimator, RestingOnlyExcitesGraspHeightAndTiltOnly) {
  synthetic::Config cfg;
  cfg.steps.clear();
  cfg.rest_before_s = 3.0;
  cfg.rest_after_s = 0.0;
  Estimator est(cfg.model, TestOptions());
  const EstimateSummary s = RunAll(&est, synthetic::Generate(cfg));
  Print("resting", s, cfg.truth);
  ASSERT_EQ(s.status, EstimateStatus::kOk) << s.message;
  ASSERT_TRUE(s.covariance_available);
  EXPECT_FALSE(s.excited.mass);
  EXPECT_FALSE(s.excited.com[0]);
  EXPECT_FALSE(s.excited.com[1]);
  EXPECT_FALSE(s.excited.com[2]);
  EXPECT_NEAR(s.estimate.mass, cfg.model.nominal_mass, 1e-6);
  EXPECT_LT((s.estimate.com - cfg.model.NominalCom()).norm(), 1e-6);
  for (int h = 0; h < 2; ++h) {
    EXPECT_FALSE(s.excited.grasp[h][0]) << "contact x";
    EXPECT_FALSE(s.excited.grasp[h][1]) << "contact y";
    EXPECT_TRUE(s.excited.grasp[h][2]) << "contact z (height)";
    EXPECT_TRUE(s.excited.grasp[h][3]) << "tilt about x";
    EXPECT_TRUE(s.excited.grasp[h][4]) << "tilt about y";
    EXPECT_FALSE(s.excited.grasp[h][5]) << "yaw";
    EXPECT_NEAR(s.estimate.grasp[h].contact_point.z(), cfg.truth.grasp[h].contact_point.z(), 0.001);
  }
}

// Pivoting on one vertex only gives the first moment M (p_g - v) about it (3 numbers), not M
// and p_g apart: M stays unexcited until a second vertex (or a lift) is seen.
TEST(EstimationEstimator, OneVertexDoesNotSeparateMassFromCom) {
  synthetic::Config cfg;
  cfg.steps.resize(3);  // incline, rotate, incline back on near_right
  Estimator est(cfg.model, TestOptions());
  const EstimateSummary s = RunAll(&est, synthetic::Generate(cfg));
  Print("one-vertex", s, cfg.truth);
  ASSERT_EQ(s.status, EstimateStatus::kOk);
  ASSERT_TRUE(s.covariance_available);
  EXPECT_FALSE(s.excited.mass);
  EXPECT_GT(s.std.mass, 0.1);
}

// Lifted box (free phase): force balance gives M directly, moments about the CoM give p_g.
// 3 s of a box lifted 5 cm (synthetic::Config::lifted), no pivots.
synthetic::Config LiftedBox() {
  synthetic::Config cfg;
  cfg.lifted = true;
  cfg.steps.clear();
  cfg.rest_before_s = 3.0;
  cfg.rest_after_s = 0.0;
  return cfg;
}

TEST(EstimationEstimator, LiftedBoxGivesMassDirectly) {
  const synthetic::Config cfg = LiftedBox();
  Estimator est(cfg.model, TestOptions());
  const EstimateSummary s = RunAll(&est, synthetic::Generate(cfg));
  Print("lifted", s, cfg.truth);
  ASSERT_EQ(s.status, EstimateStatus::kOk);
  EXPECT_NEAR(s.estimate.mass, cfg.truth.mass, 0.03 * cfg.truth.mass);
  EXPECT_TRUE(s.excited.mass);
}

// The Bullet paper scene's pivots carry the box off its vertex (pivot_estimator README). A box
// lifted 5 cm and labelled "rotating on near_right" the whole time: the pivot model (vertex on
// the floor) does not fit it; with lifted_vertex_height_m the samples whose lowest vertex is
// above that height are taken as free ones, and the force balance gives the mass.
TEST(EstimationEstimator, LiftedVertexHeightTakesLiftedPivotSamplesAsFree) {
  const synthetic::Config cfg = LiftedBox();
  std::vector<Sample> samples = synthetic::Generate(cfg);
  for (Sample& x : samples) {
    x.phase = Phase::kRotating;
    x.vertex = Vertex::kNearRight;
  }
  EstimatorOptions o = TestOptions();
  Estimator pivot_model(cfg.model, o);
  const EstimateSummary p = RunAll(&pivot_model, samples);
  o.lifted_vertex_height_m = 0.005;
  Estimator lifted(cfg.model, o);
  const EstimateSummary l = RunAll(&lifted, samples);
  Print("labelled pivot, pivot model", p, cfg.truth);
  Print("labelled pivot, lifted ones free", l, cfg.truth);
  ASSERT_EQ(l.status, EstimateStatus::kOk);
  EXPECT_NEAR(l.estimate.mass, cfg.truth.mass, 0.03 * cfg.truth.mass);
  EXPECT_TRUE(l.excited.mass);
  EXPECT_LT(l.residual_rms, 0.5 * p.residual_rms);
}

// Gross force outliers on 3% of the samples (80 N, below the spike gate): the robust loss keeps
// the estimate within the same bounds.
TEST(EstimationEstimator, RobustToForceOutliers) {
  synthetic::Config cfg;
  cfg.outlier_fraction = 0.03;
  cfg.seed = 4;
  Estimator est(cfg.model, TestOptions());
  const EstimateSummary s = RunAll(&est, synthetic::Generate(cfg));
  Print("outliers", s, cfg.truth);
  ExpectAccurate(s, cfg.truth, 0.05, 0.003);
}

TEST(EstimationEstimator, BadInputsAreRejectedWithoutEffect) {
  synthetic::Config cfg;
  const std::vector<Sample> samples = synthetic::Generate(cfg);
  Estimator est(cfg.model, TestOptions());
  const EstimateSummary empty = est.Update();
  EXPECT_EQ(empty.status, EstimateStatus::kEmptyWindow);
  EXPECT_FALSE(empty.message.empty());
  EXPECT_FALSE(empty.covariance_available);
  EXPECT_FALSE(empty.excited.mass);
  EXPECT_DOUBLE_EQ(empty.estimate.mass, cfg.model.nominal_mass);

  Estimator clean(cfg.model, TestOptions());
  int bad = 0;
  for (size_t k = 0; k < samples.size(); ++k) {
    std::string why;
    ASSERT_TRUE(est.AddSample(samples[k], &why)) << why;
    ASSERT_TRUE(clean.AddSample(samples[k], &why)) << why;
    if (k % 97 == 5) {
      Sample b = samples[k];
      b.t += 1e-4;
      switch ((k / 97) % 5) {
        case 0: b.hand[kRight].force.x() = std::numeric_limits<double>::quiet_NaN(); break;
        case 1: b.hand[kLeft].position.z() = std::numeric_limits<double>::infinity(); break;
        case 2: b.hand[kRight].force.z() += 2000.0; break;          // spike
        case 3: b.hand[kLeft].orientation.coeffs() *= 1.5; break;   // not unit
        case 4: b.t = samples[k].t - 0.01; break;                    // back in time
      }
      EXPECT_FALSE(est.AddSample(b, &why));
      EXPECT_FALSE(why.empty());
      ++bad;
    }
    if (k % 20 == 19) {
      const EstimateSummary a = est.Update();
      const EstimateSummary c = clean.Update();
      ASSERT_EQ(a.status, c.status);
      // Rejected samples change nothing: the two estimators agree exactly.
      ASSERT_EQ(a.estimate.mass, c.estimate.mass) << "k=" << k;
      ASSERT_EQ(a.estimate.com, c.estimate.com);
    }
  }
  EXPECT_EQ(est.rejected_samples(), bad);
  std::string why;
  Sample nan_time = samples.back();
  nan_time.t = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(est.AddSample(nan_time, &why));
  EXPECT_NE(why.find("time"), std::string::npos) << why;

  est.Reset();
  EXPECT_EQ(est.window_samples(), 0);
  EXPECT_EQ(est.Update().status, EstimateStatus::kEmptyWindow);
  EXPECT_DOUBLE_EQ(est.estimate().mass, cfg.model.nominal_mass);
}

// The window slides (bounded size) and the marginal prior keeps what left it: without
// marginalisation, the last 2 s (rest, incline back) no longer determine M.
TEST(EstimationEstimator, WindowSlidesAndMarginalisationKeepsInformation) {
  synthetic::Config cfg;
  const std::vector<Sample> samples = synthetic::Generate(cfg);
  EstimatorOptions o = TestOptions();
  o.marginalize = false;
  Estimator forgetful(cfg.model, o);
  Estimator est(cfg.model, TestOptions());
  int max_window = 0;
  for (size_t k = 0; k < samples.size(); ++k) {
    ASSERT_TRUE(est.AddSample(samples[k]));
    ASSERT_TRUE(forgetful.AddSample(samples[k]));
    max_window = std::max(max_window, est.window_samples());
    if (k % 20 == 19) {
      est.Update();
      forgetful.Update();
    }
  }
  const int per_window = static_cast<int>(o.window_duration_s / (0.005 * o.decimation)) + 1;
  EXPECT_LE(max_window, per_window);
  EXPECT_GE(max_window, per_window - 1);
  const EstimateSummary a = est.Update();
  const EstimateSummary b = forgetful.Update();
  Print("forgetful", b, cfg.truth);
  EXPECT_TRUE(a.excited.mass);
  EXPECT_FALSE(b.excited.mass);
  EXPECT_EQ(b.marginalized_samples, 0);
  EXPECT_LE(a.window_end_t - a.window_start_t, o.window_duration_s + 1e-9);
}

// Consecutive samples of one contact state are averaged in groups of `decimation`; a change of
// phase closes the open group early, so no group mixes a resting box with a pivoting one.
TEST(EstimationEstimator, SamplesAreAveragedInGroupsOfOneContactState) {
  synthetic::Config cfg;
  const std::vector<Sample> base = synthetic::Generate(cfg);
  EstimatorOptions o = TestOptions();
  ASSERT_EQ(o.decimation, 4);
  Estimator est(cfg.model, o);
  // 7 resting samples (a full group, then 3), then 5 inclined on a labelled vertex (a full
  // group and one left open).
  for (int k = 0; k < 12; ++k) {
    Sample s = base[static_cast<size_t>(k)];
    s.t = 0.005 * k;
    s.phase = k < 7 ? Phase::kResting : Phase::kInclined;
    if (k >= 7) s.vertex = Vertex::kNearRight;
    std::string why;
    ASSERT_TRUE(est.AddSample(s, &why)) << why;
  }
  EXPECT_EQ(est.window_samples(), 3);
  const EstimateSummary sum = est.Update();
  // Window samples carry their group's mean time: (0 + 5 + 10 + 15) / 4 ms first, the inclined
  // group (35 ... 50 ms) last.
  EXPECT_NEAR(sum.window_start_t, 0.0075, 1e-12);
  EXPECT_NEAR(sum.window_end_t, 0.0425, 1e-12);
  EXPECT_EQ(sum.window_samples, 3);
}

// Three Table 2 cycles back to back (36 s, ~1800 samples folded into the marginal prior): the
// estimate stays accurate and the std keeps shrinking instead of the prior turning inconsistent.
TEST(EstimationEstimator, LongRunStaysAccurate) {
  synthetic::Config cfg;
  cfg.seed = 7;
  const std::vector<Sample> one = synthetic::Generate(cfg);
  std::vector<Sample> samples;
  const double period = one.back().t + cfg.dt;
  for (int loop = 0; loop < 3; ++loop) {
    cfg.seed = 7 + loop;
    for (Sample s : synthetic::Generate(cfg)) {
      s.t += loop * period;
      samples.push_back(s);
    }
  }
  Estimator est(cfg.model, TestOptions());
  EstimateSummary first_cycle;
  int n = 0;
  for (const Sample& s : samples) {
    ASSERT_TRUE(est.AddSample(s));
    if (++n % 20 == 0) {
      const EstimateSummary u = est.Update();
      if (n == static_cast<int>(one.size())) first_cycle = u;
    }
  }
  const EstimateSummary s = est.Update();
  Print("long-run", s, cfg.truth);
  ExpectAccurate(s, cfg.truth, 0.03, 0.003);
  EXPECT_TRUE(s.excited.mass);
  EXPECT_LT(s.std.mass, first_cycle.std.mass);
  EXPECT_LT(std::abs(s.estimate.mass - cfg.truth.mass), 4.0 * s.std.mass);
}

// Other losses and an unknown-phase stretch (only grasp consistency) run and stay sane.
TEST(EstimationEstimator, LossVariantsAndUnknownPhase) {
  synthetic::Config cfg;
  std::vector<Sample> samples = synthetic::Generate(cfg);
  for (Sample& s : samples) {
    if (s.t < 0.5) s.phase = Phase::kUnknown;
  }
  for (LossType loss : {LossType::kCauchy, LossType::kNone}) {
    EstimatorOptions o = TestOptions();
    o.loss = loss;
    Estimator est(cfg.model, o);
    const EstimateSummary s = RunAll(&est, samples);
    Print(loss == LossType::kCauchy ? "cauchy" : "no-loss", s, cfg.truth);
    ExpectAccurate(s, cfg.truth, 0.05, 0.003);
  }
}

// Same stream, same estimates (replay determinism).
TEST(EstimationEstimator, Deterministic) {
  synthetic::Config cfg;
  cfg.steps.resize(3);
  const std::vector<Sample> samples = synthetic::Generate(cfg);
  Estimator a(cfg.model, TestOptions()), b(cfg.model, TestOptions());
  const EstimateSummary sa = RunAll(&a, samples), sb = RunAll(&b, samples);
  EXPECT_EQ(sa.estimate.mass, sb.estimate.mass);
  EXPECT_EQ(sa.estimate.com, sb.estimate.com);
  EXPECT_EQ(sa.estimate.grasp[0].contact_point, sb.estimate.grasp[0].contact_point);
  EXPECT_EQ(sa.std.mass, sb.std.mass);
}

}  // namespace
}  // namespace pivot::estimation
