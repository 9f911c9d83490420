#pragma once
// The operator gateway's closed loop (issue 7), DDS-free: goals in, goal states, pivot plans and
// controller commands out. The executable feeds it what it receives (goals, cancels, controller
// status, plan results, robot state stamps, wall-clock ticks) from ONE thread and publishes the
// actions it returns, in order.
//
// Per goal: ACCEPTED -> (COMMAND_RESET if the controller was held or faulted, wait for IDLE) ->
// plan from the estimated box pose (PlanPivotSequence) -> send the first cycle only
// (plan_cycle.h) -> wait for PHASE_DONE of that plan id -> take the estimated pose -> replan ...
// SUCCEEDED when the estimated pose is within the goal's tolerances. ABORTED with a reason on a
// refused plan, PHASE_FAULT, a fall (waist too low or tilted), the controller's status going
// silent while it should run a plan (sim time from the robot's state stamps, and wall time), the
// goal's time limit (sim time) or a planner failure. Cancel and preemption: COMMAND_HOLD (the
// controller's stable hold), CANCELED; a COMMAND_RESET goes out before the next plan.
//
// Faults (tests/faults): the robot's state silent for robot_silence_wall_s of wall time while a
// goal is active (robot_discovery_wall_s from the goal's acceptance while the robot was never
// heard) -> ABORTED naming the silent robot (and COMMAND_HOLD); an e-stop engaged by any
// source (pivot/safety/estop) -> the active goal ABORTED naming the source, and every new goal
// REJECTED until all sources released it (the robot gateway holds the robot itself).
//
// Time: sim time is ControlStatus.stamp / RobotState.stamp (the mesh clock; lockstep runs are not
// wall-clock); wall time only for the silence deadman and the EXECUTING rate (>= 2 Hz of both).
//
// Box pose: the controller's estimate (ControlStatus.box_estimate_valid) when it has one; until
// then the gateway's own prediction (the plan's predicted final pose after a cycle, the plan's
// pose of the moment while one runs). The ground truth is never used.

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pivot/control/arm_reach.h"
#include "pivot/control/phase.h"
#include "pivot/operator_gateway/goal_tracker.h"
#include "pivot/operator_gateway/goal_validation.h"
#include "pivot/operator_gateway/plan_cycle.h"

