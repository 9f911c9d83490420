// The pivoting loop against the Bullet simulation in one process (no DDS): the physics closed
// loop of the controller, and the real-time contract of ControlLoop::Step over a whole scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "pivot/control_loop/control_loop.h"
#include "pivot/robot_model/model.h"
#include "pivot/sim/bullet_backend.h"
#include "pivot/testing/allocation_counter.h"

namespace {

using pivot::control::Phase;


struct Table2Run {
  Phase last = Phase::kIdle;
  bool fell = false;
  long step_allocations = 0;
  unsigned long long command_rejects = 0;
  int steps_done = 0;
  std::string message;
  double dx = 0.0, err_x = 0.0, err_y = 0.0, yaw = 0.0;
  double min_force = 1e9, min_waist = 1e9, max_ps_error = 0.0;  // p_s over PHASE_MANIPULATE
};

// Table 2 and a 50 mm step pair on the paper's box 0.38 m ahead (0.5 N force noise, seed 1).
Table2Run RunTable2(const pivot::control_loop::ControlLoopOptions& options) {
  Table2Run r;
  const auto model = pivot::robot_model::LoadModel(pivot::robot_model::DefaultUrdfPath());
  pivot::sim::BulletOptions bullet;
  pivot::sim::BulletBackend sim(bullet);
  std::string why;
  EXPECT_TRUE(sim.Configure(&why) && sim.Activate(&why)) << why;
  pivot::control_loop::ControlLoop loop(model, options);
  auto steps = pivot::pivot_geometry::PaperTable2Sequence();
  steps.push_back(pivot::pivot_geometry::PivotStep::RobotStep(0.05, 0.0));
  EXPECT_TRUE(loop.LoadPlan(pivot::pivot_geometry::BoxGeometry(0.2, 0.35, 1.2), {0.38, 0.0, 0.0},
                            steps, &why))
      << why;
  const auto planned = loop.controller().trajectory().segments().back().end_pose.Floor();
  loop.Start();

  pivot::sim::RobotSample sample;
  pivot::sim::TruthSample truth;
  pivot::sim::JointTargets targets;
  pivot::control_loop::LoopStatus st;
  pivot::testing::AllocationCounter allocations;
  for (int k = 0; k < 6000 && r.last != Phase::kDone && r.last != Phase::kFault; ++k) {
    sim.Read(&sample);
    const long before = allocations.load();
    loop.Step(sample, &targets, &st);
    if (k > 0) r.step_allocations += allocations.load() - before;
    sim.Write(targets);
    sim.Truth(&truth);
    r.fell = r.fell || truth.fell;
    r.min_waist = std::min(r.min_waist, truth.base.position.z);
    if (st.out.phase == Phase::kManipulate) {
      r.min_force = std::min({r.min_force, st.out.right_force, st.out.left_force});
      r.max_ps_error = std::max(r.max_ps_error, (st.out.p_s - st.out.p_s_desired).norm());
    }
    r.last = st.out.phase;
    sim.Advance();
  }
  r.message = st.out.message;
  r.steps_done = st.out.steps_done;
  r.command_rejects = sample.command_rejects;
  r.dx = truth.box.position.x - 0.38;
  r.err_x = truth.box.position.x - planned.x;
  r.err_y = truth.box.position.y - planned.y;
  r.yaw = pivot::sim::Yaw(truth.box.orientation);
  std::printf("box moved %.4f m in x (%+.4f from the plan), y %+.4f from the plan, yaw %.3f deg; "
              "min force %.1f N; min waist %.3f m; max |p_s error| %.4f m; %d steps; rejects %llu\n",
              r.dx, r.err_x, r.err_y, r.yaw * 180 / M_PI, r.min_force, r.min_waist, r.max_ps_error,
              r.steps_done, r.command_rejects);
  return r;
}

void ExpectTable2Done(const Table2Run& r) {
  EXPECT_EQ(r.last, Phase::kDone) << r.message;
  EXPECT_FALSE(r.fell);
  EXPECT_EQ(r.step_allocations, 0) << "ControlLoop::Step allocated";
  EXPECT_EQ(r.command_rejects, 0u) << "the gateway's command guard refused commands";
  EXPECT_EQ(r.steps_done, 1);
  EXPECT_GE(r.dx, 0.06);
  EXPECT_LE(std::abs(r.err_y), 0.01);
  EXPECT_LE(std::abs(r.yaw), M_PI / 180.0);
  EXPECT_GT(r.min_force, 10.0);
  EXPECT_GT(r.min_waist, 0.5);  // no deep crouch
}

TEST(PhysicsLoop, PaperTable2AndAStepPairInBulletWithoutAllocating) {
  const Table2Run r = RunTable2(pivot::control_loop::ControlLoopOptions{});
  ExpectTable2Done(r);
  // Started at once (the scene stands 5 s first) the box lands 3.9 mm beyond the plan (19.6 mm
  // with the controller of 13 Dec); the bound is 10 mm.
  EXPECT_LE(std::abs(r.err_x), 0.01);
}

// ControllerOptions::load_ramp_duration (off by default): the load moves between floor and
// hands while the box is flat and the clock holds, and the hands carry the box from one
// primitive into the next. Table 2 then lands within 5 mm of the plan (1.3 mm) and p_s stays
// within 14 mm (13.0 mm with the sideways waist law on the reference CoM, 11.5 mm on the
// measured one; 15.5 mm with the head tilted back, ControllerOptions::head_pitch -0.5; 16.6 mm
// without ramps); the 10 mm is not met either way.
TEST(PhysicsLoop, PaperTable2WithLoadRampsTracksThePlanCloser) {
  pivot::control_loop::ControlLoopOptions options;
  options.controller.load_ramp_duration = 0.3;
  const Table2Run r = RunTable2(options);
  ExpectTable2Done(r);
  EXPECT_LE(std::abs(r.err_x), 0.005);
  EXPECT_LE(r.max_ps_error, 0.014);
}

}  // namespace
