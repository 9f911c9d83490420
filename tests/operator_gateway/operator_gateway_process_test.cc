// The operator gateway across processes (issue 7): hrp2_gateway (Bullet, lockstep),
// pivot_control, pivot_estimator (when built) and operator_gateway on a private domain each
// (60-69, tests/README.md), driven over the public API topics like any operator client.
// Ground truth is read HERE, by the test, to check that nothing moved; the services never read
// it.
//
// The goals that must SUCCEED run in ./pivot test as scenes (tests/scenarios goal_scenario_test:
// half a metre ahead, two in a row, preemption). The DISABLED_ cases below are the same goals
// driven from here, run by hand with --gtest_also_run_disabled_tests; of them, "ahead and left"
// and "30 degrees in place" (with the default 2 cm; the scene goal-turn-in-place asks for 6 cm
// and succeeds) still end ABORTED / refused (issue 7, README.md has the figures).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <unistd.h>

#include <pivot_idl/control.h>
#include <pivot_idl/controlPubSubTypes.h>
#include <pivot_idl/operator_api.h>
#include <pivot_idl/operator_apiPubSubTypes.h>
#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/mesh/node.h"
#include "pivot/mesh/profiles.h"
#include "pivot/operator_gateway/idl_adapters.h"
#include "pivot/testing/subprocess.h"

namespace {

using namespace std::chrono_literals;
namespace api = pivot::api;
namespace ctl = pivot::control;
using pivot::testing::Subprocess;
using pivot::testing::WaitUntil;

struct Truth {
  double stamp = 0.0;
  double box_x = 0.0, box_y = 0.0, box_yaw = 0.0, box_tilt = 0.0;
  double base_z = 0.0;
  double base_x = 0.0, base_y = 0.0;
  bool fell = false;
};

// The test's DDS presence: operator endpoints plus read-only views of status and truth.
class Operator {
 public:
  explicit Operator(int domain) : node_(pivot::mesh::Node::Options::For("operator_gateway_test", domain)) {
    pivot::operator_gateway::LoadOperatorProfiles();
    goal_writer_ = &node_.CreateWriter<api::MoveBoxGoalPubSubType>("pivot/api/goal", pivot::operator_gateway::kGoalProfile);
    cancel_writer_ = &node_.CreateWriter<api::CancelGoalPubSubType>("pivot/api/cancel", pivot::operator_gateway::kGoalProfile);
    state_reader_ = &node_.CreateReader<api::GoalStatePubSubType>(
        "pivot/api/goal_state", pivot::operator_gateway::kGoalStateProfile,
        [this](const api::GoalState& s, const pivot::mesh::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          states_.push_back(s);
        });
    node_.CreateReader<ctl::ControlStatusPubSubType>(
        "pivot/control/status", pivot::mesh::profile::kStream,
        [this](const ctl::ControlStatus& s, const pivot::mesh::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          status_ = s;
          ++status_count_;
          if (!s.plan_id().to_string().empty()) plan_ids_.insert(s.plan_id().to_string());
        });
    node_.CreateReader<pivot::robot::GroundTruthPubSubType>(
        "pivot/sim/ground_truth", pivot::mesh::profile::kStream,
        [this](const pivot::robot::GroundTruth& t, const pivot::mesh::SampleMeta&) {
          Truth tr;
          tr.stamp = t.stamp();
          tr.box_x = t.box().position().x();
          tr.box_y = t.box().position().y();
          const auto& q = t.box().orientation();
          // Heading of the box x axis and tilt of its z axis.
          const double xx = 1 - 2 * (q.y() * q.y() + q.z() * q.z()), xy = 2 * (q.x() * q.y() + q.w() * q.z());
          tr.box_yaw = std::atan2(xy, xx);
          tr.box_tilt = std::acos(std::min(1.0, 1 - 2 * (q.x() * q.x() + q.y() * q.y())));
          tr.base_x = t.base().position().x();
          tr.base_y = t.base().position().y();
          tr.base_z = t.base().position().z();
          tr.fell = t.fell();
          std::lock_guard<std::mutex> lock(mutex_);
          if (!have_truth_) first_truth_ = tr;
          have_truth_ = true;
          truth_ = tr;
          fell_ = fell_ || tr.fell;
        });
  }

  bool Ready() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_count_ > 20 && have_truth_ && goal_writer_->MatchedReaders() > 0 &&
           cancel_writer_->MatchedReaders() > 0 && state_reader_->MatchedWriters() > 0;
  }

