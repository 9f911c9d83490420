// The closed loop against a scripted controller: plans are "executed" by the rigid-body
// prediction (plus an optional slip), statuses are fed as the controller would publish them.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "pivot/operator_gateway/executive.h"

namespace og = pivot::operator_gateway;
namespace pg = pivot::pivot_geometry;
using og::GoalStatus;
using og::Phase;

namespace {

// A planned cycle's arm-reach job, run at once (operator_gateway runs it on a worker thread).
void RunReach(og::Executive& e, double wall, og::Actions* a) {
  while (auto job = e.TakeReachJob()) e.OnReachResult(e.RunReachJob(*job), wall, a);
}

class FakeMesh {
 public:
  explicit FakeMesh(og::ExecutiveOptions options = Options(), pg::FloorPose box = {0.38, 0.0, 0.0})
      : box_(box), exec_(og::GatewayModel(), std::move(options), box) {}

  static og::ExecutiveOptions Options() {
    og::ExecutiveOptions o;
    o.validation.planner.robot_offset_x_m = -0.38;
    return o;
  }

  // Whether Status() also delivers the robot's state stamp (false: a robot gateway not heard).
  bool robot_heard = true;

  og::Executive& exec() { return exec_; }
  std::vector<og::GoalUpdate>& updates() { return updates_; }
  std::vector<og::CommandRequest>& commands() { return commands_; }
  std::vector<og::PlanRequest>& plans() { return plans_; }

  void Take(og::Actions& a) {
    RunReach(exec_, wall_, &a);
    for (auto& u : a.updates) updates_.push_back(u);
    for (auto& c : a.commands) commands_.push_back(c);
    for (auto& p : a.plans) plans_.push_back(p);
    a = og::Actions();
  }

  // One controller status at the current sim time (5 ms per call).
  void Status(Phase phase, const std::string& plan_id, int segment = -1, const std::string& message = "") {
    t_ += 0.005;
    wall_ += 0.002;
    og::ControlSnapshot s;
    s.stamp = t_;
    s.phase = phase;
    s.plan_id = plan_id;
    s.message = message;
    s.segment_index = segment;
    s.base_x = base_x_;
    s.base_y = base_y_;
    s.base_yaw = base_yaw_;
    s.base_z = base_z_;
    s.box_planned = box_;
    og::Actions a;
    exec_.OnStatus(s, wall_, &a);
    if (robot_heard) exec_.OnRobotStamp(t_, wall_, &a);
    exec_.OnWallTick(wall_, &a);
    Take(a);
  }

  // Statuses until the executive writes a plan, at most 0.5 s of them (plans are made at the
  // 0.5 s grid points, ExecutiveOptions::plan_start_grid_s).
  void StatusUntilPlan(Phase phase, const std::string& plan_id) {
    const std::size_t n = plans_.size();
    for (int i = 0; i <= 100 && plans_.size() == n && exec_.tracker().active(); ++i) Status(phase, plan_id);
  }

  // A goal to an idle controller, and the idle statuses until its first plan (made at the
  // next grid point).
  void GoalPlanned(const std::string& id, double x, double y, double yaw) {
    Goal(id, x, y, yaw);
    StatusUntilPlan(Phase::kIdle, "");
  }

  void Goal(const std::string& id, double x, double y, double yaw) {
    og::GoalRequest g;
    g.goal_id = id;
    g.target = pg::FloorPose{x, y, yaw};
    og::Actions a;
    exec_.OnGoal(g, wall_, &a);
    Take(a);
  }
  void Cancel(const std::string& id) {
    og::Actions a;
    exec_.OnCancel(id, wall_, &a);
    Take(a);
  }

  // The controller's PlanResult "accepted" for the latest plan; returns its plan id.
  std::string AcceptLatestPlan() {
    og::PlanAnswer ans;
    ans.plan_id = plans_.back().plan_id;
    ans.accepted = true;
    og::Actions a;
    exec_.OnPlanResult(ans, wall_, &a);
    Take(a);
    return ans.plan_id;
  }

  // Answers the latest plan and runs it to DONE; the box ends at the prediction plus `slip`.
  bool RunLatestPlan(double slip_x = 0.0) {
    if (plans_.empty()) return false;
    const og::PlanRequest p = plans_.back();
    const auto pred = pg::PredictSequence(pg::BoxGeometry(0.2, 0.35, 1.2), p.box_pose, p.items);
    EXPECT_TRUE(pred.ok) << pred.error;
    og::PlanAnswer ans;
    ans.plan_id = p.plan_id;
    ans.accepted = true;
    ans.predicted_final = pred.final_pose;
    ans.predicted_final.x += slip_x;
    og::Actions a;
    exec_.OnPlanResult(ans, wall_, &a);
    Take(a);
    Status(Phase::kDone, p.plan_id);  // the previous loop, before the start time: not our DONE
    for (int i = 0; i < 40; ++i) Status(Phase::kApproach, p.plan_id);
    for (int k = 0; k < static_cast<int>(p.items.size()); ++k) {
      for (int i = 0; i < 20; ++i) Status(Phase::kManipulate, p.plan_id, k);
    }
    box_ = ans.predicted_final;
    for (int i = 0; i < 5; ++i) Status(Phase::kDone, p.plan_id);
    StatusUntilPlan(Phase::kDone, p.plan_id);
    return true;
  }

