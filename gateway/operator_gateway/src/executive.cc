#include "pivot/operator_gateway/executive.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "format_reason.h"

namespace pivot::operator_gateway {

namespace {

using internal::Fmt;

constexpr double kResetSettleSim = 0.25;   // s
// ControlStatus.message of a controller held by COMMAND_HOLD (services/pivot_control).
constexpr const char* kHeldMessage = "held by command";
constexpr double kResetSettleWall = 0.05;  // s

bool Running(Phase p) {
  return p == Phase::kApproach || p == Phase::kGrasp || p == Phase::kManipulate ||
         p == Phase::kStep || p == Phase::kRelease;
}

}  // namespace

bool ExecutiveOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!validation.IsValid(why)) return false;
  if (cycle_primitives < 1) return fail("cycle_primitives must be >= 1");
  if (!(off_axis_yaw_rad >= 0.0)) return fail("off_axis_yaw_rad must be >= 0");
  if (!(success_fraction > 0.0 && success_fraction <= 1.0))
    return fail("success_fraction must be in (0, 1] (is " + std::to_string(success_fraction) + ")");
  // Each bound: finite and > 0, or >= 0 where zero is allowed.
  const struct {
    const char* name;
    double v;
    bool zero_ok;
  } bounded[] = {{"goal_time_limit_s", goal_time_limit_s, false},
                 {"status_silence_sim_s", status_silence_sim_s, false},
                 {"status_silence_wall_s", status_silence_wall_s, false},
                 {"robot_silence_wall_s", robot_silence_wall_s, false},
                 {"robot_discovery_wall_s", robot_discovery_wall_s, false},
                 {"plan_answer_timeout_wall_s", plan_answer_timeout_wall_s, false},
                 {"first_answer_timeout_wall_s", first_answer_timeout_wall_s, false},
                 {"reset_timeout_wall_s", reset_timeout_wall_s, false},
                 {"min_base_height_m", min_base_height_m, false},
                 {"max_base_tilt_rad", max_base_tilt_rad, false},
                 {"executing_period_s", executing_period_s, false},
                 {"plan_start_delay_s", plan_start_delay_s, true},
                 {"reach_threshold_rad", reach_threshold_rad, true},
                 {"reach_min_gain_rad", reach_min_gain_rad, true},
                 {"reach_turn_rad", reach_turn_rad, true},
                 {"reach_start_delay_s", reach_start_delay_s, true}};
  for (const auto& f : bounded) {
    if (!std::isfinite(f.v) || f.v < 0.0 || (!f.zero_ok && f.v == 0.0))
      return fail(std::string(f.name) + (f.zero_ok ? " must be finite and >= 0" : " must be finite and > 0"));
  }
  if (executing_period_s > 0.5) return fail("executing_period_s must be <= 0.5 (>= 2 Hz updates)");
  if (max_cycles < 1) return fail("max_cycles must be >= 1");
  if (why) why->clear();
  return true;
}

Executive::Executive(GatewayModel model, ExecutiveOptions options, pg::FloorPose initial_box)
    : model_(std::move(model)), options_(std::move(options)), box_(initial_box) {
  std::string why;
  if (!model_.IsValid(&why)) throw std::invalid_argument("gateway model: " + why);
  if (!options_.IsValid(&why)) throw std::invalid_argument("executive options: " + why);
  if (!std::isfinite(box_.x) || !std::isfinite(box_.y) || !std::isfinite(box_.yaw))
    throw std::invalid_argument("initial box pose has a non-finite number");
  if (options_.arm_reach) {
    robot_ = std::make_unique<robot_model::Model>(robot_model::LoadModel(
        options_.urdf_path.empty() ? robot_model::DefaultUrdfPath() : options_.urdf_path));
    control::ArmReachOptions ro;
    ro.grasp_height = model_.grasp_height;
    reach_ = std::make_unique<control::ArmReachEvaluator>(*robot_, ro);
  }
}