  void Send(const std::string& id, double x, double y, double yaw, double tol = 0.0, double yaw_tol = 0.0) {
    api::MoveBoxGoal g;
    g.goal_id(id);
    g.target().x(x);
    g.target().y(y);
    g.target().yaw(yaw);
    g.position_tolerance(tol);
    g.yaw_tolerance(yaw_tol);
    goal_writer_->Write(g);
  }
  void Cancel(const std::string& id) {
    api::CancelGoal c;
    c.goal_id(id);
    cancel_writer_->Write(c);
  }

  std::vector<api::GoalState> StatesOf(const std::string& id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<api::GoalState> out;
    for (const auto& s : states_)
      if (s.goal_id().to_string() == id) out.push_back(s);
    return out;
  }
  // First state of `id` with `status` (after `from` earlier states of that id), if any.
  std::optional<api::GoalState> Find(const std::string& id, api::GoalStatus status, std::size_t from = 0) const {
    const auto all = StatesOf(id);
    for (std::size_t i = from; i < all.size(); ++i)
      if (all[i].status() == status) return all[i];
    return std::nullopt;
  }
  bool WaitFor(const std::string& id, api::GoalStatus status, std::chrono::milliseconds timeout,
               std::size_t from = 0) const {
    return WaitUntil([&] { return Find(id, status, from).has_value(); }, timeout);
  }
  // The gateway took the goal: any state of `id` but REJECTED (keep-last 1 per goal: an
  // ACCEPTED superseded before it reached us is never delivered).
  bool WaitAccepted(const std::string& id, std::chrono::milliseconds timeout) const {
    return WaitUntil([&] {
      for (const auto& s : StatesOf(id))
        if (s.status() != api::GOAL_REJECTED) return true;
      return false;
    }, timeout);
  }
  ctl::ControlStatus Status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }
  std::set<std::string> PlanIds() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return plan_ids_;
  }
  Truth LatestTruth() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_;
  }
  Truth FirstTruth() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return first_truth_;
  }
  bool Fell() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return fell_;
  }
  // Waits until the sim clock advanced by `dt` seconds.
  bool WaitSim(double dt, std::chrono::milliseconds timeout) const {
    const double t0 = LatestTruth().stamp;
    return WaitUntil([&] { return LatestTruth().stamp >= t0 + dt; }, timeout);
  }

 private:
  mutable std::mutex mutex_;
  std::vector<api::GoalState> states_;
  ctl::ControlStatus status_;
  long status_count_ = 0;
  std::set<std::string> plan_ids_;
  Truth truth_, first_truth_;
  bool have_truth_ = false, fell_ = false;
  pivot::mesh::Node node_;
  pivot::mesh::Writer<api::MoveBoxGoalPubSubType>* goal_writer_ = nullptr;
  pivot::mesh::Writer<api::CancelGoalPubSubType>* cancel_writer_ = nullptr;
  pivot::mesh::ReaderBase* state_reader_ = nullptr;
};

// The four services of the scene on `domain`, logs in a fresh folder.
class Mesh {
 public:
  explicit Mesh(int domain) : dir_(pivot::testing::MakeTempDir("operator_gateway_" + std::to_string(domain))) {
    const std::string d = std::to_string(domain);
    Start({"hrp2_gateway", "--domain", d, "--mode", "lockstep", "--seed", "1", "--force-noise", "0.5",
           "--box-size", "0.2", "0.35", "1.2", "--box-mass", "3", "--box-pose", "0.38", "0", "0",
           "--box-friction", "0.5"});
    Start({"pivot_control", "--domain", d});
    if (access((pivot::testing::BinDir() + "/pivot_estimator").c_str(), X_OK) == 0)
      Start({"pivot_estimator", "--domain", d});
    Start({"operator_gateway", "--domain", d, "--box-size", "0.2", "0.35", "1.2", "--box-pose", "0.38", "0",
           "0", "--box-mass", "3"});
  }
  std::string Logs() const {
    std::string all;
    for (const auto& p : procs_) all += "----\n" + p->Output().substr(p->Output().size() > 6000 ? p->Output().size() - 6000 : 0);
    return all + "\n(logs in " + dir_ + ")";
  }
  std::string GatewayLog() const { return procs_.back()->Output(); }
  bool AllRunning() const {
    for (const auto& p : procs_)
      if (!p->running()) return false;
    return true;
  }