  std::vector<GoalStatus> StatusesOf(const std::string& id, bool skip_executing = true) const {
    std::vector<GoalStatus> s;
    for (const auto& u : updates_) {
      if (u.goal_id != id) continue;
      if (skip_executing && u.status == GoalStatus::kExecuting) continue;
      s.push_back(u.status);
    }
    return s;
  }

  double t_ = 5.0, wall_ = 0.0, base_x_ = 0.0, base_y_ = 0.0, base_yaw_ = 0.0, base_z_ = 0.62;
  pg::FloorPose box_{0.38, 0.0, 0.0};

 private:
  og::Executive exec_;
  std::vector<og::GoalUpdate> updates_;
  std::vector<og::CommandRequest> commands_;
  std::vector<og::PlanRequest> plans_;
};

// One status at `stamp` and then the goal `id` to (0.88, 0, 0), on an executive of its own.
og::Actions StatusThenGoal(og::Executive& e, double stamp, const std::string& id) {
  og::Actions a;
  og::ControlSnapshot s;
  s.stamp = stamp;
  s.base_z = 0.62;
  e.OnStatus(s, 0.0, &a);
  og::GoalRequest g;
  g.goal_id = id;
  g.target = pg::FloorPose{0.88, 0.0, 0.0};
  e.OnGoal(g, 0.0, &a);
  RunReach(e, 0.0, &a);
  return a;
}

// Pivot primitives (rotate items) of a plan sent to the controller.
int Primitives(const og::PlanRequest& plan) {
  int n = 0;
  for (const auto& s : plan.items) n += s.type == pg::StepType::kRotate;
  return n;
}

}  // namespace

TEST(Executive, HalfMetreGoalRunsCycleByCycleToSuccess) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  EXPECT_STREQ(m.exec().box_source(), "configured");  // nothing measured or planned yet
  m.GoalPlanned("ahead", 0.88, 0.0, 0.0);
  ASSERT_EQ(m.plans().size(), 1u);
  EXPECT_TRUE(m.commands().empty());  // an idle controller needs no reset
  int cycles = 0;
  while (m.exec().tracker().active() && cycles < 30) {
    const std::size_t before = m.plans().size();
    ASSERT_TRUE(m.RunLatestPlan());
    ++cycles;
    // Every plan is one cycle: at most two primitives.
    const int rotates = Primitives(m.plans()[before - 1]);
    EXPECT_LE(rotates, 2);
    EXPECT_GE(rotates, 1);
  }
  EXPECT_EQ(m.StatusesOf("ahead"), (std::vector<GoalStatus>{GoalStatus::kAccepted, GoalStatus::kSucceeded}));
  EXPECT_GT(cycles, 1);
  const auto& last = m.updates().back();
  EXPECT_EQ(last.status, GoalStatus::kSucceeded);
  EXPECT_NEAR(last.box.x, 0.88, 0.02);
  EXPECT_STRNE(m.exec().box_source(), "configured");
  EXPECT_EQ(last.steps_done, last.steps_planned);
  // EXECUTING updates came, with growing steps_done.
  std::uint32_t prev = 0;
  int executing = 0;
  for (const auto& u : m.updates()) {
    if (u.status != GoalStatus::kExecuting) continue;
    ++executing;
    EXPECT_GE(u.steps_done, prev);
    prev = u.steps_done;
  }
  EXPECT_GT(executing, 10);
}