namespace pivot::operator_gateway {

// Controller phases (idl/control.idl ControlPhase, same order).
using Phase = pivot::control::Phase;  // the controller's phases (ControlStatus.phase)

// What the executive reads of one ControlStatus.
struct ControlSnapshot {
  double stamp = 0.0;  // mesh clock [s]
  std::uint64_t step = 0;
  Phase phase = Phase::kIdle;
  std::string plan_id;
  std::string message;
  int segment_index = -1;  // item index of the running plan, -1 before
  bool box_estimate_valid = false;
  pg::FloorPose box_estimate;  // from box_position / box_orientation
  pg::FloorPose box_planned;   // the plan's box pose now (floor projection)
  double base_x = 0.0, base_y = 0.0, base_z = 0.0;  // waist position estimate [m]
  double base_yaw = 0.0;
  double base_tilt_rad = 0.0;  // angle between the waist z axis and the vertical
};

struct PlanAnswer {
  std::string plan_id;
  bool accepted = false;
  std::string reason;
  pg::FloorPose predicted_final;
};

// A PivotPlan to send (box size, mass and grasp come from the GatewayModel).
struct PlanRequest {
  std::string plan_id;
  pg::FloorPose box_pose;
  double start_time = 0.0;  // mesh time at which the controller starts it
  std::vector<pg::PivotStep> items;
  std::string note;  // how the cycle was chosen, for the log (empty: nothing to say)
};

enum class CommandKind { kHold, kReset };
struct CommandRequest {
  CommandKind kind = CommandKind::kHold;
  std::string reason;
};

// Everything to publish after one input, in this order: goal states, commands, plans.
struct Actions {
  std::vector<GoalUpdate> updates;
  std::vector<CommandRequest> commands;
  std::vector<PlanRequest> plans;
  bool empty() const { return updates.empty() && commands.empty() && plans.empty(); }
};

struct ExecutiveOptions {
  ValidationOptions validation;
  // Primitives per cycle (2: a right and a left pivot). Valid >= 1.
  int cycle_primitives = 2;
  // A plan whose box heading (YawExcursion) leaves the range between the goal's start yaw and
  // its target yaw by more than this runs one primitive per cycle (off-axis walks: the box
  // heads away from both, the arms work at the edge of their reach and every cycle's drift is
  // replanned sooner; in goal-lateral two-primitive cycles lost the box, one-primitive cycles
  // reached the target). Default 10 deg. Valid >= 0.
  double off_axis_yaw_rad = 10.0 * M_PI / 180.0;
  // Arm reach (pivot::control::ArmReachEvaluator): before each cycle the whole-body IK follows
  // its primitives from the robot's stance. When a pad would turn more than
  // reach_threshold_rad off its face there, the stances of ReachStances (reach_turn_rad apart)
  // are tried too, and the robot steps to the best of them first if that gains at least
  // reach_min_gain_rad; a cycle whose stances were searched starts reach_start_delay_s later
  // (the search takes ~0.1 s of wall time, and a lockstep run repeats only if the plan is there
  // before its start). Why: in goal-lateral's failing last cycles (noise seeds 7, 8; 25 Dec) the robot
  // still faced the walk's 0.29 rad while the box turned back to 0, the right shoulder roll sat
  // at its limit, the right pad turned 0.29 rad off its face and the box turned 0.1 rad or
  // toppled in the grasp; the evaluator gives 0.35 rad for that cycle as it stood and 0.17 rad
  // turned by 0.15 rad. The Table 2 cycle from the paper's stance scores 0.22 rad and holds, so
  // the threshold is above it. Default on; `urdf_path` empty: robot_model::DefaultUrdfPath().
  bool arm_reach = true;
  double reach_threshold_rad = 0.25;
  double reach_min_gain_rad = 0.05;
  double reach_turn_rad = 0.1;
  double reach_start_delay_s = 1.0;
  std::string urdf_path;
  // Goal time limit in sim seconds from acceptance. Default 600 s. Valid > 0.
  double goal_time_limit_s = 600.0;
  // The controller's status silent this long while the robot's state advances: ABORTED [sim s].
  double status_silence_sim_s = 1.0;
  // No status at all for this long of wall time while a plan should run: ABORTED [s]. 2 s:
  // a lockstep mesh on a loaded 2-core machine can pause for a second.
  double status_silence_wall_s = 2.0;
  // No plan result within this wall time after a plan was sent: ABORTED [s].
  double plan_answer_timeout_wall_s = 3.0;
  // ... unless the controller has never answered a plan of this gateway (no status yet, or a
  // status but no plan result: a mesh that has just started, whose discovery, or DDS Security
  // handshakes, are not done; discovery matches each endpoint pair on its own, so the
  // controller's status can reach the gateway seconds before its plan reader has matched the
  // gateway's plan writer, as in a clean-clone CI run through a Discovery Server). The plan
  // topic is latched, so the controller gets the plan when it matches; the wait is this long [s].
  double first_answer_timeout_wall_s = 30.0;
  // No IDLE after COMMAND_RESET within this wall time: ABORTED [s].
  double reset_timeout_wall_s = 5.0;
  // A plan starts this much sim time after the latest status, so that a lockstep run repeats
  // (the plan's arrival time over DDS does not). Default 0.2 s.
  double plan_start_delay_s = 0.2;
  // ... rounded up to a multiple of this [s] (0 = not rounded), and every plan is made from the
  // first status at or after a multiple of it (0: from the latest status). The latest status
  // when a goal arrives, or when the gateway's thread sees a cycle end, depends on wall-clock
  // timing, and the waist pose and box estimate in it drift by a fraction of a millimetre while
  // the robot stands, enough to change the first step a plan asks for and so the whole course
  // of a goal. A plan made from the status at a grid point, started on the grid, makes a
  // lockstep goal sent at a given sim time (`pivot move --at`) repeat exactly.
  double plan_start_grid_s = 0.5;
  // A goal SUCCEEDS when the estimated box pose is within this fraction of each of its
  // tolerances (else another cycle runs). The pose the hands measure is off the simulator's
  // truth by a few mm / mrad (goal runs: up to ~7 mm, ~4 mrad), so success on the estimate at
  // the very edge of a tolerance can be a miss in truth. Default 0.8, (0, 1].
  double success_fraction = 0.8;
  // Fall: waist below this height [m] or tilted more than max_base_tilt_rad.
  double min_base_height_m = 0.45;
  double max_base_tilt_rad = 0.7854;  // 45 deg
  // EXECUTING updates at least this often in wall time and in sim time [s] (>= 2 Hz: 0.25 s).
  double executing_period_s = 0.25;
  // No robot state at all (pivot/robot/state) for this long of wall time while a goal is active:
  // ABORTED naming the robot [s]. Default 1.0 s = 200 periods of 5 ms. Wall time because a dead
  // robot gateway stops the mesh clock itself; 200 periods and not 3 because this is the
  // operator's verdict, not the safety hold (the robot's own deadman holds after 10 periods in
  // realtime, the controller's after 3): a lockstep robot re-sends its waiting state every
  // 200 ms, so 1 s is five missed re-sends, and a loaded 2-core machine can stall a process for
  // a few hundred ms without anything being dead.
  double robot_silence_wall_s = 1.0;
  // No robot state heard yet since the gateway started: a goal waits this long of wall time from
  // its acceptance for the first one before it is ABORTED as "no robot" [s]. Default 10 s. Longer
  // than robot_silence_wall_s because a robot gateway that runs may not be matched yet: every
  // reader-writer pair is discovered on its own, and with DDS Security each also authenticates;
  // a clean-clone CI run (24 Dec, the secure mesh test on 2 loaded cores) had the controller
  // running on robot state while the operator gateway's robot-state reader was still unmatched
  // 1.0 s after the goal's acceptance, and the goal was aborted for "no robot".
  double robot_discovery_wall_s = 10.0;
  // Most cycles one goal may take before it is aborted as not converging.
  int max_cycles = 200;
  bool IsValid(std::string* why) const;
};

// The plan grid (ExecutiveOptions::plan_start_grid_s, > 0): one rule for the executive and for
// the thread that keeps the first status at or after each grid point. Stamps within
// kGridTolerance of a grid point count as on it.
inline constexpr double kGridTolerance = 1e-9;  // [s]
// The first grid point strictly after `t`.
inline double NextGridPoint(double t, double grid) {
  return (std::floor((t + kGridTolerance) / grid) + 1.0) * grid;
}
// The first grid point at or after `t`.
inline double GridPointAtOrAfter(double t, double grid) {
  return std::ceil((t - kGridTolerance) / grid) * grid;
}
// A status stamped `stamp` is at or after grid point `point`.
inline bool ReachedGridPoint(double stamp, double point) { return stamp >= point - kGridTolerance; }

class Executive {
 public:
  // Throws std::invalid_argument if the model or options are invalid. `initial_box` is what the
  // operator knows of the box at start (--box-pose).
  Executive(GatewayModel model, ExecutiveOptions options, pg::FloorPose initial_box);

