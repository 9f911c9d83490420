// operator_gateway: "move the box to this pose" over DDS (DESIGN §3, issue 7).
//
// Topics (README topic table):
//   reads  pivot/api/goal (MoveBoxGoal, event: reliable, volatile)
//   reads  pivot/api/cancel (CancelGoal, event: reliable, volatile)
//   writes pivot/api/goal_state (GoalState, latched: reliable, transient-local, keep-last 1 per goal)
//   writes pivot/control/plan (PivotPlan, latched) one pivot cycle at a time
//   reads  pivot/control/plan_result (PlanResult, event)
//   writes pivot/control/command (ControlCommand, event): hold on cancel, reset before a plan
//   reads  pivot/control/status (ControlStatus, stream): phase, box estimate, waist pose
//   reads  pivot/robot/state (RobotState, stream): its stamp only (sim-time deadman; its
//          silence in wall time aborts the goal naming the robot)
//   reads  pivot/safety/estop (EStop, latched): engaged -> the active goal ABORTED, new goals
//          REJECTED until every source released it
//   writes pivot/operator/box_belief (gateway::BoxBelief, latched): the box pose the next goal
//          would be planned from, when it changes by more than 0.1 mm / 0.1 mrad (at most
//          every 0.2 s) or its source changes; `pivot move --relative` resolves against it
// Never pivot/sim/ground_truth.
//
// Every reader decodes through Tolerant<> (pivot/mesh/tolerant_type.h): a sample of garbage bytes is
// dropped and counted (heartbeat counter `undecodable_samples`), never thrown into Fast DDS.
//
// Threads: DDS listener threads only copy what arrives into an inbox (a FIFO for goals, cancels
// and plan results; one latest-value slot each for status and robot stamp, and one for the
// first status at or after each plan grid point, which plans are made from) and wake the
// executive thread (Run), which owns the Executive, plans (about 1 ms, at most ~100 ms) and
// writes every answer. Nothing blocks a listener thread.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <variant>

#include <pivot_idl/control.h>
#include <pivot_idl/controlPubSubTypes.h>
#include <pivot_idl/gateway.h>
#include <pivot_idl/gatewayPubSubTypes.h>
#include <pivot_idl/operator_api.h>
#include <pivot_idl/operator_apiPubSubTypes.h>
#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>
#include <pivot_idl/safety.h>
#include <pivot_idl/safetyPubSubTypes.h>

#include "pivot/mesh/profiles.h"
#include "pivot/mesh/service.h"
#include "pivot/mesh/test_transport.h"
#include "pivot/mesh/tolerant_type.h"
#include "pivot/operator_gateway/idl_adapters.h"

namespace {

using namespace pivot::mesh;
namespace og = pivot::operator_gateway;
namespace pg = pivot::pivot_geometry;
namespace api = pivot::api;
namespace ctl = pivot::control;
using Clock = std::chrono::steady_clock;

// goal_state instances kept registered. The gateway's own profile has room for 5000, but a
// client reading with Fast DDS's default resource limits (10 instances) would stop taking new
// goal ids, so the oldest finished goals are unregistered beyond this many.
constexpr std::size_t kKeptGoalInstances = 8;

struct CancelEvent {
  std::string goal_id;
};
struct EStopEvent {
  std::string source;
  bool engaged = false;
  std::string reason;
};
// A planned cycle's arm-reach verdict, from the worker thread (Executive::RunReachJob).
struct ReachDoneEvent {
  og::Executive::ReachVerdict verdict;
};
using Event = std::variant<og::GoalRequest, CancelEvent, og::PlanAnswer, EStopEvent, ReachDoneEvent>;

class OperatorGateway : public Service {
 public:
  OperatorGateway(og::GatewayModel model, og::ExecutiveOptions options, pg::FloorPose box)
      : grid_s_(options.plan_start_grid_s), executive_(std::move(model), std::move(options), box),
        t0_(Clock::now()) {}
  ~OperatorGateway() override {
    if (reach_thread_.joinable()) reach_thread_.join();  // Run's end joins it; this if Run threw
  }