// A robot left turned 0.3 rad off a box it must turn back to 0 (goal-lateral's last cycle):
// its arms cannot hold the pads on the faces from there (ArmReachEvaluator), so the plan steps
// to a stance facing the box first; from a stance squared to the box it does not.
TEST(Executive, ARobotTurnedAwayFromTheBoxStepsToFaceItFirst) {
  const double yaw = 0.3;
  auto first_plan = [](const pg::FloorPose& box, const pg::FloorPose& target, double robot_yaw, bool arm_reach) {
    og::ExecutiveOptions o = FakeMesh::Options();
    o.arm_reach = arm_reach;
    FakeMesh m(o, box);
    m.base_yaw_ = robot_yaw;
    m.Status(Phase::kIdle, "");
    m.GoalPlanned("goal", target.x, target.y, target.yaw);
    EXPECT_EQ(m.plans().size(), 1u);
    return m.plans().empty() ? og::PlanRequest() : m.plans()[0];
  };
  // The box ahead of the turned robot but not turned with it, to go 0.1 m on at yaw 0.
  const pg::FloorPose box{0.38 * std::cos(yaw), 0.38 * std::sin(yaw), 0.0};
  const pg::FloorPose back{box.x + 0.1, box.y, 0.0};
  const og::PlanRequest turned = first_plan(box, back, yaw, true);
  ASSERT_FALSE(turned.items.empty());
  EXPECT_EQ(turned.items[0].type, pg::StepType::kStep) << turned.note;
  EXPECT_NE(turned.note.find("steps first to"), std::string::npos) << turned.note;
  double turn = 0.0;  // the steps before the first incline turn the robot towards the box
  for (const auto& s : turned.items) {
    if (s.type != pg::StepType::kStep) break;
    turn += s.turn_rad;
  }
  EXPECT_LT(turn, -0.05) << turned.note;
  const og::PlanRequest without = first_plan(box, back, yaw, false);
  ASSERT_FALSE(without.items.empty());
  EXPECT_EQ(without.items[0].type, pg::StepType::kIncline);

  // Squared to the box, carrying it straight on: no steps first.
  const pg::FloorPose ahead{0.38 * std::cos(yaw), 0.38 * std::sin(yaw), yaw};
  const og::PlanRequest squared =
      first_plan(ahead, pg::FloorPose{ahead.x + 0.1 * std::cos(yaw), ahead.y + 0.1 * std::sin(yaw), yaw}, yaw, true);
  ASSERT_FALSE(squared.items.empty());
  EXPECT_EQ(squared.items[0].type, pg::StepType::kIncline) << squared.note;
  EXPECT_NE(squared.note.find("arm reach: pads"), std::string::npos) << squared.note;
  EXPECT_EQ(squared.note.find("steps first"), std::string::npos) << squared.note;
}

// The arm-reach job runs off the executive's thread: ACCEPTED goes out before it, the job is
// handed out once, and a verdict that arrives after its goal was canceled sends nothing.
TEST(Executive, TheArmReachJobDoesNotHoldUpAcceptanceAndAStaleVerdictIsIgnored) {
  og::Executive e(og::GatewayModel(), FakeMesh::Options(), pg::FloorPose{0.38, 0.0, 0.0});
  og::Actions a;
  og::GoalRequest g;
  g.goal_id = "first";
  g.target = pg::FloorPose{0.88, 0.0, 0.0};
  e.OnGoal(g, 0.0, &a);  // no status yet: planned at once
  ASSERT_EQ(a.updates.size(), 1u);
  EXPECT_EQ(a.updates[0].status, GoalStatus::kAccepted);
  EXPECT_TRUE(a.plans.empty());
  std::optional<og::Executive::ReachJob> job = e.TakeReachJob();
  ASSERT_TRUE(job.has_value());
  EXPECT_FALSE(e.TakeReachJob().has_value());
  EXPECT_EQ(job->items.size(), 6u);  // Table 2's two primitives
  const og::Executive::ReachVerdict verdict = e.RunReachJob(*job);
  EXPECT_NE(verdict.note.find("arm reach: pads"), std::string::npos) << verdict.note;
  e.OnCancel("first", 0.1, &a);
  a = og::Actions();
  e.OnReachResult(verdict, 0.2, &a);
  EXPECT_TRUE(a.plans.empty());

  g.goal_id = "second";
  e.OnGoal(g, 0.3, &a);
  job = e.TakeReachJob();
  ASSERT_TRUE(job.has_value());
  e.OnReachResult(verdict, 0.4, &a);  // the first goal's verdict: not this cycle's
  EXPECT_TRUE(a.plans.empty());
  e.OnReachResult(e.RunReachJob(*job), 0.5, &a);
  ASSERT_EQ(a.plans.size(), 1u);
  EXPECT_NE(a.plans[0].note.find("arm reach: pads"), std::string::npos) << a.plans[0].note;
}

// goal-lateral's goal: the box heads off the goal's yaw, so every cycle is one primitive; a
// straight goal keeps two.
TEST(Executive, AnOffAxisGoalRunsOnePrimitivePerCycle) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("aside", 0.68, 0.15, 0.0);
  int cycles = 0;
  while (m.exec().tracker().active() && cycles < 60) {
    const std::size_t before = m.plans().size();
    ASSERT_TRUE(m.RunLatestPlan());
    EXPECT_EQ(Primitives(m.plans()[before - 1]), 1) << "cycle " << cycles;
    ++cycles;
  }
  EXPECT_EQ(m.updates().back().status, GoalStatus::kSucceeded) << m.updates().back().reason;
  EXPECT_GT(cycles, 4);

  FakeMesh straight;
  straight.Status(Phase::kIdle, "");
  straight.GoalPlanned("ahead", 0.88, 0.0, 0.0);
  ASSERT_EQ(straight.plans().size(), 1u);
  EXPECT_EQ(Primitives(straight.plans()[0]), 2);
}

TEST(Executive, SlipIsCorrectedByReplanning) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("slippy", 0.88, 0.0, 0.0);
  int cycles = 0;
  while (m.exec().tracker().active() && cycles < 40) {
    ASSERT_TRUE(m.RunLatestPlan(-0.01));  // every cycle ends 1 cm short of its prediction
    ++cycles;
  }
  ASSERT_EQ(m.updates().back().status, GoalStatus::kSucceeded) << m.updates().back().reason;
  EXPECT_NEAR(m.exec().box_pose().x, 0.88, 0.02);
}

