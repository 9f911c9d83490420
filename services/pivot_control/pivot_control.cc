// pivot_control: the 200 Hz pivoting control loop as a mesh process (paper §3-§5).
//
// Topics (README topic table):
//   reads  pivot/robot/state (RobotState, stream)      -> one cycle per new step
//   writes pivot/robot/command (JointCommand, stream)   answering each state step
//   writes pivot/control/status (ControlStatus, stream) every cycle (200 Hz)
//   reads  pivot/control/plan (PivotPlan, latched)      sequences from the operator gateway
//                                                       or `pivot scenario`
//   writes pivot/control/plan_result (PlanResult, event) one per plan: accepted or the reason
//   reads  pivot/control/command (ControlCommand, event) hold / reset
//   reads  pivot/safety/estop (EStop, latched)          any source engaged -> hold
//
// Threads and the real-time contract. The DDS listener copies each state into a one-slot
// inbox; the loop thread (Run) takes it, runs ControlLoop::Step (no allocation, no locks held
// by anyone else for long, no DDS call) and puts command and status into a one-slot outbox;
// a publisher thread writes them. Plans are decoded, checked and loaded (allocating) on the
// DDS thread into a fresh ControlLoop, which is swapped in under a mutex the loop thread only
// try-locks: while a plan is being swapped the loop re-sends its last command (hold). A state
// step seen twice (lockstep re-sends while waiting) is answered with the same command without
// stepping the controller.
//
// Safe hold (DESIGN §9, issue 8). The controller holds by itself (plan progress frozen, its
// answer to any state the last commanded targets, the hold said on pivot/control/status with
// ControlStatus.hold and the message) when:
// * the robot state goes silent: StateDeadman (state_deadman.h says the rule and why it
//   differs between --robot-mode realtime, 3 periods and sticky, and lockstep, 0.5 s of wall
//   time and over at the very next step). States are timed at their arrival by the listener;
//   the loop thread sleeps on the inbox until the deadman's next deadline, so it measures the
//   silence itself without allocation or a DDS call, and while held it publishes the status
//   once a period (no command: nobody asked for one). A realtime hold is PHASE_FAULT, which the
//   operator gateway reports as the goal's ABORTED reason ("controller fault: safe hold: ...").
// * any source has pivot/safety/estop engaged (decoded through Tolerant<>: garbage is dropped,
//   tests/faults). The hold is latched: after every source released it, only COMMAND_RESET or
//   a new plan resumes (the operator gateway aborts the goal and sends COMMAND_HOLD too, and a
//   new goal starts with a reset). An engagement drops a plan waiting for its start time.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include <boost/lockfree/spsc_queue.hpp>
#include <pivot_idl/control.h>
#include <pivot_idl/controlPubSubTypes.h>
#include <pivot_idl/estimator.h>
#include <pivot_idl/estimatorPubSubTypes.h>
#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>
#include <pivot_idl/safety.h>
#include <pivot_idl/safetyPubSubTypes.h>

#include "pivot/control_loop/control_loop.h"
#include "pivot/mesh/profiles.h"
#include "pivot/mesh/service.h"
#include "pivot/mesh/tolerant_type.h"
#include "pivot/robot_model/model.h"
#include "pivot/sim/robot_msgs.h"
#include "estimate_messages.h"
#include "plan_messages.h"
#include "state_deadman.h"