  void OnGoal(const GoalRequest& goal, double wall_s, Actions* out);
  void OnCancel(const std::string& goal_id, double wall_s, Actions* out);
  void OnStatus(const ControlSnapshot& status, double wall_s, Actions* out);
  void OnPlanResult(const PlanAnswer& answer, double wall_s, Actions* out);
  // Stamp of a robot state sample (the sim-time silence check); `wall_s` is when it arrived
  // (the robot-silence check measures from there).
  void OnRobotStamp(double stamp, double wall_s, Actions* out);
  // Called at least every ~50 ms of wall time.
  void OnWallTick(double wall_s, Actions* out);
  // Arm-reach work (ExecutiveOptions::arm_reach). A planned cycle waits for it before its plan
  // goes out: the process takes the job (TakeReachJob, once), runs it off the executive's
  // thread (RunReachJob: ~20 ms of IK for a cycle, up to ~0.13 s with the stance search; it
  // uses only the evaluator and the job, which no other call of this class touches, so one job
  // may run while goals, cancels and statuses are handled: ACCEPTED never waits for it) and hands
  // the verdict back (OnReachResult). One job at a time: take the next only after the previous
  // verdict was handed back. A verdict for a cycle canceled or preempted meanwhile is ignored.
  // Without arm_reach, plans go out at once and no job is made.
  struct ReachJob {
    std::uint64_t id = 0;
    pg::FloorPose box;                  // the estimated box pose the cycle was planned from
    Stance robot;                       // the robot's stance then
    std::vector<pg::PivotStep> items;   // the cycle's inclines and rotations
  };
  struct ReachVerdict {
    std::uint64_t id = 0;
    std::optional<Stance> stance;  // step here before the first primitive; none: start as it stands
    bool searched = false;         // the stances were tried (the plan then starts reach_start_delay_s later)
    std::string note;              // the figures, for the log
  };
  std::optional<ReachJob> TakeReachJob();
  ReachVerdict RunReachJob(const ReachJob& job);
  void OnReachResult(const ReachVerdict& verdict, double wall_s, Actions* out);
  // An EStop sample (pivot/safety/estop): `source` engaged or released it.
  void OnEStop(const std::string& source, bool engaged, const std::string& reason, double wall_s, Actions* out);
  // Whether any source has the e-stop engaged; `who` gets "'source' (reason)" of one of them.
  bool EStopEngaged(std::string* who = nullptr) const;

  // Latest estimated box pose and robot stance (what validation and planning use).
  const pg::FloorPose& box_pose() const { return box_; }
  // Where box_pose() came from: "configured" (the start pose given), "measured" (the
  // controller's estimate) or "predicted" (the plan's geometry while it runs or after it).
  const char* box_source() const { return box_source_; }
  Stance robot_stance() const;
  const GoalTracker& tracker() const { return tracker_; }
  const GatewayModel& model() const { return model_; }
  // Cycles the active (or last) goal ran so far.
  int cycles() const { return cycle_count_; }