// The waist pose in the status drifts while the robot stands; a goal arriving anywhere between
// two grid points gets the plan made from the status at the next one, so the same plan.
TEST(Executive, PlansAreMadeFromTheStatusAtTheNextGridPoint) {
  std::vector<og::PlanRequest> first_plans;
  for (const int arrival : {3, 40, 99}) {
    FakeMesh m;
    for (int i = 0; i < arrival; ++i) {
      m.base_x_ = 1e-4 * i;
      m.Status(Phase::kIdle, "");
    }
    m.Goal("drift", 0.88, 0.0, 0.0);
    EXPECT_TRUE(m.plans().empty()) << "planned off the grid, on the status at " << m.t_;
    for (int i = arrival; m.plans().empty() && i < 200; ++i) {
      m.base_x_ = 1e-4 * i;
      m.Status(Phase::kIdle, "");
    }
    ASSERT_EQ(m.plans().size(), 1u);
    EXPECT_NEAR(m.t_, 5.5, 1e-9) << "the plan is made at the status at the grid point";
    EXPECT_NEAR(m.plans()[0].start_time, 6.0, 1e-9);
    first_plans.push_back(m.plans()[0]);
  }
  for (std::size_t k = 1; k < first_plans.size(); ++k) {
    ASSERT_EQ(first_plans[k].items.size(), first_plans[0].items.size());
    for (std::size_t i = 0; i < first_plans[0].items.size(); ++i) {
      const auto& a = first_plans[0].items[i];
      const auto& b = first_plans[k].items[i];
      EXPECT_EQ(a.type, b.type);
      EXPECT_EQ(a.distance_m, b.distance_m) << "item " << i;
      EXPECT_EQ(a.angle_rad, b.angle_rad) << "item " << i;
    }
  }
  {
    // The latest status on a grid point (a goal sent with `pivot move --at 5.5` arrives after
    // it or a few statuses later): the next grid point, 6.0, in both cases.
    FakeMesh m;
    for (int i = 0; i < 100; ++i) m.Status(Phase::kIdle, "");
    ASSERT_NEAR(m.t_, 5.5, 1e-9);
    m.Goal("on-grid", 0.88, 0.0, 0.0);
    EXPECT_TRUE(m.plans().empty());
    m.StatusUntilPlan(Phase::kIdle, "");
    ASSERT_EQ(m.plans().size(), 1u);
    EXPECT_NEAR(m.t_, 6.0, 1e-9);
  }
  // With the grid off the plan is made at once from the latest status.
  auto o = FakeMesh::Options();
  o.plan_start_grid_s = 0.0;
  og::Executive e(og::GatewayModel(), o, pg::FloorPose{0.38, 0.0, 0.0});
  const og::Actions a = StatusThenGoal(e, 5.123, "now");
  ASSERT_EQ(a.plans.size(), 1u);
  EXPECT_NEAR(a.plans[0].start_time, 5.323, 1e-9);
}

// The grid rule shared by the executive and operator_gateway's status slot: a stamp a rounding
// error off a grid point is on it.
TEST(PlanGrid, NextAtOrAfterAndReached) {
  EXPECT_DOUBLE_EQ(og::NextGridPoint(4.6, 0.5), 5.0);
  EXPECT_DOUBLE_EQ(og::NextGridPoint(5.0, 0.5), 5.5);
  EXPECT_DOUBLE_EQ(og::NextGridPoint(5.0 - 1e-12, 0.5), 5.5);
  EXPECT_DOUBLE_EQ(og::GridPointAtOrAfter(4.6, 0.5), 5.0);
  EXPECT_DOUBLE_EQ(og::GridPointAtOrAfter(5.0, 0.5), 5.0);
  EXPECT_DOUBLE_EQ(og::GridPointAtOrAfter(5.0 + 1e-12, 0.5), 5.0);
  EXPECT_TRUE(og::ReachedGridPoint(5.0 - 1e-12, 5.0));
  EXPECT_TRUE(og::ReachedGridPoint(5.005, 5.0));
  EXPECT_FALSE(og::ReachedGridPoint(4.995, 5.0));
  // 0.1 * 3 is 0.30000000000000004: still on the grid point 0.3.
  EXPECT_DOUBLE_EQ(og::GridPointAtOrAfter(0.1 * 3, 0.1), 0.1 * 3);
}

TEST(Executive, AlreadyThereSucceedsAtOnce) {
  FakeMesh m;
  m.Goal("here", 0.385, 0.0, 0.0);
  EXPECT_EQ(m.StatusesOf("here"), (std::vector<GoalStatus>{GoalStatus::kAccepted, GoalStatus::kSucceeded}));
  EXPECT_TRUE(m.plans().empty());
}

TEST(Executive, BadGoalChangesNothing) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.Goal("far", 50.0, 0.0, 0.0);
  EXPECT_EQ(m.StatusesOf("far"), (std::vector<GoalStatus>{GoalStatus::kRejected}));
  EXPECT_TRUE(m.plans().empty());
  EXPECT_TRUE(m.commands().empty());
  EXPECT_FALSE(m.exec().tracker().active());
}