namespace {

using namespace pivot::mesh;
using Clock = std::chrono::steady_clock;
namespace ctl = pivot::control;

ctl::ControlPhase ToIdl(pivot::control::Phase p) {
  switch (p) {
    case pivot::control::Phase::kIdle: return ctl::PHASE_IDLE;
    case pivot::control::Phase::kApproach: return ctl::PHASE_APPROACH;
    case pivot::control::Phase::kGrasp: return ctl::PHASE_GRASP;
    case pivot::control::Phase::kManipulate: return ctl::PHASE_MANIPULATE;
    case pivot::control::Phase::kStep: return ctl::PHASE_STEP;
    case pivot::control::Phase::kRelease: return ctl::PHASE_RELEASE;
    case pivot::control::Phase::kDone: return ctl::PHASE_DONE;
    case pivot::control::Phase::kFault: return ctl::PHASE_FAULT;
  }
  return ctl::PHASE_FAULT;
}

// A plan in progress: what a sticky safe hold protects.
bool Running(pivot::control::Phase p) {
  using P = pivot::control::Phase;
  return p == P::kApproach || p == P::kGrasp || p == P::kManipulate || p == P::kStep || p == P::kRelease;
}

template <int N, typename V>
void Put(std::array<double, N>& out, const V& v) {
  for (int i = 0; i < N; ++i) out[static_cast<std::size_t>(i)] = v[i];
}
void PutQuat(std::array<double, 4>& out, const Eigen::Quaterniond& q) {
  out = {q.w(), q.x(), q.y(), q.z()};
}

// What the loop thread hands to the publisher thread each cycle.
struct Outbox {
  std::uint64_t step = 0;
  double stamp = 0.0;
  pivot::sim::JointTargets targets;
  pivot::control_loop::LoopStatus status;
  bool stepped = false;   // status is fresh (false: a re-sent command, no status)
  bool has_status = false;  // some cycle has run the loop (status holds real values)
  bool held = false;      // the loop was not stepped (hold says why)
  bool status_only = false;  // a status while the state is silent: no command goes out
  ctl::ControlHold hold = ctl::HOLD_NONE;
  bool fault = false;          // a sticky deadman hold: the status says PHASE_FAULT
  std::uint64_t moved_on_step = 0;  // lockstep: the robot went on after this step
  bool estop_engaged = false;  // HOLD_ESTOP: still engaged (else released, awaiting reset)
  double state_silence = 0.0;  // [s]
  double hold_silence = 0.0;   // [s]
  double loop_period_us = 0.0;
  std::uint64_t overruns = 0;
};

class PivotControl : public Service {
 public:
  PivotControl(pivot::control_loop::ControlLoopOptions options,
               pivot::pivot_control::StateDeadmanOptions deadman, std::string urdf,
               std::uint64_t estimate_delay_steps)
      : base_options_(std::move(options)), deadman_(deadman), urdf_(std::move(urdf)),
        estimates_(estimate_delay_steps) {}

  void OnConfigure(ServiceContext& context) override {
    model_ = std::make_unique<pivot::robot_model::Model>(pivot::robot_model::LoadModel(
        urdf_.empty() ? pivot::robot_model::DefaultUrdfPath() : urdf_));
    loop_ = std::make_unique<pivot::control_loop::ControlLoop>(*model_, base_options_);
    command_writer_ = &context.node.CreateWriter<pivot::robot::JointCommandPubSubType>(
        "pivot/robot/command", profile::kStream);
    status_writer_ = &context.node.CreateWriter<ctl::ControlStatusPubSubType>(
        "pivot/control/status", profile::kStream);
    result_writer_ = &context.node.CreateWriter<ctl::PlanResultPubSubType>(
        "pivot/control/plan_result", profile::kEvent);
    context.node.CreateReader<pivot::robot::RobotStatePubSubType>(
        "pivot/robot/state", profile::kStream,
        [this](const pivot::robot::RobotState& s, const SampleMeta&) {
          // Timed here, at the arrival: the deadman's verdict must not depend on when the
          // loop thread wakes.
          const auto arrival = Clock::now();
          {
            std::lock_guard<std::mutex> lock(in_mutex_);
            pivot::sim::FromIdl(s, &inbox_);
            inbox_arrival_ = arrival;
            inbox_fresh_ = true;
          }
          in_cv_.notify_one();
        });
    context.node.CreateReader<ctl::PivotPlanPubSubType>(
        "pivot/control/plan", profile::kLatched,
        [this, &context](const ctl::PivotPlan& p, const SampleMeta&) { OnPlan(p, context); });
    context.node.CreateReader<ctl::ControlCommandPubSubType>(
        "pivot/control/command", profile::kEvent,
        [this](const ctl::ControlCommand& c, const SampleMeta&) { OnCommand(c); });
    context.node.CreateReader<Tolerant<pivot::safety::EStopPubSubType>>(
        "pivot/safety/estop", profile::kLatched,
        [this](const pivot::safety::EStop& e, const SampleMeta&) { OnEStop(e); });
    // Estimates go to the loop thread through a wait-free queue (the listener thread is its
    // only producer); the loop applies each at a step fixed by the estimate (EstimateSchedule).
    context.node.CreateReader<pivot::estimator::ObjectEstimatePubSubType>(
        "pivot/estimator/object", profile::kStream,
        [this](const pivot::estimator::ObjectEstimate& e, const SampleMeta&) {
          if (!estimate_queue_.push(pivot::pivot_control::EstimateFromIdl(e))) ++estimates_overflow_;
        });
    plan_id_.reserve(64);
    spdlog::info("robot clock {}: safe hold after {:.3f} s without robot state ({})",
                 deadman_.options().mode == pivot::pivot_control::RobotClockMode::kRealtime ? "realtime" : "lockstep",
                 deadman_.options().threshold_s(),
                 deadman_.options().mode == pivot::pivot_control::RobotClockMode::kRealtime
                     ? "sticky: reset or a new plan resumes"
                     : "reported while silent, over at the next lockstep step");
  }