 private:
  // kAwaitGrid: a plan is due, made from the first status at or after grid_stamp_. kAwaitReach:
  // the cycle is planned and waits for its arm-reach verdict (OnReachResult).
  enum class State { kNone, kResetting, kAwaitGrid, kAwaitReach, kAwaitResult, kRunning };
  // `on_arrival`: called as the goal arrives (not after a preempted cycle's end).
  void StartGoal(double wall_s, bool on_arrival, Actions* out);
  // Plans from the first status at or after the next grid point (strictly after the latest
  // status's stamp if `strictly_after`), now if the latest status is that one.
  void PlanAtGridPoint(double wall_s, bool strictly_after, Actions* out);
  void PlanCycle(double wall_s, Actions* out);
  // Makes cycle_ from pending_ (with steps to `pre` first) and sends its plan.
  void SendCycle(const ReachVerdict& verdict, double wall_s, Actions* out);
  void Abort(const std::string& reason, bool hold, Actions* out);
  void Succeed(Actions* out);
  void Hold(const std::string& reason, Actions* out);
  void MaybeExecuting(double stamp, double wall_s, bool force, Actions* out);
  bool WithinTolerance() const;
  std::uint32_t StepsDoneNow() const;
  void UpdateBoxFromStatus(const ControlSnapshot& s);
  bool CheckRobotSilence(double wall_s, Actions* out);

  GatewayModel model_;
  ExecutiveOptions options_;
  std::unique_ptr<robot_model::Model> robot_;         // with arm_reach
  std::unique_ptr<control::ArmReachEvaluator> reach_;  // with arm_reach
  GoalTracker tracker_;
  pg::FloorPose box_;
  const char* box_source_ = "configured";

  // Latest controller status and robot state.
  bool have_status_ = false;
  bool have_answer_ = false;  // the controller has answered (accepted or refused) a plan
  ControlSnapshot status_;
  double status_wall_ = 0.0;
  double robot_stamp_ = 0.0;
  bool have_robot_stamp_ = false;
  double robot_wall_ = 0.0;        // wall time of the latest robot state
  double goal_wall_ = 0.0;         // wall time the active goal was accepted
  // E-stop sources and their latest word: engaged, reason.
  std::map<std::string, std::pair<bool, std::string>> estops_;

  // The active goal.
  State state_ = State::kNone;
  GoalRequest goal_;
  double position_tolerance_ = kDefaultPositionTolerance;
  double yaw_tolerance_ = kDefaultYawTolerance;
  double goal_start_stamp_ = 0.0;
  bool goal_start_known_ = false;
  double state_wall_ = 0.0;        // wall time the current state was entered
  int cycle_count_ = 0;
  double goal_start_yaw_ = 0.0;  // the box's estimated yaw when the goal was accepted
  std::uint32_t items_done_ = 0;   // primitives + steps completed in earlier cycles
  std::uint32_t plan_items_ = 0;   // primitives + steps of the current full plan
  std::string plan_id_;            // plan of the running cycle
  Cycle cycle_;
  struct PendingCycle {              // planned, not sent yet (waiting for its arm-reach verdict)
    pg::Plan plan;
    int per_cycle = 0;
    pg::FloorPose box;
    Stance robot;
    bool have_status = false;
    double stamp = 0.0;              // the status it was planned from
  } pending_;
  ReachJob job_;
  bool job_taken_ = false;
  std::uint64_t reach_jobs_ = 0;
  double plan_start_time_ = 0.0;   // start_time of the running cycle's plan
  double reset_stamp_ = 0.0;       // latest status stamp when the reset went out
  double grid_stamp_ = 0.0;        // kAwaitGrid: the grid point the next plan is made at
  bool seen_active_ = false;       // a status of plan_id_ in a running phase was seen
  std::uint64_t plan_seq_ = 0;
  double last_exec_stamp_ = -1e300;
  double last_exec_wall_ = -1e300;

  // The controller: held by us (cancel/abort) and so to be reset before the next plan.
  bool needs_reset_ = false;
  bool held_ = false;
  // A goal preempted mid-cycle: the running cycle goes on until the controller is DONE (the box
  // set down and released, as it would be between cycles), then the new goal starts from the
  // pose measured there. Holding instead would leave the box standing on a vertex in the hands,
  // and the new goal's reset would let go of it.
  bool finish_cycle_ = false;
  double hold_wall_ = -1e300;
};

}  // namespace pivot::operator_gateway