TEST(Executive, CancelHoldsThenTheNextGoalResetsFirst) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("a", 0.88, 0.0, 0.0);
  const std::string plan_a = m.AcceptLatestPlan();
  for (int i = 0; i < 50; ++i) m.Status(Phase::kManipulate, plan_a, 1);
  m.Cancel("a");
  ASSERT_EQ(m.commands().size(), 1u);
  EXPECT_EQ(m.commands()[0].kind, og::CommandKind::kHold);
  EXPECT_EQ(m.StatusesOf("a"), (std::vector<GoalStatus>{GoalStatus::kAccepted, GoalStatus::kCanceled}));
  m.Cancel("a");          // finished: ignored
  m.Cancel("unknown");    // unknown: ignored
  EXPECT_EQ(m.commands().size(), 1u);
  // Held: no status. The next goal resets, waits for idle, then plans.
  const std::size_t plans = m.plans().size();
  m.Goal("b", 0.68, 0.0, 0.0);
  ASSERT_EQ(m.commands().size(), 2u);
  EXPECT_EQ(m.commands()[1].kind, og::CommandKind::kReset);
  EXPECT_EQ(m.plans().size(), plans);
  for (int i = 0; i < 50; ++i) m.Status(Phase::kIdle, plan_a);
  EXPECT_EQ(m.plans().size(), plans) << "idle for 0.25 s after the reset, then the next grid point";
  m.StatusUntilPlan(Phase::kIdle, plan_a);
  EXPECT_EQ(m.plans().size(), plans + 1);
}

TEST(Executive, PreemptionCancelsFinishesTheCycleAndRunsTheNewGoal) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("first", 0.88, 0.0, 0.0);
  const std::string plan1 = m.AcceptLatestPlan();
  for (int i = 0; i < 20; ++i) m.Status(Phase::kManipulate, plan1, 0);
  const std::size_t plans_before = m.plans().size();
  m.Goal("second", 0.68, 0.0, 0.0);
  EXPECT_EQ(m.StatusesOf("first"), (std::vector<GoalStatus>{GoalStatus::kAccepted, GoalStatus::kCanceled}));
  EXPECT_EQ(m.StatusesOf("second"), (std::vector<GoalStatus>{GoalStatus::kAccepted}));
  // CANCELED of the first is published before ACCEPTED of the second.
  int canceled_at = -1, accepted_at = -1;
  for (int i = 0; i < static_cast<int>(m.updates().size()); ++i) {
    const auto& u = m.updates()[static_cast<std::size_t>(i)];
    if (u.goal_id == "first" && u.status == GoalStatus::kCanceled) canceled_at = i;
    if (u.goal_id == "second" && u.status == GoalStatus::kAccepted) accepted_at = i;
  }
  EXPECT_LT(canceled_at, accepted_at);
  // The cycle running (box on a vertex in the hands) is not held: it sets the box down.
  EXPECT_TRUE(m.commands().empty());
  for (int i = 0; i < 20; ++i) m.Status(Phase::kManipulate, plan1, 3);
  EXPECT_EQ(m.plans().size(), plans_before) << "no plan for the new goal before the cycle ends";
  for (int i = 0; i < 5; ++i) m.Status(Phase::kDone, plan1);
  m.StatusUntilPlan(Phase::kDone, plan1);
  ASSERT_EQ(m.plans().size(), plans_before + 1) << "the new goal plans once the controller is DONE";
  EXPECT_TRUE(m.commands().empty()) << "DONE needs no reset";
  int cycles = 0;
  while (m.exec().tracker().active() && cycles < 30) {
    ASSERT_TRUE(m.RunLatestPlan());
    ++cycles;
  }
  EXPECT_EQ(m.StatusesOf("second"), (std::vector<GoalStatus>{GoalStatus::kAccepted, GoalStatus::kSucceeded}));
}

TEST(Executive, ControllerFaultAborts) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("f", 0.88, 0.0, 0.0);
  const std::string plan = m.AcceptLatestPlan();
  for (int i = 0; i < 100; ++i) m.Status(Phase::kGrasp, plan);
  m.Status(Phase::kFault, plan, -1, "grasp did not settle");
  ASSERT_EQ(m.StatusesOf("f"), (std::vector<GoalStatus>{GoalStatus::kAccepted, GoalStatus::kAborted}));
  EXPECT_NE(m.updates().back().reason.find("controller fault: grasp did not settle"), std::string::npos);
}

TEST(Executive, RefusedPlanAborts) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("r", 0.88, 0.0, 0.0);
  og::PlanAnswer ans;
  ans.plan_id = m.plans().back().plan_id;
  ans.accepted = false;
  ans.reason = "beyond the arms' reach";
  og::Actions act;
  m.exec().OnPlanResult(ans, m.wall_, &act);
  m.Take(act);
  EXPECT_EQ(m.updates().back().status, GoalStatus::kAborted);
  EXPECT_NE(m.updates().back().reason.find("refused the plan: beyond the arms' reach"), std::string::npos);
}

