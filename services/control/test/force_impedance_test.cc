// ForceAverager and the impedance law eqs. (1)-(2) against a linear spring contact.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "pivot/control/force_averager.h"
#include "pivot/control/impedance_grasp.h"

namespace pivot::control {
namespace {

TEST(ForceAverager, AveragesTheLastTwentySamples) {
  ForceAverager avg;
  EXPECT_EQ(avg.window(), 20);
  EXPECT_EQ(avg.Mean(), Vector6d::Zero());
  for (int i = 1; i <= 50; ++i) avg.Add(Vector6d::Constant(static_cast<double>(i)));
  // Mean of 31..50.
  EXPECT_DOUBLE_EQ(avg.Mean()[0], 40.5);
  EXPECT_TRUE(avg.full());
  avg.Reset();
  avg.Add(Vector6d::Constant(2.0));
  avg.Add(Vector6d::Constant(4.0));
  EXPECT_DOUBLE_EQ(avg.Mean()[3], 3.0);
}

TEST(ForceAverager, RejectsNonFiniteSamplesAndBadWindows) {
  ForceAverager avg(ForceAveragerOptions{4});
  avg.Add(Vector6d::Constant(1.0));
  Vector6d bad = Vector6d::Constant(100.0);
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(avg.Add(bad));
  EXPECT_EQ(avg.rejected(), 1);
  EXPECT_DOUBLE_EQ(avg.Mean()[0], 1.0);
  std::string why;
  EXPECT_FALSE((ForceAveragerOptions{0}).IsValid(&why));
  EXPECT_NE(why.find("window"), std::string::npos);
  EXPECT_THROW(ForceAverager(ForceAveragerOptions{ForceAverager::kMaxWindow + 1}),
               std::invalid_argument);
}

TEST(ImpedanceGrasp, Eq2MatchesAHandComputationStepByStep) {
  ImpedanceGrasp g;  // m = 10, c = 300, f_xd = 25, dt = 0.005
  g.Reset(0.0);
  // x(dt): dx = 0 -> x1 = dt^2/m * (25 - f0) with f0 = 5 -> 2.5e-6 * 20 = 5e-5.
  EXPECT_NEAR(g.Step(5.0), 5e-5, 1e-15);
  // x(2dt) = x1 + dt^2/m (25 - 10 - 300 (x1 - 0)/dt) + (x1 - 0)
  //        = 5e-5 + 2.5e-6 * (15 - 3) + 5e-5 = 1.3e-4.
  EXPECT_NEAR(g.Step(10.0), 1.3e-4, 1e-15);
  // x(3dt) = 1.3e-4 + 2.5e-6 * (25 - 25 - 300 * 8e-5 / 0.005) + 8e-5 = 1.3e-4 - 1.2e-5 + 8e-5.
  EXPECT_NEAR(g.Step(25.0), 1.98e-4, 1e-15);
  EXPECT_NEAR(g.velocity(), (1.98e-4 - 1.3e-4) / 0.005, 1e-12);
  // Non-finite force: hold.
  EXPECT_EQ(g.Step(std::numeric_limits<double>::infinity()), g.position());
}

struct SpringRun {
  double final_force = 0.0;
  double contact_time = -1.0;
  double max_force = 0.0;
  int force_slope_sign_changes = 0;
  bool lost_contact = false;
  std::vector<double> error;  // f_xd - f after contact, one per step
};

// Hand starts `gap` off a pad of stiffness k (contact force k * max(0, x)).
SpringRun RunSpring(double k, double gap, double seconds) {
  ImpedanceGrasp g;
  g.Reset(-gap);
  SpringRun r;
  double f = 0.0, prev_f = 0.0, prev_slope = 0.0;
  const int n = static_cast<int>(seconds / 0.005);
  for (int i = 0; i < n; ++i) {
    const double x = g.Step(f);
    prev_f = f;
    f = k * std::max(0.0, x);
    if (f > 0.0 && r.contact_time < 0.0) r.contact_time = (i + 1) * 0.005;
    if (r.contact_time >= 0.0) {
      if (f == 0.0) r.lost_contact = true;
      r.error.push_back(25.0 - f);
      const double slope = f - prev_f;
      // Slope reversals that matter (beyond 0.05 N of the target), not rounding near the end.
      if (std::abs(slope) > 1e-9 && std::abs(25.0 - f) > 0.05) {
        if (prev_slope != 0.0 && (slope > 0) != (prev_slope > 0)) ++r.force_slope_sign_changes;
        prev_slope = slope;
      }
    }
    r.max_force = std::max(r.max_force, f);
  }
  r.final_force = f;
  return r;
}

TEST(ImpedanceGrasp, ConvergesOnASpringPadWithTheExpectedTimeConstantAndNoChatter) {
  // k = 1000 N/m: m s^2 + c s + k has roots -3.82 and -26.2 1/s (overdamped, zeta = 1.5).
  const double k = 1000.0, m = 10.0, c = 300.0, dt = 0.005;
  const SpringRun r = RunSpring(k, 0.02, 4.0);
  ASSERT_GT(r.contact_time, 0.0);
  EXPECT_NEAR(r.final_force, 25.0, 0.01);
  EXPECT_FALSE(r.lost_contact);
  EXPECT_LE(r.max_force, 25.0 + 1e-9);  // overdamped: approaches from below, no overshoot
  EXPECT_EQ(r.force_slope_sign_changes, 0);  // monotone rise: no chatter
  // Dominant root of the discrete characteristic polynomial of eq. (2) with f = k x:
  //   z^2 - (2 - c dt/m - k dt^2/m) z + (1 - c dt/m) = 0.
  const double a = 2.0 - c * dt / m - k * dt * dt / m, b = 1.0 - c * dt / m;
  const double z1 = 0.5 * (a + std::sqrt(a * a - 4.0 * b));
  // Late in the transient the error decays by z1 per step.
  const size_t i = r.error.size() / 3;
  ASSERT_GT(r.error[i], 1e-6);
  EXPECT_NEAR(r.error[i + 1] / r.error[i], z1, 1e-4);
  // And that is the continuous time constant of eq. (1) within 2 %.
  const double s1 = (-c + std::sqrt(c * c - 4.0 * m * k)) / (2.0 * m);
  const double tau_discrete = -dt / std::log(z1);
  EXPECT_NEAR(tau_discrete, -1.0 / s1, 0.02 * (-1.0 / s1));
}

TEST(ImpedanceGrasp, StiffPadSettlesWithoutChatter) {
  // A stiffer rubber pad (k = 5000 N/m, zeta = 0.67): one small overshoot, settles, no contact loss.
  const SpringRun r = RunSpring(5000.0, 0.02, 3.0);
  EXPECT_NEAR(r.final_force, 25.0, 0.01);
  EXPECT_FALSE(r.lost_contact);
  EXPECT_LT(r.max_force, 25.0 * 1.1);
  EXPECT_LE(r.force_slope_sign_changes, 3);  // a decaying ring, not a chatter
  // Settled within 0.5 s of contact (|e| < 1 N from then on).
  for (size_t i = 100; i < r.error.size(); ++i) EXPECT_LT(std::abs(r.error[i]), 1.0) << i;
}

TEST(ImpedanceGrasp, OptionsAreValidatedAndPositionIsBounded) {
  ImpedanceOptions o;
  o.mass = 0.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("mass"), std::string::npos);
  EXPECT_THROW(ImpedanceGrasp{o}, std::invalid_argument);
  ImpedanceGrasp g;  // no contact ever: the hand stops at max_position, not beyond
  g.Reset(0.0);
  for (int i = 0; i < 2000; ++i) g.Step(0.0);
  EXPECT_DOUBLE_EQ(g.position(), g.options().max_position);
}

}  // namespace
}  // namespace pivot::control