std::optional<Executive::ReachJob> Executive::TakeReachJob() {
  if (state_ != State::kAwaitReach || job_taken_) return std::nullopt;
  job_taken_ = true;
  return job_;
}

Executive::ReachVerdict Executive::RunReachJob(const ReachJob& job) {
  ReachVerdict v;
  v.id = job.id;
  if (!reach_ || job.items.empty()) return v;
  const control::ArmReachResult here = reach_->Evaluate(model_.box, BoxInStance(job.box, job.robot), job.items);
  if (!here.ok) {
    v.note = "arm reach not evaluated: " + here.error;
    return v;
  }
  v.note = Fmt("arm reach: pads %.3f / %.3f rad off their faces from the robot's stance", here.max_normal_error[0],
               here.max_normal_error[1]);
  if (here.worst() <= options_.reach_threshold_rad) return v;
  v.searched = true;
  double best_worst = here.worst() - options_.reach_min_gain_rad;
  for (const Stance& s : ReachStances(job.box, job.robot, options_.reach_turn_rad)) {
    // The robot's own stance was scored above (a robot already centred behind the box).
    if (std::hypot(s.x - job.robot.x, s.y - job.robot.y) < 1e-3 && std::abs(s.yaw - job.robot.yaw) < 1e-3) continue;
    const control::ArmReachResult r = reach_->Evaluate(model_.box, BoxInStance(job.box, s), job.items, best_worst);
    if (r.ok && !r.gave_up && r.worst() < best_worst) {
      v.stance = s;
      best_worst = r.worst();
    }
  }
  if (v.stance) {
    v.note += Fmt("; steps first to (%.3f, %.3f, %.3f)", v.stance->x, v.stance->y, v.stance->yaw) +
              Fmt(": %.3f rad from there", best_worst);
  } else {
    v.note += "; no stance nearby does better";
  }
  return v;
}

void Executive::OnReachResult(const ReachVerdict& verdict, double wall_s, Actions* out) {
  if (state_ != State::kAwaitReach || verdict.id != job_.id) return;  // canceled or preempted since
  SendCycle(verdict, wall_s, out);
}

Stance Executive::robot_stance() const {
  // Before the first status the robot stands at the world origin (DESIGN §3: the world frame is
  // the robot's initial mid-feet point).
  if (!have_status_) return Stance{};
  return Stance{status_.base_x, status_.base_y, status_.base_yaw};
}

bool Executive::WithinTolerance() const {
  const double d = std::hypot(box_.x - goal_.target.x, box_.y - goal_.target.y);
  const double dyaw = std::abs(pg::WrapAngle(box_.yaw - goal_.target.yaw));
  const double k = options_.success_fraction;
  return d <= k * position_tolerance_ && dyaw <= k * yaw_tolerance_;
}

std::uint32_t Executive::StepsDoneNow() const {
  std::uint32_t done = items_done_;
  if (state_ != State::kRunning || !have_status_ || status_.plan_id != plan_id_) return done;
  // Items of the running cycle completed so far: the controller's segment index counts the
  // plan's items (incline, rotate, incline, step ...); a primitive counts when its last incline
  // is behind, a step when it is.
  const int seg = status_.phase == Phase::kDone || status_.phase == Phase::kRelease
                      ? static_cast<int>(cycle_.items.size())
                      : status_.segment_index;
  for (int i = 0; i < seg && i < static_cast<int>(cycle_.items.size()); ++i) {
    const auto& it = cycle_.items[static_cast<std::size_t>(i)];
    if (it.type == pg::StepType::kStep) {
      ++done;
    } else if (it.type == pg::StepType::kIncline && i > 0 &&
               cycle_.items[static_cast<std::size_t>(i - 1)].type == pg::StepType::kRotate) {
      ++done;
    }
  }
  return done;
}