 private:
  void Start(std::vector<std::string> argv) {
    const std::string log = dir_ + "/" + argv[0] + ".log";
    procs_.push_back(std::make_unique<Subprocess>(std::move(argv),
                                                  std::vector<std::pair<std::string, std::string>>{}, log));
  }
  std::string dir_;
  std::vector<std::unique_ptr<Subprocess>> procs_;
};

constexpr auto kUp = 60s;

std::string ReasonOf(const std::optional<api::GoalState>& s) { return s ? s->reason().to_string() : "(none)"; }

}  // namespace

// Bad goals are REJECTED with reasons and nothing else happens; the next good goal is accepted.
TEST(OperatorGatewayProcess, BadGoalsAreRejectedAndNothingMoves) {
  Mesh mesh(60);
  Operator op(60);
  ASSERT_TRUE(WaitUntil([&] { return op.Ready(); }, kUp)) << mesh.Logs();
  ASSERT_TRUE(op.WaitSim(0.5, 30s));
  const Truth before = op.LatestTruth();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Bad {
    std::string id;
    double x, y, yaw, tol;
    std::string words;
  };
  const std::vector<Bad> bad = {
      {"bad-nan", nan, 0.0, 0.0, 0.0, "not a finite number (NaN)"},
      {"bad-far", 50.38, 0.0, 0.0, 0.0, "reachable floor area"},
      {"", 0.88, 0.0, 0.0, 0.0, "goal id is empty"},
      {"bad-negative-tolerance", 0.88, 0.0, 0.0, -0.01, "position tolerance is negative"},
      {"bad-behind", 0.0, 0.0, 0.0, 0.0, "behind"},
  };
  for (const Bad& b : bad) {
    op.Send(b.id, b.x, b.y, b.yaw, b.tol);
    ASSERT_TRUE(op.WaitFor(b.id, api::GOAL_REJECTED, 10s)) << b.id << "\n" << mesh.Logs();
    const auto r = op.Find(b.id, api::GOAL_REJECTED);
    EXPECT_NE(r->reason().to_string().find(b.words), std::string::npos) << b.id << ": " << r->reason();
    EXPECT_FALSE(op.Find(b.id, api::GOAL_ACCEPTED)) << b.id;
  }
  // Duplicate id: a good goal under an id already used (rejected above).
  const std::size_t earlier = op.StatesOf("bad-far").size();
  op.Send("bad-far", 0.88, 0.0, 0.0);
  ASSERT_TRUE(op.WaitFor("bad-far", api::GOAL_REJECTED, 10s, earlier)) << mesh.Logs();
  EXPECT_NE(ReasonOf(op.Find("bad-far", api::GOAL_REJECTED, earlier)).find("already used"), std::string::npos)
      << ReasonOf(op.Find("bad-far", api::GOAL_REJECTED, earlier));
  EXPECT_FALSE(op.Find("bad-far", api::GOAL_ACCEPTED));
  // Nothing else happened: no plan reached the controller, the robot stands, the box is still.
  ASSERT_TRUE(op.WaitSim(1.0, 30s));
  EXPECT_TRUE(op.PlanIds().empty()) << *op.PlanIds().begin();
  EXPECT_EQ(op.Status().phase(), ctl::PHASE_IDLE);
  const Truth after = op.LatestTruth();
  EXPECT_LT(std::hypot(after.box_x - before.box_x, after.box_y - before.box_y), 1e-3);
  EXPECT_LT(std::abs(after.box_yaw - before.box_yaw), 1e-3);
  EXPECT_FALSE(op.Fell());
  // The next good goal is accepted and runs.
  op.Send("good", 0.88, 0.0, 0.0);
  ASSERT_TRUE(op.WaitAccepted("good", 10s)) << mesh.Logs();
  ASSERT_TRUE(op.WaitFor("good", api::GOAL_EXECUTING, 20s)) << mesh.Logs();
  ASSERT_TRUE(WaitUntil([&] { return op.Status().plan_id().to_string().rfind("good#", 0) == 0 &&
                                     op.Status().phase() != ctl::PHASE_IDLE; }, 30s))
      << mesh.Logs();
  op.Cancel("good");
  EXPECT_TRUE(op.WaitFor("good", api::GOAL_CANCELED, 10s)) << mesh.Logs();
  EXPECT_TRUE(mesh.AllRunning()) << mesh.Logs();
}

