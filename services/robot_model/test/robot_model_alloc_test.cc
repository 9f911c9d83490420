// The per-cycle calls must not touch the heap: this executable replaces the global allocation
// functions with counting ones and checks the count stays constant across the calls.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "pivot/testing/allocation_counter.h"

#include "grasp.h"
#include "pivot/robot_model/ik.h"
#include "test_util.h"

namespace {
// Counted by pivot_allocation_counter, which replaces the global operator new.
const pivot::testing::AllocationCounter g_allocations;
}  // namespace

namespace pivot::robot_model {
namespace {

TEST(RobotModelAlloc, CountingAllocatorWorks) {
  const long before = g_allocations.load();
  double* volatile p = new double[16];  // volatile: the new-expression cannot be elided
  delete[] p;
  EXPECT_EQ(g_allocations.load(), before + 1);
}

TEST(RobotModelAlloc, PerCycleCallsDoNotAllocate) {
  const Model m = LoadModel(DefaultUrdfPath());
  Data d(m);
  IkWorkspace ws(m);
  Matrix6x36 J, A;
  Matrix3x36 Jc;
  std::mt19937 rng(1);
  const ConfigVector q_rand = testing::RandomConfiguration(m, &rng);
  const ConfigVector q_stand = StandingConfiguration(m, Model::HalfSitting());
  const std::vector<IkTarget> targets = testing::GraspTargets(m, 0.38);
  const IkOptions options = testing::ArmsOnlyOptions();
  const int hand = m.FrameIndex("r_hand_contact");
  const VelocityVector v = testing::RandomVelocity(&rng);
  ConfigVector q = q_stand;
  ConfigVector q_ik = q_stand;
  double sink = 0.0;

  const long before = g_allocations.load();
  for (int i = 0; i < 3; ++i) {
    ForwardKinematics(m, i % 2 ? q_rand : q_stand, &d);
    sink += FramePose(m, d, hand).translation().x();
    for (int f = 0; f < m.num_frames(); ++f) FrameJacobian(m, d, f, &J);
    sink += J(0, 0) + CenterOfMass(m, d).x();
    ComJacobian(m, d, &Jc);
    CentroidalMomentumMatrix(m, d, &A);
    Integrate(q, v, 1e-3, &q);
    sink += IkIteration(m, targets, options, &q_ik, &ws);
  }
  ConfigVector q_solve = q_stand;
  const IkSummary s = SolveIk(m, targets, options, &q_solve, &ws);
  const long after = g_allocations.load();

  EXPECT_EQ(after - before, 0) << "heap allocations in per-cycle calls";
  EXPECT_TRUE(s.converged);
  EXPECT_TRUE(std::isfinite(sink + A(3, 3) + Jc(0, 0)));
}

}  // namespace
}  // namespace pivot::robot_model
