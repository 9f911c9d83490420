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

TEST(EstimationEstimator, PaperSequenceIdentifiesMassComAndGrasp) {
  synthetic::Config cfg;
  const std::vector<Sample> samples = synthetic::Generate(cfg);
  Estimator est(cfg.model, EstimatorOptions());
  const EstimateSummary s = RunAll(&est, samples);
  Print("paper", s, cfg.truth);
  ASSERT_EQ(s.status, EstimateStatus::kOk) << s.message;
  ASSERT_TRUE(s.covariance_available);
  EXPECT_NEAR(s.estimate.mass, cfg.truth.mass, 0.05 * cfg.truth.mass);
  EXPECT_LT((s.estimate.com - cfg.truth.com).head<2>().norm(), 0.01);
  EXPECT_TRUE(s.excited.mass);
  EXPECT_TRUE(s.excited.ComHorizontal());
  for (int h = 0; h < 2; ++h) {
    EXPECT_LT((s.estimate.grasp[h].contact_point - cfg.truth.grasp[h].contact_point).norm(), 0.003);
    EXPECT_LT((s.estimate.grasp[h].rotation - cfg.truth.grasp[h].rotation).norm(), 0.005);
  }
}

}  // namespace
}  // namespace pivot::estimation