void Executive::UpdateBoxFromStatus(const ControlSnapshot& s) {
  if (s.box_estimate_valid) {
    box_ = s.box_estimate;
    box_source_ = "measured";
  } else if (state_ == State::kRunning && s.plan_id == plan_id_ && seen_active_ && Running(s.phase)) {
    box_ = s.box_planned;  // the gateway's own prediction of the moment
    box_source_ = "predicted";
  }
}

void Executive::MaybeExecuting(double stamp, double wall_s, bool force, Actions* out) {
  if (!tracker_.active()) return;
  if (!force && stamp - last_exec_stamp_ < options_.executing_period_s &&
      wall_s - last_exec_wall_ < options_.executing_period_s)
    return;
  last_exec_stamp_ = stamp;
  last_exec_wall_ = wall_s;
  tracker_.Executing(StepsDoneNow(), plan_items_ + items_done_, box_, &out->updates);
}

void Executive::Hold(const std::string& reason, Actions* out) {
  out->commands.push_back(CommandRequest{CommandKind::kHold, reason});
  held_ = true;
  needs_reset_ = true;
}

void Executive::Abort(const std::string& reason, bool hold, Actions* out) {
  if (hold) Hold("goal '" + goal_.goal_id + "' aborted", out);
  tracker_.Finish(GoalStatus::kAborted, reason, box_, StepsDoneNow(), plan_items_ + items_done_, &out->updates);
  state_ = State::kNone;
  finish_cycle_ = false;
}

void Executive::Succeed(Actions* out) {
  tracker_.Finish(GoalStatus::kSucceeded, "", box_, items_done_, items_done_, &out->updates);
  state_ = State::kNone;
}

void Executive::OnGoal(const GoalRequest& goal, double wall_s, Actions* out) {
  ValidationContext ctx;
  ctx.box_pose = box_;
  const Stance st = robot_stance();
  ctx.robot = pg::FloorPose{st.x, st.y, st.yaw};
  ctx.id_used = [this](const std::string& id) { return tracker_.IsUsed(id); };
  ValidationResult v = ValidateGoal(goal, model_, ctx, options_.validation);
  if (!v.ok) {
    tracker_.Reject(goal.goal_id, v.reason, box_, &out->updates);
    return;
  }
  std::string who;
  if (EStopEngaged(&who)) {
    tracker_.Reject(goal.goal_id,
                    "the e-stop is engaged by " + who + "; release it (pivot/safety/estop) before sending goals",
                    box_, &out->updates);
    return;
  }
  const std::uint32_t planned =
      static_cast<std::uint32_t>(v.plan.summary.primitives + v.plan.summary.robot_steps);
  const auto preempted = tracker_.Accept(goal.goal_id, box_, planned, &out->updates);
  const bool finish_cycle = preempted && state_ == State::kRunning;
  if (preempted && state_ == State::kAwaitResult) {
    Hold("goal '" + *preempted + "' preempted by '" + goal.goal_id + "'", out);
  }
  goal_ = goal;
  position_tolerance_ = v.position_tolerance;
  yaw_tolerance_ = v.yaw_tolerance;
  goal_wall_ = wall_s;
  goal_start_known_ = have_status_;
  goal_start_stamp_ = have_status_ ? status_.stamp : 0.0;
  cycle_count_ = 0;
  goal_start_yaw_ = box_.yaw;
  items_done_ = 0;
  plan_items_ = planned;
  if (!finish_cycle) plan_id_.clear();
  last_exec_stamp_ = last_exec_wall_ = -1e300;
  if (finish_cycle) {
    finish_cycle_ = true;  // state_ stays kRunning on the old cycle's plan_id_
    return;
  }
  finish_cycle_ = false;
  state_ = State::kNone;
  StartGoal(wall_s, true, out);
}