  int Run(ServiceContext& context) override {
    std::thread publisher([this, &context] { PublishLoop(context); });
    auto& cycles = context.counters.Get("cycles");
    auto& resent = context.counters.Get("resent_commands");
    auto& overruns = context.counters.Get("overruns");
    auto& deadman_holds = context.counters.Get("deadman_holds");
    auto& estop_holds = context.counters.Get("estop_holds");
    auto& estimates_applied = context.counters.Get("estimates_applied");
    auto& estimates_late = context.counters.Get("estimates_late");
    auto& estimates_dropped = context.counters.Get("estimates_dropped");
    pivot::pivot_control::TimedEstimate estimate;  // the newest due one (any plan)
    bool have_estimate = false;
    double running_start = 0.0;  // start time of the plan loop_ runs
    pivot::sim::RobotSample sample;
    bool have_last = false;
    std::uint64_t last_step = 0;
    Clock::time_point last_arrival{};
    Outbox out;
    std::uint64_t estop_seen = 0;  // engagements taken into the latch
    bool estop_latched = false;    // loop thread only; safe_held_ mirrors it for OnPlan
    while (!context.stop.stop_requested()) {
      bool got = false;
      Clock::time_point arrival;
      {
        std::unique_lock<std::mutex> lock(in_mutex_);
        // Until a state arrives or the deadman's next deadline (threshold, or one period while
        // held): the silence is measured here, on the loop thread.
        got = in_cv_.wait_until(lock, deadman_.NextCheck(Clock::now()), [&] { return inbox_fresh_; });
        if (got) {
          sample = inbox_;
          arrival = inbox_arrival_;
          inbox_fresh_ = false;
        }
      }
      // Every engagement since the last look latches the hold, even one released meanwhile.
      const std::uint64_t engagements = estop_engagements_.load();
      if (engagements != estop_seen) {
        estop_seen = engagements;
        if (!estop_latched) ++estop_holds;
        estop_latched = true;
      }
      deadman_.SetPlanRunning(out.has_status && Running(out.status.out.phase) && !held_.load() &&
                              !estop_latched);
      if (!got) {
        const bool was_holding = deadman_.holding();
        if (!deadman_.OnSilence(Clock::now()) || !have_last) continue;
        if (!was_holding) ++deadman_holds;
        // Held for silence: the status once a period, repeating the last step; no command.
        out.status_only = true;
        out.stepped = true;
        out.held = true;
        FillHold(estop_latched, Clock::now(), &out);
        safe_held_.store(deadman_.sticky() || estop_latched);
        Post(out);
        continue;
      }
      out.status_only = false;
      const bool was_holding = deadman_.holding();
      const auto verdict = deadman_.OnState(sample.step, arrival);
      if (!was_holding && deadman_.holding()) ++deadman_holds;
      context.loop.BeginCycle();
      out.step = sample.step;
      out.stamp = sample.stamp;
      out.stepped = false;
      if (verdict == pivot::pivot_control::StateDeadman::Verdict::kResent ||
          (have_last && sample.step == last_step)) {
        ++resent;  // the same state again: same answer
      } else {
        // The plan thread holds plan_mutex_ only for pointer moves and a phase check, a few
        // microseconds. Retry the lock briefly rather than skip the cycle: a skipped cycle
        // depends on wall-clock timing and would break lockstep repeatability. Bounded, so
        // the loop never waits on the plan thread for more than 200 us.
        std::unique_lock<std::mutex> plan_lock(plan_mutex_, std::try_to_lock);
        if (!plan_lock.owns_lock()) {
          const auto give_up = arrival + std::chrono::microseconds(200);
          while (!plan_lock.try_lock() && Clock::now() < give_up) std::this_thread::yield();
        }
        const bool locked = plan_lock.owns_lock();
        if (locked && reset_requested_.exchange(false)) {
          // The explicit command that ends a sticky deadman hold and a released e-stop's hold.
          loop_->Reset();
          deadman_.Clear();
          if (!estop_engaged_.load()) estop_latched = false;
        }
        if (locked && pending_ && !retired_ && sample.stamp >= pending_start_ - 1e-9 &&
            !estop_engaged_.load()) {
          // The accepted plan starts at this state, on a controller that has seen nothing
          // before it. Pointer moves only; the old loop is freed by the plan thread. A new
          // plan is an explicit resume too.
          retired_ = std::move(loop_);
          loop_ = std::move(pending_);
          running_start = pending_start_;
          loop_->Start();
          held_.store(false);
          deadman_.Clear();
          estop_latched = false;
        }
        safe_held_.store(deadman_.sticky() || estop_latched);
        out.held = !locked || held_.load() || deadman_.holding() || estop_latched;
        {
          pivot::pivot_control::TimedEstimate e;
          while (estimate_queue_.pop(e)) estimates_.Push(e);
          if (estimates_.Take(sample.step, &estimate)) {
            have_estimate = true;
            ++estimates_applied;
          }
          estimates_late.store(estimates_.late());
          estimates_dropped.store(estimates_.dropped() + estimates_overflow_.load());
        }
        if (!out.held) {
          // The estimator restarts with every plan: an estimate from before this plan's start
          // describes data of another run of the box (or another box).
          loop_->SetObjectEstimate(have_estimate && estimate.stamp >= running_start - 1e-9
                                       ? estimate.estimate
                                       : pivot::control::ObjectEstimateInput{});
          loop_->Step(sample, &out.targets, &out.status);
          out.has_status = true;
          out.hold = ctl::HOLD_NONE;
          out.fault = false;
          out.state_silence = 0.0;
          out.hold_silence = 0.0;
        } else {
          if (!have_last) out.targets.q = sample.q;  // nothing commanded yet: hold where the robot is
          if (deadman_.holding() || estop_latched) {
            FillHold(estop_latched, arrival, &out);
          } else {
            out.hold = locked ? ctl::HOLD_COMMAND : ctl::HOLD_PLAN_SWAP;
            out.fault = false;
            out.state_silence = 0.0;
          }
        }
        // Held cycles re-publish the last status (message says held), so readers see the
        // controller alive and where it stopped.
        out.stepped = true;
        if (have_last) {
          out.loop_period_us =
              std::chrono::duration<double, std::micro>(arrival - last_arrival).count();
        }
        last_step = sample.step;
        have_last = true;
        ++cycles;
      }
      last_arrival = arrival;
      context.loop.EndCycle();
      const double work_us = std::chrono::duration<double, std::micro>(Clock::now() - arrival).count();
      if (work_us > 5000.0) ++overruns;
      out.overruns = static_cast<std::uint64_t>(overruns.load());
      Post(out);
    }
    {
      std::lock_guard<std::mutex> lock(out_mutex_);
      publisher_stop_ = true;
    }
    out_cv_.notify_one();
    publisher.join();
    return 0;
  }