TEST(Executive, FallAborts) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("fall", 0.88, 0.0, 0.0);
  m.base_z_ = 0.2;
  m.Status(Phase::kApproach, m.plans().back().plan_id);
  EXPECT_EQ(m.updates().back().status, GoalStatus::kAborted);
  EXPECT_NE(m.updates().back().reason.find("fell"), std::string::npos);
}

TEST(Executive, SilentControllerAbortsInSimTime) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("quiet", 0.88, 0.0, 0.0);
  const std::string plan = m.AcceptLatestPlan();
  m.Status(Phase::kApproach, plan);
  // The robot's state goes on; the controller's status does not.
  for (int i = 1; i <= 210 && m.exec().tracker().active(); ++i) {
    og::Actions a;
    m.exec().OnRobotStamp(m.t_ + 0.005 * i, m.wall_, &a);
    m.Take(a);
  }
  EXPECT_EQ(m.updates().back().status, GoalStatus::kAborted);
  EXPECT_NE(m.updates().back().reason.find("silent"), std::string::npos) << m.updates().back().reason;
  EXPECT_EQ(m.commands().back().kind, og::CommandKind::kHold);
}

TEST(Executive, TimeLimitAborts) {
  auto o = FakeMesh::Options();
  o.goal_time_limit_s = 1.0;
  og::Executive e(og::GatewayModel(), o, pg::FloorPose{0.38, 0.0, 0.0});
  og::Actions a = StatusThenGoal(e, 1.0, "slow");
  og::ControlSnapshot s;
  s.base_z = 0.62;
  s.stamp = 2.5;
  e.OnStatus(s, 0.01, &a);
  ASSERT_FALSE(a.updates.empty());
  EXPECT_EQ(a.updates.back().status, GoalStatus::kAborted);
  EXPECT_NE(a.updates.back().reason.find("time limit"), std::string::npos);
}

TEST(Executive, ExecutingAtLeastTwiceASecondOfWallTime) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("w", 0.88, 0.0, 0.0);
  const std::string plan = m.AcceptLatestPlan();
  og::Actions a;
  const std::size_t before = m.updates().size();
  // Sim time stands still (a paused lockstep mesh) while wall time passes 1 s in 50 ms ticks.
  for (int i = 1; i <= 20; ++i) {
    m.exec().OnWallTick(m.wall_ + 0.05 * i, &a);
    m.Take(a);
  }
  int executing = 0;
  for (std::size_t i = before; i < m.updates().size(); ++i)
    executing += m.updates()[i].status == GoalStatus::kExecuting;
  EXPECT_GE(executing, 2);
}

// A goal that arrives before the controller has been heard from (a mesh just started, its
// discovery or DDS Security handshakes not done) while the robot's state already flows: the
// latched plan waits for the controller for first_answer_timeout_wall_s, not the 3 s of a
// controller that is known to be there.
TEST(Executive, FirstPlanWaitsForAControllerNotHeardFromYet) {
  // Robot state every 50 ms of wall time (and 5 ms of sim time) for `seconds`; no status.
  auto robot_only = [](FakeMesh& m, double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / 0.05); ++i) {
      og::Actions a;
      m.wall_ += 0.05;
      m.exec().OnRobotStamp(0.005 * i, m.wall_, &a);
      m.exec().OnWallTick(m.wall_, &a);
      m.Take(a);
    }
  };
  {
    FakeMesh m;
    m.Goal("early", 0.48, 0.0, 0.0);
    ASSERT_FALSE(m.plans().empty());
    robot_only(m, 5.0);  // past plan_answer_timeout_wall_s (3 s)
    ASSERT_TRUE(m.exec().tracker().active()) << m.updates().back().reason;
    m.AcceptLatestPlan();
    m.Status(Phase::kApproach, m.plans().back().plan_id);
    EXPECT_TRUE(m.exec().tracker().active());
  }
  {
    FakeMesh m;
    m.Goal("nobody", 0.48, 0.0, 0.0);
    robot_only(m, 29.0);
    ASSERT_TRUE(m.exec().tracker().active()) << m.updates().back().reason;
    robot_only(m, 2.0);
    ASSERT_FALSE(m.exec().tracker().active());
    EXPECT_EQ(m.updates().back().status, GoalStatus::kAborted);
    EXPECT_NE(m.updates().back().reason.find("no controller status in 30 s"), std::string::npos)
        << m.updates().back().reason;
  }
}

