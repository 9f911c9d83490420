// Real-time contract: PivotController::Update and the per-cycle calls of its parts never touch
// the heap. This executable replaces the global allocation functions with counting ones.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "pivot/testing/allocation_counter.h"

#include "pivot/control/pivot_controller.h"
#include "test_common.h"

namespace {
// Counted by pivot_allocation_counter, which replaces the global operator new.
const pivot::testing::AllocationCounter g_allocations;
}  // namespace

namespace pivot::control {
namespace {

TEST(ControlAlloc, CountingAllocatorWorks) {
  const long before = g_allocations.load();
  double* volatile p = new double[16];  // volatile: the new-expression cannot be elided
  delete[] p;
  EXPECT_EQ(g_allocations.load(), before + 1);
}

TEST(ControlAlloc, PartsDoNotAllocatePerCycle) {
  const auto& m = testing::TheModel();
  ForceAverager avg;
  ImpedanceGrasp imp;
  WaistShiftController ws;
  MomentumStepper stepper;
  WholeBodyIk ik(m, WholeBodyIkOptions());
  WholeBodyTargets t = testing::GraspTargets(ik, 0.38);
  HandForce h[2];
  h[0].force = Eigen::Vector3d(0, 25, 10);
  h[1].force = Eigen::Vector3d(0, -25, 10);
  SupportPolygon sp;
  const char* why = "";
  const long before = g_allocations.load();
  double sink = 0.0;
  ASSERT_TRUE(stepper.Start(t.right_foot, t.left_foot, 0.05, 0.0, 0.0, &why));
  for (int i = 0; i < 1500; ++i) {
    avg.Add(Vector6d::Constant(i));
    sink += avg.Mean()[0];
    sink += imp.Step(20.0);
    const StaticBalanceResult r = ComputeStaticBalancePoint(ik.com(), 58.0, h, 2);
    ws.Update(r.p_s, Eigen::Vector2d::Zero());
    const StepperTargets& st = stepper.Update(ik.com());
    t.right_foot = st.right_foot;
    t.left_foot = st.left_foot;
    t.com_reference = st.com_reference;
    sink += ik.Step(t).com_error;
    sp.Clear();
    sp.AddFoot(t.right_foot, 0.2, 0.1);
    sp.AddFoot(t.left_foot, 0.2, 0.1);
    sp.Build();
    sink += sp.Margin(Eigen::Vector2d::Zero()) + sp.Centroid().x();
  }
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(ControlAlloc, ControllerUpdateDoesNotAllocateThroughAWholeSequence) {
  const auto& m = testing::TheModel();
  PivotController c(m, ControllerOptions());
  const pivot_geometry::BoxGeometry box(0.2, 0.35, 1.2);
  std::vector<pivot_geometry::PivotStep> steps = pivot_geometry::PaperTable2Sequence();
  steps.push_back(pivot_geometry::PivotStep::RobotStep(0.05, 0.0));
  std::string why;
  ASSERT_TRUE(c.LoadPlan(box, pivot_geometry::FloorPose{0.38, 0, 0}, steps, &why)) << why;
  testing::KinematicPlant plant(m);
  plant.hand_vertical_load = 10.0;
  ControllerOutputs out;
  c.Start();
  auto box_pose = pivot_geometry::BoxPose3::FromFloor(pivot_geometry::FloorPose{0.38, 0, 0});
  long in_update = 0;
  int phases_seen = 0;
  Phase last = Phase::kIdle;
  for (int i = 0; i < 6000 && out.phase != Phase::kDone && out.phase != Phase::kFault; ++i) {
    const ControllerInputs in = plant.Sense(c, box, box_pose, 0.62);
    const long before = g_allocations.load();
    const Eigen::Isometry3d base = c.EstimateBasePose(in.q_measured, Eigen::Quaterniond(in.base_pose.linear()));
    c.Update(in, &out);
    if (!base.matrix().allFinite()) ++in_update;
    in_update += g_allocations.load() - before;
    plant.Apply(c, out);
    box_pose = out.box_planned;
    if (out.phase != last) ++phases_seen;
    last = out.phase;
  }
  EXPECT_EQ(out.phase, Phase::kDone);
  EXPECT_GE(phases_seen, 6);  // approach, grasp, manipulate, step, ..., release, done all ran
  EXPECT_EQ(in_update, 0);
}

}  // namespace
}  // namespace pivot::control