void Executive::StartGoal(double wall_s, bool on_arrival, Actions* out) {
  if (WithinTolerance()) {
    Succeed(out);
    return;
  }
  if (needs_reset_ || (have_status_ && status_.phase == Phase::kFault)) {
    out->commands.push_back(CommandRequest{CommandKind::kReset, "goal '" + goal_.goal_id + "'"});
    state_ = State::kResetting;
    state_wall_ = wall_s;
    reset_stamp_ = have_status_ ? status_.stamp : 0.0;
    needs_reset_ = false;
    held_ = false;
    return;
  }
  PlanAtGridPoint(wall_s, on_arrival, out);
}

void Executive::PlanAtGridPoint(double wall_s, bool strictly_after, Actions* out) {
  const double grid = options_.plan_start_grid_s;
  if (!have_status_ || grid <= 0.0) {
    PlanCycle(wall_s, out);
    return;
  }
  // A goal sent on the sim clock (`pivot move --at 5`) arrives a few steps after that time,
  // at a wall-clock-dependent one: the next grid point strictly after the latest status is
  // the same in every run, where rounding up would give 5.0 or 5.5. A cycle's DONE or the idle
  // after a reset is a fixed step of the run, and the status at a grid point always reaches the
  // executive (operator_gateway_main): there, a status on the grid point is the one.
  grid_stamp_ = strictly_after ? NextGridPoint(status_.stamp, grid) : GridPointAtOrAfter(status_.stamp, grid);
  state_ = State::kAwaitGrid;
  state_wall_ = wall_s;
  if (ReachedGridPoint(status_.stamp, grid_stamp_)) PlanCycle(wall_s, out);  // this status is on the grid
}

void Executive::PlanCycle(double wall_s, Actions* out) {
  if (WithinTolerance()) {
    Succeed(out);
    return;
  }
  if (cycle_count_ >= options_.max_cycles) {
    Abort("the box did not converge to the target within " + std::to_string(options_.max_cycles) +
              " pivot cycles",
          false, out);
    return;
  }
  if (have_status_ && Running(status_.phase) && status_.plan_id != plan_id_) {
    Abort("the controller is busy with another plan ('" + status_.plan_id + "', " +
              pivot::control::PhaseName(status_.phase) + ")",
          false, out);
    return;
  }
  const pg::PlannerOptions po =
      PlannerOptionsFor(options_.validation.planner, position_tolerance_, yaw_tolerance_);
  pg::FloorPose target = goal_.target;
  target.yaw = pg::WrapAngle(target.yaw);
  const pg::Plan plan = pg::PlanPivotSequence(model_.box, box_, target, po);
  if (!plan.ok) {
    Abort(Fmt("replanning from the box's estimated pose (%.3f, %.3f, %.3f) failed: ", box_.x, box_.y,
              box_.yaw) +
              plan.reason,
          false, out);
    return;
  }
  if (plan.steps.empty()) {  // within half the tolerance by the planner's own check
    Succeed(out);
    return;
  }
  // The cycle is made from the pose and stance of now, whenever it is sent.
  pending_.plan = plan;
  pending_.per_cycle =
      CyclePrimitives(plan, goal_start_yaw_, target.yaw, options_.cycle_primitives, options_.off_axis_yaw_rad);
  pending_.box = box_;
  pending_.robot = robot_stance();
  pending_.have_status = have_status_;
  pending_.stamp = have_status_ ? status_.stamp : 0.0;
  if (reach_) {
    job_ = ReachJob{++reach_jobs_, box_, pending_.robot, CycleManipulation(plan, pending_.per_cycle)};
    job_taken_ = false;
    state_ = State::kAwaitReach;
    state_wall_ = wall_s;
    return;
  }
  SendCycle(ReachVerdict(), wall_s, out);
}