// `pivot move --relative` on a fresh mesh: no goal ran and nothing measured the box yet, so the
// target is taken from the gateway's own box belief (pivot/operator/box_belief, here its
// --box-pose). Only the gateway runs (domain 66): the goal is then ACCEPTED and ABORTED for want
// of a robot, and what is checked is the target the command resolved and sent.
TEST(OperatorGatewayProcess, RelativeGoalOnAFreshMeshUsesTheGatewaysBoxPose) {
  const std::string dir = pivot::testing::MakeTempDir("operator-gateway-relative");
  Subprocess gateway({"operator_gateway", "--domain", "66", "--box-pose", "0.5", "0.1", "0.2"}, {},
                     dir + "/operator_gateway.log");
  const auto move = pivot::testing::RunCommand({"pivot", "--domain", "66", "move", "--relative", "0.1", "0.05",
                                                "0.1", "--id", "relative-1", "--answer-timeout", "20"},
                                               {}, 60s);
  EXPECT_NE(move.output.find("relative to the box at (0.500, 0.100, 0.200 rad), the gateway's configured box pose"),
            std::string::npos)
      << move.output << "\n--- gateway ---\n" << gateway.Output();
  // x = 0.5 + cos(0.2) 0.1 - sin(0.2) 0.05, y = 0.1 + sin(0.2) 0.1 + cos(0.2) 0.05, yaw 0.2 + 0.1.
  EXPECT_NE(move.output.find("goal 'relative-1': box to (0.588, 0.169, 0.300 rad)"), std::string::npos)
      << move.output;
  EXPECT_NE(move.output.find("ACCEPTED"), std::string::npos) << move.output;
}

// Cancel mid-goal: CANCELED, the controller holds, the robot stands and holds still.
TEST(OperatorGatewayProcess, CancelMidGoalHoldsTheRobotStanding) {
  Mesh mesh(61);
  Operator op(61);
  ASSERT_TRUE(WaitUntil([&] { return op.Ready(); }, kUp)) << mesh.Logs();
  op.Send("to-cancel", 0.88, 0.0, 0.0);
  ASSERT_TRUE(op.WaitAccepted("to-cancel", 10s)) << mesh.Logs();
  ASSERT_TRUE(WaitUntil([&] { return op.Status().phase() == ctl::PHASE_MANIPULATE; }, 90s)) << mesh.Logs();
  ASSERT_TRUE(op.WaitSim(0.5, 30s));  // inside the first primitive
  op.Cancel("to-cancel");
  ASSERT_TRUE(op.WaitFor("to-cancel", api::GOAL_CANCELED, 10s)) << mesh.Logs();
  const auto states = op.StatesOf("to-cancel");
  int terminal = 0;
  for (const auto& s : states)
    terminal += s.status() == api::GOAL_SUCCEEDED || s.status() == api::GOAL_ABORTED || s.status() == api::GOAL_CANCELED;
  EXPECT_EQ(terminal, 1);
  // Holding: over 2 s of sim time the robot stays up and its waist keeps still.
  ASSERT_TRUE(op.WaitSim(0.3, 30s));
  const Truth t0 = op.LatestTruth();
  ASSERT_TRUE(op.WaitSim(2.0, 60s)) << mesh.Logs();
  const Truth t1 = op.LatestTruth();
  EXPECT_FALSE(op.Fell());
  EXPECT_GT(t1.base_z, 0.55);
  EXPECT_LT(std::hypot(t1.base_x - t0.base_x, t1.base_y - t0.base_y), 0.01);
  EXPECT_LT(t1.box_tilt, 0.2) << "the box fell over";
  // A cancel for the finished goal and for an unknown goal change nothing.
  op.Cancel("to-cancel");
  op.Cancel("never-sent");
  ASSERT_TRUE(op.WaitSim(0.5, 30s));
  EXPECT_EQ(op.StatesOf("to-cancel").size(), states.size());
  EXPECT_TRUE(op.StatesOf("never-sent").empty());
  EXPECT_TRUE(mesh.AllRunning()) << mesh.Logs();
}