  void OnConfigure(ServiceContext& context) override {
    auto& node = context.node;
    og::LoadOperatorProfiles();
    state_writer_ = &node.CreateWriter<api::GoalStatePubSubType>("pivot/api/goal_state", og::kGoalStateProfile);
    plan_writer_ = &node.CreateWriter<ctl::PivotPlanPubSubType>("pivot/control/plan", profile::kLatched);
    command_writer_ = &node.CreateWriter<ctl::ControlCommandPubSubType>("pivot/control/command", profile::kEvent);
    belief_writer_ = &node.CreateWriter<pivot::gateway::BoxBeliefPubSubType>(og::kBoxBeliefTopic, profile::kLatched);
    node.CreateReader<pivot::mesh::Tolerant<api::MoveBoxGoalPubSubType>>(
        "pivot/api/goal", og::kGoalProfile,
        [this](const api::MoveBoxGoal& g, const SampleMeta&) { Push(og::FromIdl(g)); });
    node.CreateReader<pivot::mesh::Tolerant<api::CancelGoalPubSubType>>(
        "pivot/api/cancel", og::kGoalProfile,
        [this](const api::CancelGoal& c, const SampleMeta&) { Push(CancelEvent{c.goal_id().to_string()}); });
    node.CreateReader<pivot::mesh::Tolerant<pivot::safety::EStopPubSubType>>(
        "pivot/safety/estop", profile::kLatched, [this](const pivot::safety::EStop& e, const SampleMeta&) {
          Push(EStopEvent{e.source().to_string(), e.engaged(), e.reason().to_string()});
        });
    node.CreateReader<pivot::mesh::Tolerant<ctl::PlanResultPubSubType>>(
        "pivot/control/plan_result", profile::kEvent,
        [this](const ctl::PlanResult& r, const SampleMeta&) { Push(og::FromIdl(r)); });
    node.CreateReader<pivot::mesh::Tolerant<ctl::ControlStatusPubSubType>>(
        "pivot/control/status", profile::kStream,
        [this](const ctl::ControlStatus& s, const SampleMeta&) {
          og::ControlSnapshot snap = og::FromIdl(s);  // outside the lock
          {
            std::lock_guard<std::mutex> lock(mutex_);
            // The first status at or after each plan grid point is kept apart from the
            // latest-value slot: plans are made from it (ExecutiveOptions::plan_start_grid_s).
            if (grid_s_ > 0.0 && og::ReachedGridPoint(snap.stamp, og::NextGridPoint(last_stamp_, grid_s_))) {
              grid_status_ = snap;
              grid_fresh_ = true;
            }
            last_stamp_ = snap.stamp;
            status_ = std::move(snap);
            status_fresh_ = true;
          }
          cv_.notify_one();
        });
    node.CreateReader<pivot::mesh::Tolerant<pivot::robot::RobotStatePubSubType>>(
        "pivot/robot/state", profile::kStream,
        [this](const pivot::robot::RobotState& s, const SampleMeta&) {
          const double arrival = Wall();
          std::lock_guard<std::mutex> lock(mutex_);
          robot_stamp_ = s.stamp();
          robot_arrival_ = arrival;
          robot_fresh_ = true;
        });
    goals_ = &context.counters.Get("goals");
    rejected_ = &context.counters.Get("goals_rejected");
    plans_ = &context.counters.Get("plans_sent");
    undecodable_ = &context.counters.Get("undecodable_samples");
    context.set_detail("idle");
    PublishBelief(true);
  }