void Executive::SendCycle(const ReachVerdict& verdict, double wall_s, Actions* out) {
  const std::optional<Stance>& pre = verdict.stance;
  const pg::PlannerOptions po =
      PlannerOptionsFor(options_.validation.planner, position_tolerance_, yaw_tolerance_);
  const pg::Plan& plan = pending_.plan;
  const int per_cycle = pending_.per_cycle;
  cycle_ = MakeCycle(model_.box, plan, pending_.robot, po, per_cycle, false, pre ? &*pre : nullptr);
  // Items still to do: this cycle's (its steps re-derived) and the plan's beyond the cycle.
  std::uint32_t rest = 0;
  const std::size_t n = FirstCycleLength(plan.steps, per_cycle);
  for (std::size_t i = n; i < plan.steps.size(); ++i)
    rest += plan.steps[i].type == pg::StepType::kStep || plan.steps[i].type == pg::StepType::kRotate;
  plan_items_ = static_cast<std::uint32_t>(cycle_.primitives + cycle_.robot_steps) + rest;
  ++cycle_count_;
  ++plan_seq_;
  // string<64>: keep the id's head, the cycle number identifies the plan.
  const std::string suffix = "#" + std::to_string(cycle_count_) + "." + std::to_string(plan_seq_);
  plan_id_ = goal_.goal_id.substr(0, 64 - suffix.size()) + suffix;
  PlanRequest req;
  req.plan_id = plan_id_;
  req.box_pose = pending_.box;
  req.note = verdict.note;
  req.start_time = pending_.have_status ? pending_.stamp + options_.plan_start_delay_s : 0.0;
  if (pending_.have_status && verdict.searched) req.start_time += options_.reach_start_delay_s;
  if (pending_.have_status && options_.plan_start_grid_s > 0.0)
    req.start_time = GridPointAtOrAfter(req.start_time, options_.plan_start_grid_s);
  plan_start_time_ = req.start_time;
  req.items = cycle_.items;
  out->plans.push_back(std::move(req));
  seen_active_ = false;
  held_ = false;
  state_ = State::kAwaitResult;
  state_wall_ = wall_s;
  MaybeExecuting(have_status_ ? status_.stamp : 0.0, wall_s, true, out);
}

void Executive::OnCancel(const std::string& goal_id, double, Actions* out) {
  if (!tracker_.active() || *tracker_.active() != goal_id) return;  // unknown / finished: ignored
  const bool controller_busy = state_ == State::kRunning || state_ == State::kAwaitResult;
  if (controller_busy) Hold("goal '" + goal_id + "' canceled", out);
  tracker_.Cancel(goal_id, "canceled by the operator", box_, &out->updates);
  state_ = State::kNone;
  finish_cycle_ = false;
}

void Executive::OnPlanResult(const PlanAnswer& answer, double wall_s, Actions* out) {
  if (answer.plan_id != plan_id_ || plan_id_.empty()) return;
  have_answer_ = true;
  if (state_ != State::kAwaitResult) {
    // Our plan was accepted after its goal ended (cancel/preempt while it travelled): the swap
    // would un-hold the controller, so hold again.
    if (answer.accepted && held_) Hold("plan '" + answer.plan_id + "' of an ended goal", out);
    return;
  }
  if (!answer.accepted) {
    Abort("the controller refused the plan: " + answer.reason, false, out);
    return;
  }
  cycle_.predicted_final = answer.predicted_final;
  state_ = State::kRunning;
  state_wall_ = wall_s;
}