  void OnDeactivate(ServiceContext&) override {
    command_writer_->WaitForAcknowledgments(std::chrono::seconds(2));
    status_writer_->WaitForAcknowledgments(std::chrono::seconds(2));
  }

 private:
  // Loop thread: the hold fields of the outbox (deadman first: a sticky one is the fault).
  void FillHold(bool estop_latched, Clock::time_point now, Outbox* out) {
    out->state_silence = deadman_.SilenceAt(now);
    if (deadman_.holding()) {
      out->hold = ctl::HOLD_STATE_SILENT;
      out->fault = deadman_.sticky();
      out->moved_on_step = deadman_.moved_on_step();
      out->hold_silence = deadman_.hold_silence_s();
    } else if (estop_latched) {
      out->hold = ctl::HOLD_ESTOP;
      out->fault = false;
      out->estop_engaged = estop_engaged_.load();
      out->hold_silence = 0.0;
    }
  }

  void Post(const Outbox& out) {
    {
      std::lock_guard<std::mutex> lock(out_mutex_);
      outbox_ = out;
      outbox_fresh_ = true;
    }
    out_cv_.notify_one();
  }

  void PublishLoop(ServiceContext& context) {
    Outbox o;
    pivot::robot::JointCommand cmd;
    ctl::ControlStatus st;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(out_mutex_);
        out_cv_.wait(lock, [&] { return outbox_fresh_ || publisher_stop_; });
        if (publisher_stop_ && !outbox_fresh_) return;
        o = outbox_;
        outbox_fresh_ = false;
      }
      if (!o.status_only) {
        cmd.step(o.step);
        cmd.stamp(o.stamp);
        for (int i = 0; i < pivot::sim::kNumJoints; ++i) cmd.q()[i] = o.targets.q[i];
        command_writer_->Write(cmd);
      }
      if (o.stepped) {
        FillStatus(o, &st);
        status_writer_->Write(st);
        if (o.hold != last_hold_ || o.fault != last_fault_) {
          if (o.hold == ctl::HOLD_STATE_SILENT || o.hold == ctl::HOLD_ESTOP) {
            spdlog::warn("t {:.3f} step {}: {} (silence {:.1f} ms)", o.stamp, o.step, st.message().to_string(),
                         o.state_silence * 1e3);
            context.set_detail(st.message().to_string());
          } else if (last_hold_ == ctl::HOLD_STATE_SILENT || last_hold_ == ctl::HOLD_ESTOP) {
            spdlog::info("t {:.3f} step {}: safe hold over ({})", o.stamp, o.step,
                         o.hold == ctl::HOLD_NONE ? "running" : st.message().to_string());
          }
          last_hold_ = o.hold;
          last_fault_ = o.fault;
        }
        const auto phase = o.status.out.phase;
        if (phase != last_phase_) {
          spdlog::info("t {:.3f} phase {} {}", o.stamp, pivot::control::PhaseName(phase),
                       o.status.out.message);
          context.set_detail(std::string(pivot::control::PhaseName(phase)) +
                             (o.status.out.message[0] ? std::string(": ") + o.status.out.message : ""));
          last_phase_ = phase;
        }
      }
    }
  }

  void FillStatus(const Outbox& o, ctl::ControlStatus* st) {
    const auto& s = o.status;
    const auto& out = s.out;
    st->step(o.step);
    st->stamp(o.stamp);
    st->phase(o.fault ? ctl::PHASE_FAULT : ToIdl(out.phase));
    st->message(HoldMessage(o, out.message));
    {
      std::lock_guard<std::mutex> lock(id_mutex_);
      st->plan_id(plan_id_);
    }
    st->segment_index(out.segment_index);
    st->segment_count(s.segment_count);
    st->sequence_time(out.sequence_time);
    st->steps_done(out.steps_done);
    st->steps_planned(steps_planned_.load());
    st->step_phase(static_cast<int32_t>(out.step_phase));
    st->vertex(s.vertex);
    st->contact_state(static_cast<int32_t>(s.contact));
    Put<3>(st->force_right_raw(), s.wrench_right_raw);
    Put<3>(st->force_left_raw(), s.wrench_left_raw);
    Put<3>(st->force_right_avg(), s.wrench_right_avg);
    Put<3>(st->force_left_avg(), s.wrench_left_avg);
    st->normal_force_right(out.right_force);
    st->normal_force_left(out.left_force);
    st->impedance_position(out.impedance_position);
    Put<2>(st->p_s(), out.p_s);
    Put<2>(st->p_s_desired(), out.p_s_desired);
    st->balance_margin(out.balance_margin);
    Put<3>(st->com(), out.com);
    Put<2>(st->com_reference(), out.com_reference);
    st->com_margin(out.com_margin);
    Put<2>(st->waist_offset(), out.waist_offset);
    Put<3>(st->waist_shift(), out.waist_shift);
    Put<3>(st->base_position(), s.base_estimate.translation());
    PutQuat(st->base_orientation(), Eigen::Quaterniond(s.base_estimate.linear()));
    st->hand_error_right(out.right_hand_error);
    st->hand_error_left(out.left_hand_error);
    st->hand_rotation_error_right(out.right_hand_rotation_error);
    st->hand_rotation_error_left(out.left_hand_rotation_error);
    Put<3>(st->hand_target_right(), out.right_hand_target);
    Put<3>(st->hand_target_left(), out.left_hand_target);
    // The box: measured through the hands while they hold it (with the estimator's grasp
    // offsets once in use), frozen at release; the plan's pose when there is none.
    Put<3>(st->box_planned_position(), out.box_planned.translation);
    PutQuat(st->box_planned_orientation(), Eigen::Quaterniond(out.box_planned.rotation));
    const auto& box = out.box_measured_valid ? out.box_measured : out.box_planned;
    st->box_estimate_valid(out.box_measured_valid);
    st->estimate_mass_used(out.estimate_mass_used);
    st->estimate_grasp_used(out.estimate_grasp_used);
    st->box_mass_used(out.box_mass_used);
    Put<3>(st->box_position(), box.translation);
    PutQuat(st->box_orientation(), Eigen::Quaterniond(box.rotation));
    st->control_step_us(s.step_time_us);
    st->loop_period_us(o.loop_period_us);
    st->overruns(o.overruns);
    st->hold(o.held ? o.hold : ctl::HOLD_NONE);
    st->state_silence(o.state_silence);
    st->hold_silence(o.hold == ctl::HOLD_STATE_SILENT ? o.hold_silence : 0.0);
  }

  // ControlStatus.message (string<96>): the controller's own note, or why it holds.
  std::string HoldMessage(const Outbox& o, const char* running) {
    if (!o.held) return running;
    char m[160];
    switch (o.hold) {
      case ctl::HOLD_STATE_SILENT: {
        const auto& d = deadman_.options();
        if (d.mode == pivot::pivot_control::RobotClockMode::kRealtime) {
          std::snprintf(m, sizeof m, "safe hold: no robot state for %.1f ms (%d periods of %.0f ms); last step %llu",
                        o.hold_silence * 1e3, d.realtime_periods, d.period_s * 1e3,
                        static_cast<unsigned long long>(o.step));
        } else if (o.fault) {
          std::snprintf(m, sizeof m, "safe hold: the robot moved on without the controller after step %llu (lockstep)",
                        static_cast<unsigned long long>(o.moved_on_step));
        } else {
          std::snprintf(m, sizeof m, "safe hold: no robot state for %.2f s (lockstep: resumes at step %llu)",
                        o.state_silence, static_cast<unsigned long long>(o.step + 1));
        }
        break;
      }
      case ctl::HOLD_ESTOP:
        if (o.estop_engaged) {
          std::lock_guard<std::mutex> lock(estop_mutex_);
          std::snprintf(m, sizeof m, "e-stop hold: engaged by %s", estop_who_.c_str());
        } else {
          std::snprintf(m, sizeof m, "e-stop hold: released; COMMAND_RESET or a new plan resumes");
        }
        break;
      case ctl::HOLD_COMMAND: return "held by command";  // the operator gateway's kHeldMessage
      case ctl::HOLD_PLAN_SWAP: return "loading plan";
      default: return running;
    }
    return std::string(m).substr(0, 95);
  }

  void OnPlan(const ctl::PivotPlan& p, ServiceContext& context) {
    ctl::PlanResult result;
    result.plan_id(p.plan_id());
    result.step(inbox_step());
    std::string why;
    pivot::pivot_control::DecodedPlan plan;
    bool ok = pivot::pivot_control::DecodePlan(p, &plan, &why);
    std::unique_ptr<pivot::control_loop::ControlLoop> fresh, retired;
    if (ok) {
      try {
        // The new plan starts where the robot stands now (world frame kept across plans).
        // Taken from the outbox, not from loop_ under plan_mutex_: the loop thread try-locks
        // that one and would skip a cycle, which breaks lockstep repeatability.
        // So does the waist height target (PivotController::SetStance says why).
        Eigen::Isometry3d right_sole, left_sole;
        double waist_height = std::nan("");
        bool have_stance;
        {
          std::lock_guard<std::mutex> lock(out_mutex_);
          have_stance = outbox_.has_status;
          right_sole = outbox_.status.right_sole;
          left_sole = outbox_.status.left_sole;
          waist_height = outbox_.status.waist_height_target;
        }
        fresh = std::make_unique<pivot::control_loop::ControlLoop>(
            *model_, pivot::pivot_control::OptionsForPlan(base_options_, plan));
        if (have_stance) fresh->controller().SetStance(right_sole, left_sole, waist_height);
        ok = fresh->LoadPlan(plan.box, plan.initial, plan.steps, &why);
      } catch (const std::exception& e) {
        ok = false;
        why = e.what();
      }
    }
    if (ok) {
      std::lock_guard<std::mutex> lock(plan_mutex_);
      const auto phase = loop_->controller().phase();
      const bool busy = phase != pivot::control::Phase::kIdle &&
                        phase != pivot::control::Phase::kDone &&
                        phase != pivot::control::Phase::kFault;
      std::string who;
      if (EStopEngaged(&who)) {
        ok = false;
        why = "e-stop engaged by " + who + ": release it (pivot/safety/estop) before sending a plan";
      } else if ((busy && !held_.load() && !safe_held_.load()) || pending_) {
        ok = false;
        why = pending_ ? std::string("another plan is waiting for its start time")
                       : std::string("controller busy (") + pivot::control::PhaseName(phase) +
                             "): hold or wait for it to finish before sending a new plan";
      } else {
        const auto& segs = fresh->controller().trajectory().segments();
        const auto final_pose = segs.back().end_pose.Floor();
        result.predicted_final({final_pose.x, final_pose.y, final_pose.yaw});
        int steps = 0;
        for (const auto& s : plan.steps) steps += s.type == pivot::pivot_geometry::StepType::kStep;
        steps_planned_.store(steps);
        retired = std::move(retired_);  // freed below, outside the lock
        pending_ = std::move(fresh);
        pending_start_ = p.start_time();
        std::lock_guard<std::mutex> id_lock(id_mutex_);
        plan_id_ = p.plan_id().to_string();
      }
    }
    result.accepted(ok);
    result.reason(ok ? "" : why.substr(0, 255));
    if (ok) {
      spdlog::info("plan '{}' accepted: {} items, predicted final box ({:.4f}, {:.4f}, {:.4f})",
                   p.plan_id().to_string(), p.items().size(), result.predicted_final()[0],
                   result.predicted_final()[1], result.predicted_final()[2]);
    } else {
      spdlog::warn("plan '{}' refused: {}", p.plan_id().to_string(), why);
      ++context.counters.Get("plans_refused");
    }
    result_writer_->Write(result);
  }

  void OnCommand(const ctl::ControlCommand& c) {
    if (c.kind() == ctl::COMMAND_HOLD) {
      held_.store(true);
      spdlog::info("hold commanded: {}", c.reason().to_string());
    } else if (c.kind() == ctl::COMMAND_RESET) {
      reset_requested_.store(true);
      held_.store(false);
      spdlog::info("reset commanded: {}", c.reason().to_string());
    }
  }

  void OnEStop(const pivot::safety::EStop& e) {
    const std::string source = e.source().to_string();
    std::unique_ptr<pivot::control_loop::ControlLoop> dropped;
    bool any = false;
    {
      std::lock_guard<std::mutex> lock(estop_mutex_);
      auto& entry = estops_[source];
      const bool was = entry.first;
      entry = {e.engaged(), e.reason().to_string()};
      estop_who_.clear();
      for (const auto& [src, st] : estops_) {
        if (!st.first) continue;
        any = true;
        estop_who_ = "'" + src + "'" + (st.second.empty() ? std::string() : ": " + st.second);
        break;
      }
      estop_engaged_.store(any);
      if (e.engaged() && !was) estop_engagements_.fetch_add(1);
    }
    if (e.engaged()) {
      // A plan accepted before the e-stop must not start after its release.
      std::lock_guard<std::mutex> lock(plan_mutex_);
      dropped = std::move(pending_);
    }
    spdlog::warn("e-stop {} by '{}'{}{}; {}", e.engaged() ? "engaged" : "released", source,
                 e.reason().size() ? ": " : "", e.reason().to_string(),
                 any ? "holding" : "held until COMMAND_RESET or a new plan");
    if (dropped) spdlog::warn("the plan waiting for its start time was dropped (e-stop)");
  }

  bool EStopEngaged(std::string* who) {
    std::lock_guard<std::mutex> lock(estop_mutex_);
    if (!estop_engaged_.load()) return false;
    *who = estop_who_;
    return true;
  }

  std::uint64_t inbox_step() {
    std::lock_guard<std::mutex> lock(in_mutex_);
    return inbox_.step;
  }

  pivot::control_loop::ControlLoopOptions base_options_;
  pivot::pivot_control::StateDeadman deadman_;  // loop thread only
  std::string urdf_;
  std::unique_ptr<pivot::robot_model::Model> model_;
  std::unique_ptr<pivot::control_loop::ControlLoop> loop_;
  Writer<pivot::robot::JointCommandPubSubType>* command_writer_ = nullptr;
  Writer<ctl::ControlStatusPubSubType>* status_writer_ = nullptr;
  Writer<ctl::PlanResultPubSubType>* result_writer_ = nullptr;

  std::mutex in_mutex_;
  std::condition_variable in_cv_;
  pivot::sim::RobotSample inbox_;
  Clock::time_point inbox_arrival_{};
  bool inbox_fresh_ = false;

  std::mutex out_mutex_;
  std::condition_variable out_cv_;
  Outbox outbox_;
  bool outbox_fresh_ = false;
  bool publisher_stop_ = false;

  // Listener thread -> loop thread; the loop thread alone touches estimates_.
  boost::lockfree::spsc_queue<pivot::pivot_control::TimedEstimate, boost::lockfree::capacity<64>> estimate_queue_;
  std::atomic<std::uint64_t> estimates_overflow_{0};
  pivot::pivot_control::EstimateSchedule estimates_;

  std::mutex plan_mutex_;  // guards loop_ replacement; the loop thread only try-locks it
  std::unique_ptr<pivot::control_loop::ControlLoop> pending_;  // accepted, waiting for its start
  double pending_start_ = 0.0;
  std::unique_ptr<pivot::control_loop::ControlLoop> retired_;  // swapped out, freed off-loop
  std::atomic<bool> held_{false};
  std::atomic<bool> reset_requested_{false};
  std::atomic<bool> safe_held_{false};  // sticky deadman or latched e-stop (loop thread writes)
  std::mutex estop_mutex_;
  std::map<std::string, std::pair<bool, std::string>> estops_;  // source -> engaged, reason
  std::string estop_who_;                                       // first engaged source, for messages
  std::atomic<bool> estop_engaged_{false};
  std::atomic<std::uint64_t> estop_engagements_{0};
  std::atomic<int> steps_planned_{0};
  std::mutex id_mutex_;
  std::string plan_id_;
  pivot::control::Phase last_phase_ = pivot::control::Phase::kIdle;
  ctl::ControlHold last_hold_ = ctl::HOLD_NONE;  // publisher thread
  bool last_fault_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("pivot_control: the 200 Hz pivoting control loop (impedance grasp, balance, "
               "whole-body IK, resolved-momentum stepping)");
  CommonOptions common;
  AddCommonOptions(app, &common);
  pivot::control_loop::ControlLoopOptions options;
  auto& c = options.controller;
  std::string urdf;
  app.add_option("--urdf", urdf, "robot model (default sim/models/hrp2.urdf)");
  pivot::pivot_control::StateDeadmanOptions deadman;
  std::string robot_mode = "lockstep";
  app.add_option("--robot-mode", robot_mode,
                 "the robot gateway's clock: lockstep (default) or realtime; sets the safe hold on "
                 "state silence (state_deadman.h)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--deadman-periods", deadman.realtime_periods,
                 "realtime: safe hold after this many state periods without a new state (3)");
  app.add_option("--lockstep-deadman", deadman.lockstep_timeout_s,
                 "lockstep: safe hold reported after this much wall time without a new state, s (0.5)");
  app.add_option("--impedance-mass", c.impedance.mass, "m of eq. (2), kg (paper 10)");
  app.add_option("--impedance-damping", c.impedance.damping, "c of eq. (2), N s/m (paper 300)");
  app.add_option("--force-window", options.force_average.window, "F/T samples averaged (paper 20)");
  app.add_option("--step-trigger", c.step_trigger_distance, "D: step after the box moved this far, m (paper 0.05)");
  std::uint64_t estimate_delay = 200;
  app.add_option("--estimate-delay", estimate_delay,
                 "control steps after an object estimate's newest sample at which it takes effect (200 = 1 s)");
  app.add_flag("!--no-object-estimate", c.use_object_estimate,
               "run on the plan's nominal box only (ignore pivot/estimator/object)");
  CLI11_PARSE(app, argc, argv);
  std::string why;
  if (!options.IsValid(&why)) {
    std::fprintf(stderr, "pivot_control: %s\n", why.c_str());
    return 2;
  }
  deadman.mode = robot_mode == "realtime" ? pivot::pivot_control::RobotClockMode::kRealtime
                                          : pivot::pivot_control::RobotClockMode::kLockstep;
  if (!deadman.IsValid(&why)) {
    std::fprintf(stderr, "pivot_control: %s\n", why.c_str());
    return 2;
  }
  PivotControl service(options, deadman, urdf, estimate_delay);
  return RunService(service, common, "pivot_control");
}