// Preemption: a second goal while the first runs -> first CANCELED, second runs.
TEST(OperatorGatewayProcess, SecondGoalPreemptsTheFirst) {
  Mesh mesh(62);
  Operator op(62);
  ASSERT_TRUE(WaitUntil([&] { return op.Ready(); }, kUp)) << mesh.Logs();
  op.Send("first", 0.88, 0.0, 0.0);
  ASSERT_TRUE(op.WaitAccepted("first", 10s)) << mesh.Logs();
  ASSERT_TRUE(WaitUntil([&] { return op.Status().phase() == ctl::PHASE_MANIPULATE; }, 90s)) << mesh.Logs();
  op.Send("second", 0.68, 0.05, 0.0);
  ASSERT_TRUE(op.WaitFor("first", api::GOAL_CANCELED, 10s)) << mesh.Logs();
  ASSERT_TRUE(op.WaitAccepted("second", 10s)) << mesh.Logs();
  // The second goal's own plan runs on the controller.
  ASSERT_TRUE(WaitUntil([&] {
    const auto s = op.Status();
    return s.plan_id().to_string().rfind("second#", 0) == 0 &&
           (s.phase() == ctl::PHASE_APPROACH || s.phase() == ctl::PHASE_GRASP || s.phase() == ctl::PHASE_MANIPULATE);
  }, 60s)) << mesh.Logs();
  ASSERT_TRUE(op.WaitFor("second", api::GOAL_EXECUTING, 10s));
  EXPECT_FALSE(op.Find("first", api::GOAL_ABORTED));
  EXPECT_FALSE(op.Find("first", api::GOAL_SUCCEEDED));
  EXPECT_FALSE(op.Fell());
  op.Cancel("second");
  EXPECT_TRUE(op.WaitFor("second", api::GOAL_CANCELED, 10s)) << mesh.Logs();
  EXPECT_TRUE(mesh.AllRunning()) << mesh.Logs();
}

namespace {
// Runs one goal to its end and reports the final truth error (the figures of README.md).
void RunGoalToTheEnd(int domain, const std::string& id, double x, double y, double yaw,
                     std::chrono::seconds timeout) {
  Mesh mesh(domain);
  Operator op(domain);
  ASSERT_TRUE(WaitUntil([&] { return op.Ready(); }, kUp)) << mesh.Logs();
  op.Send(id, x, y, yaw);
  ASSERT_TRUE(op.WaitAccepted(id, 10s)) << mesh.Logs();
  const bool ended = WaitUntil([&] {
    return op.Find(id, api::GOAL_SUCCEEDED) || op.Find(id, api::GOAL_ABORTED) || op.Find(id, api::GOAL_CANCELED);
  }, timeout);
  ASSERT_TRUE(op.WaitSim(0.5, 30s));
  const Truth t = op.LatestTruth();
  const auto states = op.StatesOf(id);
  const double err = std::hypot(t.box_x - x, t.box_y - y);
  const double err_yaw = std::abs(std::remainder(t.box_yaw - yaw, 2 * M_PI));
  std::printf("goal %s: ended %d, last %d '%s', steps %u/%u, truth box (%.4f, %.4f, %.4f), error %.4f m, %.4f rad; "
              "gateway's box (%.4f, %.4f, %.4f); sim %.1f s\n",
              id.c_str(), ended, states.empty() ? -1 : static_cast<int>(states.back().status()),
              states.empty() ? "" : states.back().reason().c_str(), states.empty() ? 0u : states.back().steps_done(),
              states.empty() ? 0u : states.back().steps_planned(), t.box_x, t.box_y, t.box_yaw, err, err_yaw,
              states.empty() ? 0.0 : states.back().box().x(), states.empty() ? 0.0 : states.back().box().y(),
              states.empty() ? 0.0 : states.back().box().yaw(), t.stamp);
  ASSERT_TRUE(ended) << mesh.Logs();
  EXPECT_TRUE(op.Find(id, api::GOAL_SUCCEEDED)) << states.back().reason().to_string() << "\n" << mesh.GatewayLog();
  EXPECT_LE(err, 0.02);
  EXPECT_LE(err_yaw, 0.05);
  EXPECT_FALSE(op.Fell());
}
}  // namespace

TEST(OperatorGatewayProcessSucceeds, DISABLED_HalfMetreAhead) { RunGoalToTheEnd(63, "ahead", 0.88, 0.0, 0.0, 400s); }
TEST(OperatorGatewayProcessSucceeds, DISABLED_AheadAndLeft) { RunGoalToTheEnd(64, "left", 0.68, 0.15, 0.0, 400s); }
TEST(OperatorGatewayProcessSucceeds, DISABLED_ThirtyDegreesInPlace) {
  RunGoalToTheEnd(65, "turn", 0.38, 0.0, 30.0 * M_PI / 180.0, 400s);
}