// The controller's status is heard, but its plan reader has not matched the gateway's plan
// writer yet (discovery matches each endpoint pair on its own): the first plan waits
// first_answer_timeout_wall_s; once the controller has answered a plan, the 3 s apply. A status
// showing the controller running the plan answers it too (the result itself may be lost).
TEST(Executive, FirstPlanAnswerWaitsForDiscoveryAndARunningStatusAnswersToo) {
  // Controller status (and robot state) every 50 ms of wall time for `seconds`.
  auto statuses = [](FakeMesh& m, double seconds, Phase phase, const std::string& plan) {
    for (int i = 0; i < static_cast<int>(seconds / 0.05); ++i) {
      m.wall_ += 0.048;
      m.Status(phase, plan);
    }
  };
  {
    FakeMesh m;
    m.Status(Phase::kIdle, "");
    m.GoalPlanned("heard-not-matched", 0.88, 0.0, 0.0);
    ASSERT_EQ(m.plans().size(), 1u);
    statuses(m, 5.0, Phase::kIdle, "");  // past plan_answer_timeout_wall_s (3 s), no answer
    ASSERT_TRUE(m.exec().tracker().active()) << m.updates().back().reason;
    // Answered and run: the next cycle's plan that goes unanswered is ABORTED after the 3 s.
    const std::string first = m.plans().back().plan_id;
    ASSERT_TRUE(m.RunLatestPlan());
    ASSERT_EQ(m.plans().size(), 2u);
    statuses(m, 2.5, Phase::kDone, first);
    ASSERT_TRUE(m.exec().tracker().active()) << m.updates().back().reason;
    statuses(m, 1.0, Phase::kDone, first);
    ASSERT_FALSE(m.exec().tracker().active());
    EXPECT_NE(m.updates().back().reason.find("did not answer the plan within 3 s"), std::string::npos)
        << m.updates().back().reason;
  }
  {
    // The plan result is lost (an event written before the gateway's reader matched), but the
    // controller's status shows it running our plan: that is the answer.
    FakeMesh m;
    m.Status(Phase::kIdle, "");
    m.GoalPlanned("result-lost", 0.88, 0.0, 0.0);
    ASSERT_EQ(m.plans().size(), 1u);
    const std::string plan = m.plans().back().plan_id;
    statuses(m, 1.0, Phase::kApproach, plan);
    statuses(m, 3.0, Phase::kManipulate, plan);
    ASSERT_TRUE(m.exec().tracker().active()) << m.updates().back().reason;
    for (int i = 0; i < 5; ++i) m.Status(Phase::kDone, plan);
    m.StatusUntilPlan(Phase::kDone, plan);
    EXPECT_EQ(m.plans().size(), 2u) << "the cycle did not end into the next plan";
    EXPECT_TRUE(m.exec().tracker().active()) << m.updates().back().reason;
  }
  {
    FakeMesh m;
    m.Status(Phase::kIdle, "");
    m.GoalPlanned("never-answered", 0.48, 0.0, 0.0);
    statuses(m, 29.0, Phase::kIdle, "");
    ASSERT_TRUE(m.exec().tracker().active()) << m.updates().back().reason;
    statuses(m, 2.0, Phase::kIdle, "");
    ASSERT_FALSE(m.exec().tracker().active());
    EXPECT_EQ(m.updates().back().status, GoalStatus::kAborted);
    EXPECT_NE(m.updates().back().reason.find("did not answer the first plan within 30 s"), std::string::npos)
        << m.updates().back().reason;
  }
}

TEST(Executive, RejectsBadOptions) {
  auto o = FakeMesh::Options();
  o.executing_period_s = 1.0;
  EXPECT_THROW(og::Executive(og::GatewayModel(), o, pg::FloorPose{}), std::invalid_argument);
  auto r = FakeMesh::Options();
  r.reach_turn_rad = std::nan("");
  std::string why;
  EXPECT_FALSE(r.IsValid(&why));
  EXPECT_NE(why.find("reach_turn_rad"), std::string::npos) << why;
  r = FakeMesh::Options();
  r.urdf_path = "/nonexistent/robot.urdf";  // the reach check needs the model
  EXPECT_ANY_THROW(og::Executive(og::GatewayModel(), r, pg::FloorPose{}));
  r.arm_reach = false;
  EXPECT_NO_THROW(og::Executive(og::GatewayModel(), r, pg::FloorPose{}));
}

// The robot gateway dies: no robot state and no status; the goal is ABORTED naming the robot
// once robot_silence_wall_s of wall time passed, with a HOLD for the controller.
TEST(Executive, SilentRobotAbortsNamingTheRobot) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("robot-dies", 0.88, 0.0, 0.0);
  const std::string plan = m.AcceptLatestPlan();
  for (int i = 0; i < 10; ++i) m.Status(Phase::kApproach, plan);
  const double last = m.wall_;
  // 0.9 s of silence: still running.
  for (int i = 1; i <= 18; ++i) {
    og::Actions a;
    m.exec().OnWallTick(last + 0.05 * i, &a);
    m.Take(a);
  }
  ASSERT_TRUE(m.exec().tracker().active());
  // Past 1 s: aborted, and the reason names the robot.
  for (int i = 19; i <= 22; ++i) {
    og::Actions a;
    m.exec().OnWallTick(last + 0.05 * i, &a);
    m.Take(a);
  }
  ASSERT_FALSE(m.exec().tracker().active());
  EXPECT_EQ(m.updates().back().status, GoalStatus::kAborted);
  EXPECT_NE(m.updates().back().reason.find("the robot went silent"), std::string::npos) << m.updates().back().reason;
  EXPECT_NE(m.updates().back().reason.find("hrp2_gateway"), std::string::npos) << m.updates().back().reason;
  EXPECT_EQ(m.commands().back().kind, og::CommandKind::kHold);
}

