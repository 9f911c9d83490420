// The pipeline on synthetic runs through the robot's kinematics: estimates, observability
// flags, rate, determinism (arrival order, late plan), reset on plan change, bad samples.
#include <gtest/gtest.h>

#include <cmath>

#include "pivot/pivot_estimator/pipeline.h"
#include "synthetic_run.h"

namespace pivot::pivot_estimator {
namespace {

using synthetic::RunConfig;
using synthetic::RunSynthesizer;
using synthetic::SyntheticSample;

const robot_model::Model& Robot() {
  static const robot_model::Model m = robot_model::LoadModel(robot_model::DefaultUrdfPath());
  return m;
}

struct SynthRun {
  RunConfig config;
  std::vector<SyntheticSample> samples;
  std::uint64_t pivot_start = 0, pivot_end = 0;
};

const SynthRun& PaperRun() {
  static const SynthRun run = [] {
    SynthRun r;
    RunSynthesizer synth(Robot(), r.config);
    SyntheticSample s;
    while (synth.Next(&s)) r.samples.push_back(s);
    r.pivot_start = synth.pivot_start_step();
    r.pivot_end = synth.pivot_end_step();
    return r;
  }();
  return run;
}

std::vector<EstimateOutput> Feed(EstimatorPipeline* p, const SynthRun& run, const PlanInfo& plan) {
  std::vector<EstimateOutput> out;
  p->AddPlan(plan, &out);
  for (const auto& s : run.samples) {
    p->AddState(s.state, &out);
    p->AddStatus(s.status, &out);
  }
  return out;
}

void ExpectSame(const std::vector<EstimateOutput>& a, const std::vector<EstimateOutput>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(a[i].step, b[i].step);
    EXPECT_EQ(a[i].stamp, b[i].stamp);
    EXPECT_EQ(a[i].plan_id, b[i].plan_id);
    EXPECT_EQ(a[i].valid, b[i].valid);
    EXPECT_EQ(a[i].params.mass, b[i].params.mass);
    EXPECT_EQ(a[i].params.com, b[i].params.com);
    for (int h = 0; h < 2; ++h) {
      EXPECT_EQ(a[i].params.grasp[h].contact_point, b[i].params.grasp[h].contact_point);
      EXPECT_EQ(a[i].params.grasp[h].rotation, b[i].params.grasp[h].rotation);
      EXPECT_EQ(a[i].grasp_observable[h], b[i].grasp_observable[h]);
    }
    // ceres::Covariance may differ in the last bits between two estimator instances (its
    // block ordering follows parameter-block addresses); everything else is bitwise equal.
    EXPECT_NEAR(a[i].std.mass, b[i].std.mass, 1e-9 * a[i].std.mass);
    EXPECT_LT((a[i].std.com - b[i].std.com).norm(), 1e-9 * a[i].std.com.norm());
    EXPECT_EQ(a[i].mass_observable, b[i].mass_observable);
    EXPECT_EQ(a[i].com_observable, b[i].com_observable);
    EXPECT_EQ(a[i].residual_rms, b[i].residual_rms);
    EXPECT_EQ(a[i].window_samples, b[i].window_samples);
    EXPECT_EQ(a[i].samples_rejected, b[i].samples_rejected);
    EXPECT_EQ(a[i].message, b[i].message);
  }
}

TEST(Pipeline, IdentifiesThePaperBoxFromASyntheticPivotRun) {
  const SynthRun& run = PaperRun();
  EstimatorPipeline p(Robot(), PipelineOptions());
  const auto out = Feed(&p, run, run.config.plan);
  ASSERT_FALSE(out.empty());
  // One estimate per 20 steps of sim time, from the first sample of the plan.
  EXPECT_EQ(out.front().step, run.samples.front().state.step);
  for (std::size_t i = 1; i < out.size(); ++i) EXPECT_EQ(out[i].step - out[i - 1].step, 20u) << i;
  EXPECT_EQ(out.size(), (run.samples.size() + 19) / 20);
  // Before the first pivot nothing about the inertia is observable, and it says so.
  int before = 0;
  for (const auto& e : out) {
    if (e.step >= run.pivot_start) break;
    ++before;
    EXPECT_FALSE(e.mass_observable) << e.step;
    EXPECT_FALSE(e.com_observable) << e.step;
    EXPECT_NE(e.message.find("not observable"), std::string::npos) << e.step << ": " << e.message;
  }
  EXPECT_GE(before, 14);  // 1.5 s of grasp and rest at 10 Hz
  // After the cycle (both near vertices): paper bounds.
  const EstimateOutput& last = out.back();
  const auto& c = run.config;
  EXPECT_TRUE(last.valid) << last.message;
  EXPECT_TRUE(last.mass_observable) << last.message;
  EXPECT_TRUE(last.com_observable) << last.message;
  EXPECT_NEAR(last.params.mass, c.mass, 0.03 * c.mass);
  EXPECT_LT((last.params.com - c.com).head<2>().norm(), 0.01);
  for (int h = 0; h < 2; ++h) {
    const double err = (last.params.grasp[h].contact_point - c.grasp[h].contact_point).norm();
    EXPECT_LT(err, 0.005) << "grasp " << h;
    std::printf("grasp %d contact error %.2f mm, rotation error %.2f mrad, observable %d\n", h, err * 1e3,
                (last.params.grasp[h].rotation - c.grasp[h].rotation).norm() * 1e3, last.grasp_observable[h]);
  }
  std::printf("mass %.4f kg (truth %.1f, std %.4f), CoM (%.4f, %.4f, %.4f) (truth %.3f, %.3f, %.3f), %s\n",
              last.params.mass, c.mass, last.std.mass, last.params.com.x(), last.params.com.y(),
              last.params.com.z(), c.com.x(), c.com.y(), c.com.z(), last.message.c_str());
  EXPECT_EQ(p.counters().rejected, 0u);
  EXPECT_EQ(p.counters().joined, run.samples.size());
  EXPECT_GT(p.counters().samples, run.samples.size() * 9 / 10);  // all but the early grasp
}

TEST(Pipeline, SameEstimatesWhateverTheArrivalOrderAndALatePlan) {
  const SynthRun& run = PaperRun();
  EstimatorPipeline a(Robot(), PipelineOptions());
  const auto ref = Feed(&a, run, run.config.plan);

  // Statuses three steps behind their states, and the plan only after 150 pairs.
  EstimatorPipeline b(Robot(), PipelineOptions());
  std::vector<EstimateOutput> out;
  const auto& s = run.samples;
  for (std::size_t i = 0; i < s.size(); ++i) {
    b.AddState(s[i].state, &out);
    if (i >= 3) b.AddStatus(s[i - 3].status, &out);
    if (i == 150) {
      EXPECT_TRUE(out.empty());
      EXPECT_GT(b.pending(), 100u);
      b.AddPlan(run.config.plan, &out);
    }
  }
  for (std::size_t i = s.size() - 3; i < s.size(); ++i) b.AddStatus(s[i].status, &out);
  ExpectSame(ref, out);
}

TEST(Pipeline, ANewPlanResetsTheEstimator) {
  const SynthRun& run = PaperRun();
  PlanInfo second = run.config.plan;
  second.plan_id = "second";
  // Reference: a fresh pipeline on the second plan.
  SynthRun again = run;
  for (auto& s : again.samples) s.status.plan_id = "second";
  EstimatorPipeline fresh(Robot(), PipelineOptions());
  const auto ref = Feed(&fresh, again, second);
  // The same pipeline runs the first plan, then the second (steps start again from 0).
  EstimatorPipeline p(Robot(), PipelineOptions());
  Feed(&p, run, run.config.plan);
  const auto out = Feed(&p, again, second);
  EXPECT_EQ(p.current_plan(), "second");
  // The first plan's last estimates come first; then the second plan from scratch.
  std::vector<EstimateOutput> tail;
  for (const auto& e : out) {
    if (e.plan_id == "second") tail.push_back(e);
  }
  ExpectSame(ref, tail);
}

TEST(Pipeline, BadSamplesAreRejectedAndDoNotCorruptTheEstimate) {
  SynthRun run = PaperRun();
  const std::uint64_t mid = (run.pivot_start + run.pivot_end) / 2;
  int injected = 0;
  for (auto& s : run.samples) {
    if (s.state.step == run.pivot_start + 100) s.state.wrist_force[0].x() = std::nan("");
    if (s.state.step == mid) s.state.wrist_force[1].z() += 5000.0;  // far beyond any grasp: a spike
    if (s.state.step == mid + 50) s.state.q(20) = std::numeric_limits<double>::infinity();
    if (s.state.step == mid + 200) s.state.wrist_torque[0].y() = std::nan("");
    if (s.state.step == run.pivot_start + 100 || s.state.step == mid || s.state.step == mid + 50 ||
        s.state.step == mid + 200) {
      ++injected;
    }
  }
  ASSERT_EQ(injected, 4);
  EstimatorPipeline p(Robot(), PipelineOptions());
  const auto out = Feed(&p, run, run.config.plan);
  EXPECT_EQ(p.counters().rejected, 4u) << p.last_rejection();
  const EstimateOutput& last = out.back();
  EXPECT_EQ(last.samples_rejected, 4u);
  EXPECT_TRUE(last.mass_observable);
  EXPECT_NEAR(last.params.mass, run.config.mass, 0.03 * run.config.mass);
  EXPECT_LT((last.params.com - run.config.com).head<2>().norm(), 0.01);
  for (const auto& e : out) EXPECT_TRUE(std::isfinite(e.params.mass) && e.params.com.allFinite()) << e.step;
}

TEST(Pipeline, NoPlanNoEstimatorAndStaleStepsAreDropped) {
  const SynthRun& run = PaperRun();
  PipelineOptions o;
  o.max_pending = 10;
  EstimatorPipeline p(Robot(), o);
  std::vector<EstimateOutput> out;
  for (int i = 0; i < 40; ++i) {
    p.AddState(run.samples[i].state, &out);
    p.AddStatus(run.samples[i].status, &out);
  }
  EXPECT_TRUE(out.empty());  // the plan never came
  EXPECT_EQ(p.pending(), 10u);
  EXPECT_EQ(p.counters().no_plan, 30u);
  p.AddPlan(run.config.plan, &out);
  EXPECT_EQ(p.pending(), 0u);
  ASSERT_EQ(out.size(), 1u);  // steps 30..39: one block boundary (step 30 starts the plan)
  // A repeated (stale) pair changes nothing.
  p.AddState(run.samples[35].state, &out);
  p.AddStatus(run.samples[35].status, &out);
  EXPECT_EQ(p.counters().stale, 1u);
  // Invalid options are refused with the field named.
  PipelineOptions bad;
  bad.update_every = 0;
  EXPECT_THROW(EstimatorPipeline(Robot(), bad), std::invalid_argument);
  // A plan with an impossible box gives invalid estimates with the reason, not a crash.
  PlanInfo broken = run.config.plan;
  broken.plan_id = "broken";
  broken.box_size = {0.0, 0.35, 1.2};
  EstimatorPipeline q(Robot(), PipelineOptions());
  std::vector<EstimateOutput> o2;
  q.AddPlan(broken, &o2);
  for (int i = 0; i < 30; ++i) {  // samples 0..21 fed (8 steps of look-ahead)
    StatusInput st = run.samples[i].status;
    st.plan_id = "broken";
    q.AddState(run.samples[i].state, &o2);
    q.AddStatus(st, &o2);
  }
  ASSERT_EQ(o2.size(), 2u);
  EXPECT_FALSE(o2[0].valid);
  EXPECT_NE(o2[0].message.find("unusable"), std::string::npos) << o2[0].message;
}

TEST(Pipeline, InertiaCompensationRemovesTheBiasOfTheBoxDynamics) {
  // The paper run with the box's inertial forces in the hand forces (RunConfig default), fed
  // with and without the d'Alembert compensation; and the quasi-static run without it.
  const SynthRun& run = PaperRun();
  ASSERT_TRUE(run.config.dynamics);
  PipelineOptions off;
  off.compensate_box_inertia = false;
  EstimatorPipeline with(Robot(), PipelineOptions()), without(Robot(), off);
  const EstimateOutput a = Feed(&with, run, run.config.plan).back();
  const EstimateOutput b = Feed(&without, run, run.config.plan).back();
  const double err_with = std::abs(a.params.mass - run.config.mass) / run.config.mass;
  const double err_without = std::abs(b.params.mass - run.config.mass) / run.config.mass;
  std::printf("mass error with compensation %.2f %%, without %.2f %%; CoM z %.3f vs %.3f (truth %.3f)\n",
              100 * err_with, 100 * err_without, a.params.com.z(), b.params.com.z(), run.config.com.z());
  EXPECT_LT(err_with, 0.03);
  EXPECT_LT(err_with, err_without);
  EXPECT_GT(with.counters().compensated, run.samples.size() * 3 / 4);
  EXPECT_EQ(without.counters().compensated, 0u);
  // Same-length output (the look-ahead only delays the last samples).
  EXPECT_GE(with.counters().samples + 8, without.counters().samples);
}


// A whole synthetic run through a fresh pipeline: its last estimate, and the larger of the two
// grasp contact-point errors against the run's truth.
EstimateOutput FinalEstimate(const RunConfig& c, const PipelineOptions& o, double* grasp_error) {
  RunSynthesizer synth(Robot(), c);
  EstimatorPipeline p(Robot(), o);
  std::vector<EstimateOutput> out;
  p.AddPlan(c.plan, &out);
  SyntheticSample s;
  while (synth.Next(&s)) {
    p.AddState(s.state, &out);
    p.AddStatus(s.status, &out);
  }
  EXPECT_FALSE(out.empty());
  const EstimateOutput e = out.empty() ? EstimateOutput() : out.back();
  *grasp_error = 0;
  for (int h = 0; h < 2; ++h)
    *grasp_error = std::max(*grasp_error, (e.params.grasp[h].contact_point - c.grasp[h].contact_point).norm());
  return e;
}

TEST(Pipeline, AccuracyOverSeedsWithAndWithoutBoxDynamics) {
  // Matched model (compensation exactly when the data have the box's inertial forces): the
  // paper bounds for every seed. Mismatched: printed for the README (the bias is the point).
  for (int dyn = 0; dyn < 2; ++dyn) {
    for (int comp = 0; comp < 2; ++comp) {
      for (int seed = 1; seed <= 6; ++seed) {
        RunConfig c;
        c.dynamics = dyn == 1;
        c.seed = static_cast<std::uint32_t>(seed);
        PipelineOptions o;
        o.compensate_box_inertia = comp == 1;
        double g = 0;
        const EstimateOutput e = FinalEstimate(c, o, &g);
        std::printf("dynamics %d compensation %d seed %d: mass %+.2f %%, CoM horizontal %.1f mm, z %.3f, grasp %.2f mm\n",
                    dyn, comp, seed, 100 * (e.params.mass - c.mass) / c.mass,
                    1e3 * (e.params.com - c.com).head<2>().norm(), e.params.com.z(), 1e3 * g);
        if (dyn == comp) {
          EXPECT_NEAR(e.params.mass, c.mass, 0.03 * c.mass) << "seed " << seed << " dynamics " << dyn;
          EXPECT_LT((e.params.com - c.com).head<2>().norm(), 0.01) << "seed " << seed;
          EXPECT_LT(g, 0.005) << "seed " << seed;
          EXPECT_TRUE(e.mass_observable && e.com_observable) << e.message;
        }
      }
    }
  }
}

TEST(Pipeline, HeavierOffCentreBoxWithGraspsThreeCentimetresOff) {
  // The second case: 6 kg, CoM off-centre, both grasps 3 cm off the nominal points;
  // the plan still says the paper's nominal 3 kg box.
  for (std::uint32_t seed : {1u, 2u, 3u}) {
  SCOPED_TRACE(seed);
  RunConfig c;
  c.mass = 6.0;
  c.com = Eigen::Vector3d(0.03, 0.04, 0.55);
  c.plan.box_mass = 3.0;
  c.grasp[0].contact_point += Eigen::Vector3d(0.03, 0.0, 0.0);
  c.grasp[1].contact_point += Eigen::Vector3d(-0.01, 0.0, 0.028);
  c.seed = seed;
  double g = 0;
  const EstimateOutput e = FinalEstimate(c, PipelineOptions(), &g);
  std::printf("mass %.4f kg (truth 6), CoM (%.4f, %.4f, %.4f), grasp error %.2f mm: %s\n", e.params.mass,
              e.params.com.x(), e.params.com.y(), e.params.com.z(), 1e3 * g, e.message.c_str());
  EXPECT_NEAR(e.params.mass, c.mass, 0.03 * c.mass);
  EXPECT_LT((e.params.com - c.com).head<2>().norm(), 0.01);
  EXPECT_LT(g, 0.005);
  EXPECT_TRUE(e.mass_observable && e.com_observable && e.grasp_observable[0] && e.grasp_observable[1]) << e.message;
  }
}

}  // namespace
}  // namespace pivot::pivot_estimator