  int Run(ServiceContext& context) override {
    std::deque<Event> events;
    og::ControlSnapshot status, grid_status;
    while (!context.stop.stop_requested()) {
      bool have_status = false, have_grid_status = false;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait_for(lock, std::chrono::milliseconds(50),
                     [&] { return !inbox_.empty() || status_fresh_ || context.stop.stop_requested(); });
        events.swap(inbox_);
        if (status_fresh_) {
          status = status_;
          status_fresh_ = false;
          have_status = true;
        }
        if (grid_fresh_) {
          grid_status = grid_status_;
          grid_fresh_ = false;
          // The executive sees statuses in order; the latest is the grid one most of the time.
          have_grid_status = grid_status.stamp < status.stamp;
        }
      }
      context.loop.BeginCycle();
      og::Actions actions;
      for (auto& e : events) {
        const double wall = Wall();
        if (auto* g = std::get_if<og::GoalRequest>(&e)) {
          ++*goals_;
          spdlog::info("goal '{}': target ({:.3f}, {:.3f}, {:.3f}) tolerances {} m / {} rad", g->goal_id,
                       g->target.x, g->target.y, g->target.yaw, g->position_tolerance, g->yaw_tolerance);
          executive_.OnGoal(*g, wall, &actions);
        } else if (auto* c = std::get_if<CancelEvent>(&e)) {
          spdlog::info("cancel '{}'", c->goal_id);
          executive_.OnCancel(c->goal_id, wall, &actions);
        } else if (auto* r = std::get_if<og::PlanAnswer>(&e)) {
          executive_.OnPlanResult(*r, wall, &actions);
        } else if (auto* d = std::get_if<ReachDoneEvent>(&e)) {
          reach_busy_ = false;
          executive_.OnReachResult(d->verdict, wall, &actions);
        } else if (auto* x = std::get_if<EStopEvent>(&e)) {
          if (x->engaged) {
            spdlog::warn("e-stop engaged by '{}': {}", x->source, x->reason);
          } else {
            spdlog::warn("e-stop released by '{}'", x->source);
          }
          executive_.OnEStop(x->source, x->engaged, x->reason, wall, &actions);
          context.set_detail(executive_.EStopEngaged() ? "e-stop engaged" : "idle");
        }
        Publish(context, &actions);
      }
      events.clear();
      if (have_status) {
        // Said once: on a secure mesh the PKI handshake with pivot_control can take tens of
        // seconds on a loaded machine, and an operator (or a test) wants to know when it is done.
        if (!controller_heard_) spdlog::info("pivot/control/status: controller heard (t {:.3f})", status.stamp);
        controller_heard_ = true;
        if (have_grid_status) executive_.OnStatus(grid_status, Wall(), &actions);
        executive_.OnStatus(status, Wall(), &actions);
      }
      // The robot's latest stamp is taken just before the wall-clock checks, with the wall time
      // it ARRIVED at: the robot-silence verdict must measure the robot, not a pause of this
      // thread (planning, a slow write) between the arrival and now.
      bool have_stamp = false;
      double stamp = 0.0, arrival = 0.0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (robot_fresh_) {
          stamp = robot_stamp_;
          arrival = robot_arrival_;
          robot_fresh_ = false;
          have_stamp = true;
        }
      }
      if (have_stamp) {
        // Said once, like the controller: the robot gateway is another participant with its own
        // handshake, and the controller being heard says nothing about it.
        if (!robot_heard_) spdlog::info("pivot/robot/state: robot heard (t {:.3f})", stamp);
        robot_heard_ = true;
        executive_.OnRobotStamp(stamp, arrival, &actions);
      }
      executive_.OnWallTick(Wall(), &actions);
      Publish(context, &actions);
      StartReachJob();
      PublishBelief(false);
      context.loop.EndCycle();
      ReportUndecodable();
    }
    if (reach_thread_.joinable()) reach_thread_.join();
    return 0;
  }

  void OnDeactivate(ServiceContext&) override {
    state_writer_->WaitForAcknowledgments(std::chrono::seconds(1));
    command_writer_->WaitForAcknowledgments(std::chrono::seconds(1));
  }

 private:
  // Garbage samples dropped by the Tolerant<> readers: on the heartbeat, and logged at most once
  // a second (a flood must not turn into a flood of log lines).
  void ReportUndecodable() {
    const std::uint64_t n = pivot::mesh::UndecodableSamples().load(std::memory_order_relaxed);
    undecodable_->store(n);
    if (n != undecodable_logged_ && Wall() - undecodable_log_wall_ >= 1.0) {
      spdlog::warn("{} samples that do not decode dropped so far (garbage on a topic this gateway reads)", n);
      undecodable_logged_ = n;
      undecodable_log_wall_ = Wall();
    }
  }

  double Wall() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }

  // A planned cycle's arm-reach job runs on its own thread (tens of milliseconds of IK), so
  // goals, cancels and statuses are answered meanwhile; its verdict comes back through the
  // inbox. One at a time (the evaluator is the executive's).
  void StartReachJob() {
    if (reach_busy_) return;
    std::optional<og::Executive::ReachJob> job = executive_.TakeReachJob();
    if (!job) return;
    if (reach_thread_.joinable()) reach_thread_.join();  // its verdict is in: the thread is ending
    reach_busy_ = true;
    reach_thread_ = std::thread([this, j = std::move(*job)] { Push(ReachDoneEvent{executive_.RunReachJob(j)}); });
  }

  void Push(Event e) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      inbox_.push_back(std::move(e));
    }
    cv_.notify_one();
  }

  void Publish(ServiceContext& context, og::Actions* a) {
    for (const og::GoalUpdate& u : a->updates) {
      if (u.status != og::GoalStatus::kExecuting) {
        spdlog::info("goal '{}' {}{}{} (box {:.3f}, {:.3f}, {:.3f}; steps {}/{})", u.goal_id,
                     og::GoalStatusName(u.status), u.reason.empty() ? "" : ": ", u.reason, u.box.x, u.box.y,
                     u.box.yaw, u.steps_done, u.steps_planned);
        context.set_detail(u.goal_id + " " + og::GoalStatusName(u.status));
      }
      if (u.status == og::GoalStatus::kRejected) ++*rejected_;
      const api::GoalState msg = og::ToIdl(u);
      state_writer_->Write(msg);
      Remember(u.goal_id);
    }
    for (const og::CommandRequest& c : a->commands) {
      spdlog::info("controller command {}: {}", c.kind == og::CommandKind::kHold ? "HOLD" : "RESET", c.reason);
      command_writer_->Write(og::ToIdl(c, ++command_seq_));
    }
    for (const og::PlanRequest& p : a->plans) {
      try {
        const ctl::PivotPlan plan = og::ToIdl(p, executive_.model());
        spdlog::info("plan '{}': {} items from box ({:.3f}, {:.3f}, {:.3f}), start at t {:.3f}", p.plan_id,
                     p.items.size(), p.box_pose.x, p.box_pose.y, p.box_pose.yaw, p.start_time);
        if (!p.note.empty()) spdlog::info("plan '{}': {}", p.plan_id, p.note);
        plan_writer_->Write(plan);
        ++*plans_;
      } catch (const std::exception& e) {
        // A cycle is at most 2 primitives and a few steps: far below 64 items.
        spdlog::error("plan '{}' not sent: {}", p.plan_id, e.what());
      }
    }
    a->updates.clear();
    a->commands.clear();
    a->plans.clear();
  }

  void PublishBelief(bool force) {
    const pg::FloorPose& b = executive_.box_pose();
    const std::string source = executive_.box_source();
    const bool moved = std::abs(b.x - belief_.x()) > 1e-4 || std::abs(b.y - belief_.y()) > 1e-4 ||
                       std::abs(b.yaw - belief_.yaw()) > 1e-4;
    if (!force && source == belief_.source().to_string() && !(moved && Wall() - belief_wall_ >= 0.2)) return;
    belief_.x(b.x);
    belief_.y(b.y);
    belief_.yaw(b.yaw);
    belief_.source(source);
    belief_writer_->Write(belief_);
    belief_wall_ = Wall();
  }

  // Keeps at most kKeptGoalInstances goal_state instances registered (finished ones go first).
  void Remember(const std::string& id) {
    for (const auto& k : kept_) {
      if (k == id) return;
    }
    kept_.push_back(id);
    while (kept_.size() > kKeptGoalInstances) {
      auto it = kept_.begin();
      for (; it != kept_.end(); ++it) {
        const og::GoalUpdate* last = executive_.tracker().Last(*it);
        const bool active = executive_.tracker().active() && *executive_.tracker().active() == *it;
        if (!active && (!last || og::IsTerminal(last->status))) break;
      }
      if (it == kept_.end()) break;
      api::GoalState key;
      key.goal_id(it->substr(0, 64));
      state_writer_->dds()->unregister_instance(&key, eprosima::fastrtps::rtps::InstanceHandle_t());
      kept_.erase(it);
    }
  }

  double grid_s_;  // ExecutiveOptions::plan_start_grid_s
  og::Executive executive_;
  std::thread reach_thread_;  // runs Executive::RunReachJob (executive thread starts and joins it)
  bool reach_busy_ = false;   // a job is out: its verdict not back yet
  Clock::time_point t0_;
  Writer<api::GoalStatePubSubType>* state_writer_ = nullptr;
  Writer<ctl::PivotPlanPubSubType>* plan_writer_ = nullptr;
  Writer<ctl::ControlCommandPubSubType>* command_writer_ = nullptr;
  Writer<pivot::gateway::BoxBeliefPubSubType>* belief_writer_ = nullptr;
  pivot::gateway::BoxBelief belief_;
  double belief_wall_ = -1e9;
  std::atomic<std::uint64_t>* goals_ = nullptr;
  std::atomic<std::uint64_t>* rejected_ = nullptr;
  std::atomic<std::uint64_t>* plans_ = nullptr;
  std::atomic<std::uint64_t>* undecodable_ = nullptr;
  std::uint64_t undecodable_logged_ = 0;
  double undecodable_log_wall_ = -1e9;
  std::uint64_t command_seq_ = 0;
  std::deque<std::string> kept_;

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Event> inbox_;
  og::ControlSnapshot status_;
  bool status_fresh_ = false;
  og::ControlSnapshot grid_status_;  // the first status at or after the latest grid point
  bool grid_fresh_ = false;
  double last_stamp_ = -1.0;
  bool controller_heard_ = false;  // Run's thread only
  bool robot_heard_ = false;       // Run's thread only
  double robot_stamp_ = 0.0;
  double robot_arrival_ = 0.0;  // Wall() when robot_stamp_ arrived
  bool robot_fresh_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("operator_gateway: accepts \"move the box to this pose\" goals over DDS "
               "(pivot/api/goal), plans pivot cycles and runs them in a closed loop");
  CommonOptions common;
  AddCommonOptions(app, &common);
  std::vector<double> box_size = {0.2, 0.35, 1.2};
  std::vector<double> box_pose = {0.38, 0.0, 0.0};
  og::GatewayModel model;
  og::ExecutiveOptions options;
  app.add_option("--box-size", box_size, "box depth x, width y, height z, m (paper: 0.2 0.35 1.2)")->expected(3);
  app.add_option("--box-mass", model.box_mass, "nominal box mass, kg (paper: 3)");
  app.add_option("--box-pose", box_pose,
                 "box footprint centre x y [m] and yaw [rad] at start, world frame (scenes: 0.38 0 0)")
      ->expected(3);
  app.add_option("--grasp-height", model.grasp_height, "hand contact height above the bottom face, m (0.62)");
  app.add_option("--grasp-force", model.grasp_force, "squeeze force f_xd, N (25)");
  app.add_option("--goal-time-limit", options.goal_time_limit_s, "sim seconds a goal may take (600)");
  app.add_option("--max-goal-distance", options.validation.max_goal_distance_m,
                 "reachable floor area: targets within this of the robot, m (3)");
  app.add_option("--cycle-primitives", options.cycle_primitives, "pivot primitives per closed-loop cycle (2)");
  app.add_option("--status-timeout", options.status_silence_wall_s,
                 "wall seconds without controller status while a plan runs before the goal aborts (2)");
  app.add_option("--robot-timeout", options.robot_silence_wall_s,
                 "wall seconds without robot state while a goal is active before it aborts naming the robot "
                 "(1 = 200 periods of 5 ms)");
  app.add_option("--robot-discovery-timeout", options.robot_discovery_wall_s,
                 "wall seconds a goal waits for the first robot state the gateway hears before it aborts "
                 "for 'no robot' (10)");
  double max_rotate_deg = options.validation.planner.max_rotate_rad * 180.0 / M_PI;
  app.add_option("--max-rotate-deg", max_rotate_deg, "largest |beta| of one primitive, deg (paper: 15)");
  bool no_arm_reach = false;
  app.add_flag("--no-arm-reach", no_arm_reach,
               "plan each cycle from where the robot stands, without the whole-body IK's reach check "
               "(README, \"The closed loop\")");
  app.add_option("--urdf", options.urdf_path, "robot model for the reach check (default: sim/models/hrp2.urdf)");
  int drop_data = 0;
  app.add_option("--test-drop-data", drop_data,
                 "fault injection for tests: register Fast DDS's test UDP transport dropping this percentage of "
                 "sent DATA as transport id pivot_test_lossy_udp (a --profile must use it; tests/faults)");
  CLI11_PARSE(app, argc, argv);
  options.validation.planner.max_rotate_rad = max_rotate_deg * M_PI / 180.0;
  options.arm_reach = !no_arm_reach;
  try {
    model.box = pg::BoxGeometry(box_size[0], box_size[1], box_size[2]);
    const pg::FloorPose box{box_pose[0], box_pose[1], box_pose[2]};
    // The robot's stand-off behind the box as the scene starts (robot at the world origin),
    // kept after every step.
    const double c = std::cos(box.yaw), s = std::sin(box.yaw);
    options.validation.planner.robot_offset_x_m = c * -box.x + s * -box.y;
    options.validation.planner.robot_offset_y_m = -s * -box.x + c * -box.y;
    if (drop_data != 0) pivot::mesh::RegisterLossyTransport(drop_data);
    OperatorGateway gateway(model, options, box);
    return RunService(gateway, common, "operator_gateway");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "operator_gateway: %s\n", e.what());
    return 2;
  }
}