// A robot gateway the operator gateway has never heard may only be undiscovered yet (every
// reader-writer pair matches on its own; with DDS Security each also authenticates), so a goal
// waits robot_discovery_wall_s for the first robot state, not robot_silence_wall_s, and is then
// ABORTED as "no robot". Once the robot is heard, its silence counts from its last state.
TEST(Executive, NeverHeardRobotGetsTheDiscoveryTimeThenAbortsAsNoRobot) {
  FakeMesh m;
  m.robot_heard = false;
  m.Status(Phase::kIdle, "");
  m.Goal("undiscovered", 0.88, 0.0, 0.0);
  ASSERT_FALSE(m.updates().empty());
  EXPECT_EQ(m.updates().front().status, GoalStatus::kAccepted);
  const double accepted = m.wall_;
  const double discovery = FakeMesh::Options().robot_discovery_wall_s;
  ASSERT_GT(discovery, 3.0 * FakeMesh::Options().robot_silence_wall_s);
  // Statuses keep coming (the controller runs); no robot state reaches the gateway.
  while (m.wall_ < accepted + discovery - 0.1) m.Status(Phase::kIdle, "");
  ASSERT_TRUE(m.exec().tracker().active()) << m.updates().back().reason;
  while (m.wall_ < accepted + discovery + 0.1 && m.exec().tracker().active()) m.Status(Phase::kIdle, "");
  ASSERT_FALSE(m.exec().tracker().active());
  EXPECT_EQ(m.updates().back().status, GoalStatus::kAborted);
  EXPECT_NE(m.updates().back().reason.find("no robot: no robot state"), std::string::npos) << m.updates().back().reason;
  EXPECT_NE(m.updates().back().reason.find("hrp2_gateway"), std::string::npos) << m.updates().back().reason;
  // The robot is heard from now on: a new goal is held to robot_silence_wall_s again.
  m.robot_heard = true;
  m.Status(Phase::kIdle, "");
  m.Goal("heard", 0.88, 0.0, 0.0);
  ASSERT_TRUE(m.exec().tracker().active());
  const double last = m.wall_;
  og::Actions a;
  m.exec().OnWallTick(last + FakeMesh::Options().robot_silence_wall_s + 0.05, &a);
  m.Take(a);
  ASSERT_FALSE(m.exec().tracker().active());
  EXPECT_NE(m.updates().back().reason.find("the robot went silent"), std::string::npos) << m.updates().back().reason;
}

// E-stop: the running goal ABORTED naming the source, new goals REJECTED while engaged, accepted
// (after a controller reset) once released.
TEST(Executive, EStopAbortsTheGoalAndRefusesGoalsUntilReleased) {
  FakeMesh m;
  m.Status(Phase::kIdle, "");
  m.GoalPlanned("stopped", 0.88, 0.0, 0.0);
  const std::string plan = m.AcceptLatestPlan();
  og::Actions a;
  for (int i = 0; i < 10; ++i) m.Status(Phase::kApproach, plan);
  m.exec().OnEStop("pendant", true, "operator pressed the button", m.wall_, &a);
  m.Take(a);
  ASSERT_FALSE(m.exec().tracker().active());
  EXPECT_EQ(m.updates().back().status, GoalStatus::kAborted);
  EXPECT_NE(m.updates().back().reason.find("e-stop engaged by 'pendant': operator pressed the button"),
            std::string::npos)
      << m.updates().back().reason;
  EXPECT_EQ(m.commands().back().kind, og::CommandKind::kHold);
  EXPECT_TRUE(m.exec().EStopEngaged());
  // A valid goal while engaged: REJECTED, nothing sent.
  const std::size_t plans = m.plans().size(), commands = m.commands().size();
  m.Goal("while-stopped", 0.88, 0.0, 0.0);
  EXPECT_EQ(m.updates().back().status, GoalStatus::kRejected);
  EXPECT_NE(m.updates().back().reason.find("e-stop is engaged by 'pendant'"), std::string::npos)
      << m.updates().back().reason;
  EXPECT_EQ(m.plans().size(), plans);
  EXPECT_EQ(m.commands().size(), commands);
  // Another source releasing does not release 'pendant'.
  m.exec().OnEStop("other", false, "", m.wall_, &a);
  EXPECT_TRUE(m.exec().EStopEngaged());
  m.exec().OnEStop("pendant", false, "", m.wall_, &a);
  m.Take(a);
  EXPECT_FALSE(m.exec().EStopEngaged());
  m.Status(Phase::kIdle, "", -1, "held by command");
  m.Goal("after", 0.88, 0.0, 0.0);
  EXPECT_EQ(m.StatusesOf("after"), std::vector<GoalStatus>{GoalStatus::kAccepted});
  EXPECT_EQ(m.commands().back().kind, og::CommandKind::kReset);
}