void Executive::OnStatus(const ControlSnapshot& s, double wall_s, Actions* out) {
  status_ = s;
  have_status_ = true;
  status_wall_ = wall_s;
  if (!goal_start_known_ && tracker_.active()) {
    goal_start_known_ = true;
    goal_start_stamp_ = s.stamp;
  }
  // A plan of ours running though its goal ended (it was swapped in after the hold): hold again,
  // at most every 0.2 s.
  if (!tracker_.active() && held_ && s.plan_id == plan_id_ && !plan_id_.empty() &&
      Running(s.phase) && s.message != kHeldMessage && wall_s - hold_wall_ > 0.2) {
    hold_wall_ = wall_s;
    out->commands.push_back(CommandRequest{CommandKind::kHold, "plan of an ended goal"});
  }
  UpdateBoxFromStatus(s);
  if (!tracker_.active()) return;
  // Fall: the controller's waist estimate says the robot is down.
  if (s.base_z < options_.min_base_height_m || s.base_tilt_rad > options_.max_base_tilt_rad) {
    Abort(Fmt("the robot fell (waist at %.2f m, tilted %.0f deg)", s.base_z, s.base_tilt_rad * 180.0 / M_PI),
          true, out);
    return;
  }
  if (goal_start_known_ && s.stamp - goal_start_stamp_ > options_.goal_time_limit_s) {
    Abort(Fmt("the goal's time limit of %g s (sim time) ran out", options_.goal_time_limit_s), true, out);
    return;
  }
  switch (state_) {
    case State::kResetting:
      // IDLE some sim time after the reset went out, so the reset has been applied and cannot
      // hit the plan that follows (command and plan travel on different topics).
      if (s.phase == Phase::kIdle && s.stamp >= reset_stamp_ + kResetSettleSim &&
          wall_s - state_wall_ >= kResetSettleWall)
        PlanAtGridPoint(wall_s, false, out);
      break;
    case State::kAwaitGrid:
      if (ReachedGridPoint(s.stamp, grid_stamp_)) {
        PlanCycle(wall_s, out);
        return;
      }
      break;
    case State::kAwaitReach:  // the cycle waits for its arm-reach verdict (OnReachResult)
      break;
    case State::kAwaitResult:
      // The controller runs only plans it accepted, so its status naming our plan is an answer
      // too: plan results are events (volatile), and one written before the gateway's reader
      // had matched the controller's writer is never delivered (a clean-clone CI run through a
      // Discovery Server: the box moved under the plan while the gateway waited for its answer).
      // The cycle keeps the gateway's own rigid-body prediction.
      if (s.plan_id == plan_id_ && !plan_id_.empty() && Running(s.phase)) {
        have_answer_ = true;
        state_ = State::kRunning;
        state_wall_ = wall_s;
      }
      break;
    case State::kRunning:
      if (s.plan_id != plan_id_) break;
      if (Running(s.phase)) seen_active_ = true;
      if (s.phase == Phase::kIdle && s.stamp > plan_start_time_ + 0.5) {
        Abort("the controller dropped the plan (it is idle)", false, out);
        return;
      }
      if (s.phase == Phase::kFault && (seen_active_ || s.stamp >= plan_start_time_)) {
        Abort("controller fault: " + (s.message.empty() ? std::string("no reason given") : s.message),
              false, out);
        needs_reset_ = true;
        return;
      }
      if (s.phase == Phase::kDone && seen_active_) {
        if (!s.box_estimate_valid) {
          box_ = cycle_.predicted_final;
          box_source_ = "predicted";
        }
        plan_id_.clear();
        state_ = State::kNone;
        if (finish_cycle_) {  // the preempted goal's cycle is over: the new goal starts here
          finish_cycle_ = false;
          StartGoal(wall_s, false, out);
          return;
        }
        items_done_ += static_cast<std::uint32_t>(cycle_.primitives + cycle_.robot_steps);
        PlanAtGridPoint(wall_s, false, out);
        return;
      }
      break;
    case State::kNone:
      break;
  }
  MaybeExecuting(s.stamp, wall_s, false, out);
}

void Executive::OnRobotStamp(double stamp, double wall_s, Actions* out) {
  robot_stamp_ = stamp;
  have_robot_stamp_ = true;
  robot_wall_ = wall_s;
  if (!tracker_.active() || state_ != State::kRunning || !have_status_) return;
  if (stamp - status_.stamp > options_.status_silence_sim_s) {
    Abort(Fmt("the controller's status went silent for %.1f s of sim time while it ran the plan",
              stamp - status_.stamp),
          true, out);
    return;
  }
}

bool Executive::CheckRobotSilence(double wall_s, Actions* out) {
  // From the goal's acceptance if the robot has not spoken since (or ever); a robot never heard
  // may only be undiscovered yet, so it gets robot_discovery_wall_s.
  const double since = have_robot_stamp_ ? std::max(robot_wall_, goal_wall_) : goal_wall_;
  const double silent = wall_s - since;
  const double limit = have_robot_stamp_ ? options_.robot_silence_wall_s : options_.robot_discovery_wall_s;
  if (silent <= limit) return false;
  const double periods = std::round(silent / 0.005);
  if (have_robot_stamp_) {
    Abort(Fmt("the robot went silent: no robot state (pivot/robot/state, from the robot gateway hrp2_gateway) "
              "for %.1f s of wall time (%.0f periods of 5 ms); its last state was at sim time %.3f s",
              silent, periods, robot_stamp_),
          true, out);
  } else {
    Abort(Fmt("no robot: no robot state (pivot/robot/state, from the robot gateway hrp2_gateway) in %.1f s of "
              "wall time since the goal was accepted",
              silent),
          true, out);
  }
  return true;
}

bool Executive::EStopEngaged(std::string* who) const {
  for (const auto& [source, e] : estops_) {
    if (!e.first) continue;
    if (who) *who = "'" + source + "'" + (e.second.empty() ? std::string() : " (" + e.second + ")");
    return true;
  }
  return false;
}

void Executive::OnEStop(const std::string& source, bool engaged, const std::string& reason, double,
                        Actions* out) {
  estops_[source] = {engaged, reason};
  if (!engaged || !tracker_.active()) return;
  // The robot gateway holds the robot itself; COMMAND_HOLD stops the controller's sequence so
  // that nothing runs on when the e-stop is released.
  Abort("e-stop engaged by '" + source + "'" + (reason.empty() ? std::string() : ": " + reason) +
            "; the robot holds where it is. Release the e-stop and send a new goal to go on",
        true, out);
}

void Executive::OnWallTick(double wall_s, Actions* out) {
  if (!tracker_.active()) return;
  if (CheckRobotSilence(wall_s, out)) return;
  switch (state_) {
    case State::kAwaitResult:
      if (const double limit = have_answer_ ? options_.plan_answer_timeout_wall_s
                                            : options_.first_answer_timeout_wall_s;
          wall_s - state_wall_ > limit) {
        Abort(have_answer_   ? Fmt("the controller did not answer the plan within %g s", limit)
              : have_status_ ? Fmt("the controller (its status heard) did not answer the first plan within "
                                   "%g s: has its plan reader matched this gateway (discovery)?",
                                   limit)
                             : Fmt("no controller status in %g s: the plan went unanswered (is "
                                   "pivot_control running on this domain?)", limit),
              true, out);
        return;
      }
      break;
    case State::kResetting:
      if (wall_s - state_wall_ > options_.reset_timeout_wall_s) {
        Abort(Fmt("the controller did not come back to idle within %g s of the reset",
                  options_.reset_timeout_wall_s),
              false, out);
        return;
      }
      break;
    case State::kRunning:
    case State::kAwaitGrid:
    case State::kAwaitReach:
      if (const double silent = wall_s - std::max(status_wall_, state_wall_);
          silent > options_.status_silence_wall_s) {
        // Running: hold the controller; awaiting the next plan it is idle or done already.
        const bool running = state_ == State::kRunning;
        Abort(Fmt("the controller's status went silent for %.1f s of wall time ", silent) +
                  (running ? "while it ran the plan" : "before the next plan"),
              running, out);
        return;
      }
      break;
    case State::kNone:
      break;
  }
  MaybeExecuting(have_status_ ? status_.stamp : 0.0, wall_s, false, out);
}

}  // namespace pivot::operator_gateway
