// Faults of the deployed mesh (issue 8, "Faults"): the real processes on domain 73, lockstep,
// the paper's box at (0.38, 0, 0), and one fault each. Every case asserts what the fault must
// show (an ABORTED goal with a reason, a hold, a process alive and answering, a restart) and
// prints the figures (how long to hold, to abort, how much garbage, what survived) that
// README.md collects. Goals are short (0.1 m ahead); SUCCEEDED is asserted only by the packet
// loss case run by hand, where it held in every run made (README.md); elsewhere the fault's own
// signs are.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

#include <pivot_idl/operator_apiPubSubTypes.h>
#include <pivot_idl/safetyPubSubTypes.h>

#include "faults_support.h"
#include "pivot/mesh/profiles.h"
#include "pivot/mesh/thread_priority.h"
#include "pivot/operator_gateway/idl_adapters.h"

namespace {

using namespace std::chrono_literals;
using namespace pivot::faults_test;
namespace api = pivot::api;
namespace ctl = pivot::control;
using pivot::testing::WaitUntil;
using Clock = std::chrono::steady_clock;

constexpr auto kUp = 60s;
const std::string kD = std::to_string(kDomain);

std::string ReasonOf(const std::optional<api::GoalState>& s) { return s ? s->reason().to_string() : "(none)"; }

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Sends a short goal and waits until the controller runs its plan (PHASE_MANIPULATE).
void StartShortGoal(Watcher& w, Mesh& mesh, const std::string& id) {
  w.Send(id, 0.48, 0.0, 0.0);
  ASSERT_TRUE(w.WaitAccepted(id, 10s)) << mesh.Logs();
  ASSERT_TRUE(w.WaitPhase(ctl::PHASE_MANIPULATE, 60s)) << mesh.Logs();
}

}  // namespace

// 1. SIGKILL of the robot gateway mid-goal: the mesh clock stops with it, the controller gets no
// state and goes silent; the operator gateway sees the robot state silent for 1 s of wall time
// (200 periods) and ABORTS the goal naming the robot. It still answers goals afterwards.
TEST(Faults, RobotGatewayKilledMidGoalAbortsNamingTheRobot) {
  Mesh mesh("robot_kill");
  mesh.StartScene(kDomain, false);
  Watcher w(kDomain);
  ASSERT_TRUE(WaitUntil([&] { return w.Ready(); }, kUp)) << mesh.Logs();
  ASSERT_NO_FATAL_FAILURE(StartShortGoal(w, mesh, "robot-killed"));
  ASSERT_TRUE(w.WaitSim(0.3, 30s));
  const double sim_at_kill = w.LatestStamp();
  const long status_at_kill = w.StatusCount();
  const auto t_kill = Clock::now();
  mesh.Get("hrp2_gateway").Signal(SIGKILL, true);
  ASSERT_TRUE(mesh.Get("hrp2_gateway").Wait(10s).has_value());
  ASSERT_TRUE(w.WaitFor("robot-killed", api::GOAL_ABORTED, 20s)) << mesh.Logs();
  const double to_abort = Seconds(t_kill);
  const auto aborted = w.Find("robot-killed", api::GOAL_ABORTED);
  const std::string reason = ReasonOf(aborted);
  EXPECT_TRUE(Contains(reason, "the robot went silent")) << reason;
  EXPECT_TRUE(Contains(reason, "hrp2_gateway")) << reason;
  EXPECT_EQ(w.TerminalCount("robot-killed"), 1);
  // The controller's status went quiet with the robot (lockstep: no state, no step).
  const long status_after = w.StatusCount();
  std::this_thread::sleep_for(500ms);  // evidence only: statuses counted over half a second
  const long status_later = w.StatusCount();
  const auto last = w.Status();
  EXPECT_TRUE(mesh.Running("operator_gateway")) << mesh.Logs();
  EXPECT_TRUE(mesh.Running("pivot_control")) << mesh.Logs();
  // The controller's own lockstep deadman (0.5 s of wall time) reports the hold and keeps its
  // status going, but it is no fault: in lockstep the robot cannot have moved without it, and
  // the goal's verdict stays the operator gateway's.
  ASSERT_TRUE(WaitUntil([&] { return w.FirstHold(ctl::HOLD_STATE_SILENT).has_value(); }, 10s)) << mesh.Logs();
  const auto hold = *w.FirstHold(ctl::HOLD_STATE_SILENT);
  EXPECT_NE(hold.status.phase(), ctl::PHASE_FAULT) << hold.status.message();
  EXPECT_TRUE(Contains(hold.status.message().to_string(), "(lockstep: resumes at step")) << hold.status.message();
  EXPECT_GE(hold.status.hold_silence(), 0.5 - 1e-9);
  // Still answering: a new goal is accepted and, with no robot, aborted for the same reason.
  w.Send("after-robot-death", 0.48, 0.0, 0.0);
  ASSERT_TRUE(w.WaitAccepted("after-robot-death", 10s)) << mesh.Logs();
  ASSERT_TRUE(w.WaitFor("after-robot-death", api::GOAL_ABORTED, 20s)) << mesh.Logs();
  EXPECT_TRUE(Contains(ReasonOf(w.Find("after-robot-death", api::GOAL_ABORTED)), "the robot went silent"))
      << ReasonOf(w.Find("after-robot-death", api::GOAL_ABORTED));
  std::printf("robot gateway SIGKILLed at sim %.3f s: goal ABORTED %.2f s (wall) later: '%s'; controller "
              "statuses after the kill: %ld (then %ld more in 0.5 s), its last phase %d '%s'; its lockstep hold "
              "after %.3f s: '%s'\n",
              sim_at_kill, to_abort, reason.c_str(), status_after - status_at_kill, status_later - status_after,
              static_cast<int>(last.phase()), last.message().c_str(), hold.status.hold_silence(),
              hold.status.message().c_str());
}

// 1b. The same kill with the robot on its own wall clock (hrp2_gateway --mode realtime, the
// controller told so): the controller's own deadman holds after 3 periods (15 ms) of silence,
// says so on its status (PHASE_FAULT, HOLD_STATE_SILENT, "safe hold: no robot state for ...")
// and keeps publishing it; the operator gateway ABORTS the goal with the controller's reason.
// The silence figure is the controller's own (ControlStatus.hold_silence, its loop thread's
// clock). First the robot must keep its 200 Hz here: no hold at all before the kill.
TEST(Faults, RobotGatewayKilledRealtimeControllerHoldsWithinThreePeriods) {
  // The precondition is the machine's, not the controller's: a 2-core VM now and then keeps even
  // a SCHED_FIFO thread off the CPU for 15-25 ms (services/mesh bench_thread_stalls), and the
  // controller rightly holds. Such a run says nothing of the hold after a kill, so the scene is
  // started afresh, at most kAttempts times, and every miss is printed.
  constexpr int kAttempts = 3;
  std::unique_ptr<Mesh> mesh_ptr;
  std::unique_ptr<Watcher> w_ptr;
  std::optional<StateSample> before;
  auto held_early = [&] { return w_ptr->FirstHold(ctl::HOLD_STATE_SILENT).has_value(); };
  int attempt = 0;
  for (attempt = 1; attempt <= kAttempts; ++attempt) {
    w_ptr.reset();
    mesh_ptr.reset();
    mesh_ptr = std::make_unique<Mesh>("robot_kill_rt");
    Mesh& mesh = *mesh_ptr;
    mesh.StartScene(kDomain, false, "realtime");
    w_ptr = std::make_unique<Watcher>(kDomain);
    Watcher& w = *w_ptr;
    ASSERT_TRUE(WaitUntil([&] { return w.Ready(); }, kUp)) << mesh.Logs();
    // Can realtime keep up on this machine? Over 2 s of wall time: steps published and the
    // longest gap between two states the test received.
    w.ResetGap();
    const auto s0 = *w.LatestState();
    const auto t0 = Clock::now();
    std::this_thread::sleep_for(2s);  // a measurement window, not a wait for an event
    const auto s1 = *w.LatestState();
    const double rate = static_cast<double>(s1.step - s0.step) / Seconds(t0);
    const double idle_gap = w.MaxStateGap();
    const auto idle_over = w.StateGapsOver();
    w.ResetGap();
    w.Send("robot-killed-rt", 0.48, 0.0, 0.0);
    ASSERT_TRUE(w.WaitAccepted("robot-killed-rt", 10s)) << mesh.Logs();
    // Before the goal, a realtime start-up pause can be reported as a (non-sticky) hold: no plan
    // ran. From here on any hold is a sticky fault that would abort the goal.
    const long idle_holds = w.HoldCount(ctl::HOLD_STATE_SILENT);
    w.ResetHolds();
    WaitUntil([&] { return w.Status().phase() == ctl::PHASE_MANIPULATE || held_early(); }, 60s);
    if (!held_early()) w.WaitSim(0.3, 30s);
    const double goal_gap = w.MaxStateGap();
    const auto goal_over = w.StateGapsOver();
    std::printf("attempt %d, realtime (%s): %.1f states/s over 2 s idle; at the test's own (normal priority) "
                "reader the longest state gap %.1f ms (gaps > 10/15/20/50 ms: %ld/%ld/%ld/%ld), from the goal to "
                "the kill longest %.1f ms (%ld/%ld/%ld/%ld); controller hold statuses before the goal (idle): %ld\n",
                attempt,
                mesh.realtime_priority() ? ("SCHED_FIFO " + std::to_string(pivot::mesh::kControlLoopPriority)).c_str()
                                         : "normal priority",
                rate, idle_gap * 1e3, idle_over[0], idle_over[1], idle_over[2], idle_over[3], goal_gap * 1e3,
                goal_over[0], goal_over[1], goal_over[2], goal_over[3], idle_holds);
    before = w.LatestState();
    if (!held_early()) break;
    std::printf("attempt %d: the controller held before the kill (the machine did not keep realtime): '%s'\n",
                attempt, w.FirstHold(ctl::HOLD_STATE_SILENT)->status.message().c_str());
  }
  ASSERT_LE(attempt, kAttempts) << "realtime did not keep up before the kill in " << kAttempts << " fresh scenes";
  Mesh& mesh = *mesh_ptr;
  Watcher& w = *w_ptr;
  ASSERT_EQ(w.Status().phase(), ctl::PHASE_MANIPULATE) << mesh.Logs();
  const auto t_kill = Clock::now();
  mesh.Get("hrp2_gateway").Signal(SIGKILL, true);
  ASSERT_TRUE(mesh.Get("hrp2_gateway").Wait(10s).has_value());
  ASSERT_TRUE(WaitUntil([&] { return w.FirstHold(ctl::HOLD_STATE_SILENT).has_value(); }, 10s)) << mesh.Logs();
  const auto hold = *w.FirstHold(ctl::HOLD_STATE_SILENT);
  const double seen_after_kill = std::chrono::duration<double>(hold.wall - t_kill).count();
  const auto& st = hold.status;
  const std::string message = st.message().to_string();
  EXPECT_EQ(st.phase(), ctl::PHASE_FAULT) << message;
  EXPECT_TRUE(Contains(message, "safe hold: no robot state for")) << message;
  EXPECT_TRUE(Contains(message, "(3 periods of 5 ms)")) << message;
  EXPECT_GE(st.step(), before->step) << "the hold names the last step the controller answered";
  // The controller's own figure: held after at least 3 periods and at most 3 periods + one
  // status period of silence (its loop wakes at the deadline).
  const double periods = st.hold_silence() / 0.005;
  EXPECT_GE(st.hold_silence(), 0.015 - 1e-9) << message;
  EXPECT_LE(st.hold_silence(), 0.020) << message;
  ASSERT_TRUE(w.WaitFor("robot-killed-rt", api::GOAL_ABORTED, 20s)) << mesh.Logs();
  const double to_abort = Seconds(t_kill);
  // Still publishing while held (once a period): statuses of the hold keep coming.
  const long held0 = w.HoldCount(ctl::HOLD_STATE_SILENT);
  ASSERT_TRUE(WaitUntil([&] { return w.HoldCount(ctl::HOLD_STATE_SILENT) >= held0 + 20; }, 10s)) << mesh.Logs();
  const auto t_rate = Clock::now();
  const long held1 = w.HoldCount(ctl::HOLD_STATE_SILENT);
  std::this_thread::sleep_for(500ms);  // a measurement window for the figure only
  const double held_rate = static_cast<double>(w.HoldCount(ctl::HOLD_STATE_SILENT) - held1) / Seconds(t_rate);
  const auto later = w.Status();
  EXPECT_EQ(later.hold(), ctl::HOLD_STATE_SILENT);
  EXPECT_EQ(later.phase(), ctl::PHASE_FAULT);
  EXPECT_EQ(later.step(), st.step()) << "nothing stepped while held";
  EXPECT_DOUBLE_EQ(later.sequence_time(), st.sequence_time()) << "the plan advanced while held";
  // The goal: ABORTED with the controller's reason, once.
  const std::string reason = ReasonOf(w.Find("robot-killed-rt", api::GOAL_ABORTED));
  EXPECT_TRUE(Contains(reason, "controller fault: safe hold: no robot state for")) << reason;
  EXPECT_EQ(w.TerminalCount("robot-killed-rt"), 1);
  EXPECT_TRUE(mesh.Running("operator_gateway")) << mesh.Logs();
  EXPECT_TRUE(mesh.Running("pivot_control")) << mesh.Logs();
  EXPECT_TRUE(Contains(mesh.LogOf("pivot_control"), "safe hold: no robot state")) << mesh.LogOf("pivot_control");
  std::printf("realtime: robot gateway SIGKILLed at sim %.3f s (step %llu): the controller held after %.1f ms = %.2f periods "
              "of silence (its status), at step %llu, seen by the test %.1f ms after the kill; %.0f held "
              "statuses/s; goal ABORTED %.3f s after the kill: '%s'\n",
              before->stamp, static_cast<unsigned long long>(before->step),
              st.hold_silence() * 1e3, periods, static_cast<unsigned long long>(st.step()), seen_after_kill * 1e3,
              held_rate, to_abort, reason.c_str());
}

// 2. E-stop mid-goal on the whole mesh: the robot gateway holds from the period the e-stop
// arrives in, the goal is ABORTED naming the e-stop's source, goals are REJECTED while it is
// engaged; its release is the explicit command to resume, the robot gateway then interpolates
// back to the commanded posture, and a new goal is accepted.
TEST(Faults, EStopHoldsWithinOnePeriodAbortsAndResumesOnlyWhenReleased) {
  Mesh mesh("estop_goal");
  mesh.StartScene(kDomain, false);
  Watcher w(kDomain);
  ASSERT_TRUE(WaitUntil([&] { return w.Ready(); }, kUp)) << mesh.Logs();
  ASSERT_NO_FATAL_FAILURE(StartShortGoal(w, mesh, "estopped"));
  ASSERT_TRUE(w.WaitSim(0.3, 30s));
  const auto t_estop = Clock::now();
  w.EStop(true, "test e-stop mid-goal");
  ASSERT_TRUE(w.WaitFor("estopped", api::GOAL_ABORTED, 10s)) << mesh.Logs();
  const double to_abort = Seconds(t_estop);
  const std::string reason = ReasonOf(w.Find("estopped", api::GOAL_ABORTED));
  EXPECT_TRUE(Contains(reason, "e-stop engaged by 'faults_test': test e-stop mid-goal")) << reason;
  EXPECT_EQ(w.TerminalCount("estopped"), 1);
  // The controller holds by itself too (pivot/safety/estop): its status says why and its plan
  // stands still while engaged.
  ASSERT_TRUE(WaitUntil([&] { return w.FirstHold(ctl::HOLD_ESTOP).has_value(); }, 10s)) << mesh.Logs();
  const auto estop_hold = *w.FirstHold(ctl::HOLD_ESTOP);
  EXPECT_TRUE(Contains(estop_hold.status.message().to_string(), "e-stop hold: engaged by 'faults_test'"))
      << estop_hold.status.message();
  // The robot reports holding; the gateway's log says in which period the e-stop arrived and
  // from which period the robot held.
  ASSERT_TRUE(WaitUntil([&] { auto s = w.LatestState(); return s && s->holding; }, 10s)) << mesh.Logs();
  std::smatch m;
  std::string log;
  ASSERT_TRUE(WaitUntil([&] {
    log = mesh.LogOf("hrp2_gateway");
    return std::regex_search(log, m, std::regex(R"(e-stop hold: received at step (\d+), holding from step (\d+))"));
  }, 10s)) << log;
  const std::uint64_t received = std::stoull(m[1]), held_from = std::stoull(m[2]);
  EXPECT_LE(held_from, received + 1) << "the hold must start within one period of the e-stop";
  // Held: over 1 s of sim time the joints stay where they were.
  ASSERT_TRUE(w.WaitSim(0.2, 30s));
  const StateSample h0 = *w.LatestState();
  ASSERT_TRUE(w.WaitSim(1.0, 30s)) << mesh.Logs();
  const StateSample h1 = *w.LatestState();
  const auto held_status = w.Status();
  EXPECT_EQ(held_status.hold(), ctl::HOLD_ESTOP) << held_status.message();
  EXPECT_DOUBLE_EQ(held_status.sequence_time(), estop_hold.status.sequence_time()) << "the plan ran on under the e-stop";
  EXPECT_GT(held_status.step(), estop_hold.status.step());
  double drift = 0.0;
  for (int i = 0; i < 30; ++i) drift = std::max(drift, std::abs(h1.q[i] - h0.q[i]));
  EXPECT_TRUE(h1.holding);
  EXPECT_LT(drift, 0.01) << "joints moved while held";
  // Goals are refused while it is engaged.
  w.Send("during-estop", 0.48, 0.0, 0.0);
  ASSERT_TRUE(w.WaitFor("during-estop", api::GOAL_REJECTED, 10s)) << mesh.Logs();
  EXPECT_TRUE(Contains(ReasonOf(w.Find("during-estop", api::GOAL_REJECTED)), "e-stop is engaged"));
  EXPECT_FALSE(w.Find("during-estop", api::GOAL_ACCEPTED));
  // Release: the explicit resume. The robot leaves the hold and interpolates.
  const std::uint64_t before_release = w.LatestState()->step;
  w.EStop(false, "");
  ASSERT_TRUE(WaitUntil([&] { auto s = w.LatestState(); return s && !s->holding; }, 10s)) << mesh.Logs();
  const std::uint64_t released_at = w.LatestState()->step;
  ASSERT_TRUE(w.WaitSim(1.5, 30s)) << mesh.Logs();
  // Released, but the controller resumes only on an explicit command (the new goal's reset).
  const auto after_release = w.Status();
  EXPECT_EQ(after_release.hold(), ctl::HOLD_ESTOP) << after_release.message();
  EXPECT_TRUE(Contains(after_release.message().to_string(), "released")) << after_release.message();
  EXPECT_DOUBLE_EQ(after_release.sequence_time(), estop_hold.status.sequence_time());
  const std::uint64_t until = w.LatestState()->step;
  int joint = -1;
  const double max_step = MaxStepChange(w.States(), before_release, until, &joint);
  EXPECT_LT(max_step, 0.01) << "joint " << joint << " jumped after the resume";
  EXPECT_TRUE(Contains(mesh.LogOf("hrp2_gateway"), "interpolated recovery")) << mesh.LogOf("hrp2_gateway");
  // A new goal is accepted and runs (then canceled: what follows is the controller's business).
  w.Send("after-estop", 0.48, 0.0, 0.0);
  ASSERT_TRUE(w.WaitAccepted("after-estop", 10s)) << mesh.Logs();
  ASSERT_TRUE(w.WaitFor("after-estop", api::GOAL_EXECUTING, 20s)) << mesh.Logs();
  ASSERT_TRUE(WaitUntil([&] { return w.Status().hold() == ctl::HOLD_NONE; }, 20s)) << w.Status().message();
  w.Cancel("after-estop");
  EXPECT_TRUE(w.WaitFor("after-estop", api::GOAL_CANCELED, 10s)) << mesh.Logs();
  EXPECT_FALSE(w.Fell());
  for (const char* p : {"hrp2_gateway", "pivot_control", "operator_gateway"}) EXPECT_TRUE(mesh.Running(p)) << p;
  std::printf("e-stop: received at step %llu, holding from step %llu; the controller held from step %llu ('%s'); "
              "goal ABORTED %.3f s (wall) after the write; drift while held %.2e rad over 1 s; released at step "
              "~%llu; max joint step over 1.5 s after the release %.2e rad (joint %d)\n",
              static_cast<unsigned long long>(received), static_cast<unsigned long long>(held_from),
              static_cast<unsigned long long>(estop_hold.status.step()), estop_hold.status.message().c_str(), to_abort,
              drift, static_cast<unsigned long long>(released_at), max_step, joint);
}

// 2b. The interpolated recovery itself, with a commander that keeps moving while the robot holds
// (hold_commander ramping both shoulders 0.5 rad over 2 s): at the release the commanded posture
// is far from the held one (a jump the CommandGuard would refuse, freezing the robot); the
// robot gateway closes the gap at --recovery-speed and then follows the commands again.
TEST(Faults, EStopResumeIsAnInterpolatedRecovery) {
  Mesh mesh("estop_recovery");
  mesh.Start({"hrp2_gateway", "--domain", kD, "--mode", "lockstep", "--no-box", "--seed", "2"});
  std::vector<std::string> target;
  {
    // Half-sitting with both shoulder pitches (rsp 16, lsp 23) 0.5 rad forward.
    const double half[30] = {0, 0, -0.4538, 0.8727, -0.4189, 0, 0, 0, -0.4538, 0.8727, -0.4189, 0, 0, 0, 0, 0,
                             0.2618, -0.1745, 0, -0.5236, 0, 0, 0.1, 0.2618, 0.1745, 0, -0.5236, 0, 0, 0.1};
    for (int i = 0; i < 30; ++i) target.push_back(std::to_string(half[i] - ((i == 16 || i == 23) ? 0.5 : 0.0)));
  }
  std::vector<std::string> cmd = {"hold_commander", "--domain", kD, "--ramp", "2", "--duration", "5", "--target"};
  cmd.insert(cmd.end(), target.begin(), target.end());
  mesh.Start(cmd);
  Watcher w(kDomain, "faults_test", Watcher::Options{false, true});
  ASSERT_TRUE(WaitUntil([&] { auto s = w.LatestState(); return s && s->stamp > 0.2; }, kUp)) << mesh.Logs();
  ASSERT_TRUE(WaitUntil([&] { return w.LatestStamp() >= 0.5; }, 30s));
  w.EStop(true, "recovery test");
  ASSERT_TRUE(WaitUntil([&] { auto s = w.LatestState(); return s && s->holding; }, 10s)) << mesh.Logs();
  ASSERT_TRUE(WaitUntil([&] { return w.LatestStamp() >= 1.5; }, 30s));
  const StateSample held = *w.LatestState();
  w.EStop(false, "");
  ASSERT_TRUE(WaitUntil([&] { auto s = w.LatestState(); return s && !s->holding; }, 10s)) << mesh.Logs();
  const StateSample resumed = *w.LatestState();
  // The gap the commander opened while the robot held. The commander answers the state of this
  // step after the robot published it, so its command can reach the watcher a little later.
  ASSERT_TRUE(WaitUntil([&] { return w.CommandOf(resumed.step).has_value(); }, 10s))
      << "no command answered step " << resumed.step << "\n" << mesh.Logs();
  const auto command = w.CommandOf(resumed.step);
  double gap = 0.0;
  for (int i = 0; i < 30; ++i) gap = std::max(gap, std::abs((*command)[i] - resumed.q[i]));
  EXPECT_GT(gap, 0.1) << "the commander should be well ahead of the held posture";
  // To the end: the ramp ended at 2 s; the recovery catches up and the arm reaches the target.
  ASSERT_TRUE(WaitUntil([&] { return w.LatestStamp() >= 4.9; }, 60s)) << mesh.Logs();
  const StateSample end = *w.LatestState();
  int joint = -1;
  const double max_step = MaxStepChange(w.States(), held.step, end.step, &joint);
  // 0.25 rad/s recovery = 1.25 mrad per period; servo lag and noise stay well inside 5 mrad.
  EXPECT_LT(max_step, 0.005) << "joint " << joint;
  EXPECT_NEAR(end.q[16], std::stod(target[16]), 0.02);
  EXPECT_NEAR(end.q[23], std::stod(target[23]), 0.02);
  const std::string log = mesh.LogOf("hrp2_gateway");
  std::smatch m;
  EXPECT_TRUE(std::regex_search(log, m, std::regex(R"(recovery done at step (\d+) after (\d+) periods)"))) << log;
  std::printf("recovery: gap at the release %.3f rad; max joint step from the hold to the end %.2e rad (joint %d); "
              "%s; rejects %llu; final shoulders %.4f %.4f (target %.4f)\n",
              gap, max_step, joint, m.size() > 2 ? m[0].str().c_str() : "recovery not done",
              static_cast<unsigned long long>(end.rejects), end.q[16], end.q[23], std::stod(target[16]));
}

// 4. Operator disconnect mid-goal: the `pivot move` process is SIGKILLed (it cannot send a
// cancel). Documented choice: the goal goes on. A fresh reader (a re-connected operator) gets
// the goal's latest state from the gateway's transient-local goal_state.
TEST(Faults, OperatorDisconnectMidGoalTheGoalGoesOn) {
  Mesh mesh("operator_disconnect");
  mesh.StartScene(kDomain, false);
  // Only status and robot views here: the operator of this goal is `pivot move`.
  Watcher w(kDomain, "faults_observer", Watcher::Options{false, true});
  ASSERT_TRUE(WaitUntil([&] { return w.Ready(false); }, kUp)) << mesh.Logs();
  auto& move = mesh.Start({"pivot", "--domain", kD, "move", "0.48", "0", "0", "--id", "orphan", "--wait", "30"},
                          "pivot_move");
  ASSERT_TRUE(WaitUntil([&] {
    const auto s = w.Status();
    return s.plan_id().to_string().rfind("orphan#", 0) == 0 && s.phase() == ctl::PHASE_MANIPULATE;
  }, 60s)) << mesh.Logs();
  move.Signal(SIGKILL, true);
  ASSERT_TRUE(move.Wait(10s).has_value());
  const double sim_at_kill = w.LatestStamp();
  ASSERT_TRUE(w.WaitSim(1.0, 30s)) << mesh.Logs();
  // The controller still runs the goal's plan (nobody canceled it).
  const auto s = w.Status();
  EXPECT_EQ(s.plan_id().to_string().rfind("orphan#", 0), 0u) << s.plan_id();
  // A re-connected operator: a new participant reading goal_state sees the goal.
  Watcher again(kDomain, "faults_reconnected", Watcher::Options{true, false});
  ASSERT_TRUE(WaitUntil([&] { return !again.StatesOf("orphan").empty(); }, 20s)) << mesh.Logs();
  const auto seen = again.StatesOf("orphan");
  const auto first = seen.front().status();
  EXPECT_TRUE(first == api::GOAL_EXECUTING || first == api::GOAL_SUCCEEDED || first == api::GOAL_ABORTED)
      << "latched state " << static_cast<int>(first);
  EXPECT_FALSE(again.Find("orphan", api::GOAL_CANCELED)) << "nobody canceled the goal";
  // It goes on: more EXECUTING updates reach the new reader (or its end does).
  ASSERT_TRUE(WaitUntil([&] { return again.StatesOf("orphan").size() >= seen.size() + 2 || again.Terminal("orphan"); },
                        30s))
      << mesh.Logs();
  EXPECT_FALSE(again.Find("orphan", api::GOAL_CANCELED));
  // The re-connected operator can end it.
  const auto latest = again.StatesOf("orphan").back();
  if (!again.Terminal("orphan")) {
    again.Cancel("orphan");
    EXPECT_TRUE(again.WaitFor("orphan", api::GOAL_CANCELED, 10s)) << mesh.Logs();
  }
  for (const char* p : {"hrp2_gateway", "pivot_control", "operator_gateway"}) EXPECT_TRUE(mesh.Running(p)) << p;
  std::printf("operator disconnect: pivot move SIGKILLed at sim %.3f s; a fresh reader got the latched state %d "
              "(steps %u/%u), then %zu more updates; latest %d\n",
              sim_at_kill, static_cast<int>(first), seen.front().steps_done(), seen.front().steps_planned(),
              again.StatesOf("orphan").size() - seen.size(), static_cast<int>(latest.status()));
}

namespace {

// Random UDP datagrams at every port Fast DDS uses on `domain` (RTPS well-known ports, RTPS spec
// 9.6.1.1: PB 7400, DG 250, PG 2, d0 0, d1 10, d2 1, d3 11), participant ids 0..15, on loopback
// and the default multicast group. Half look like RTPS (the "RTPS" magic, a version, a random
// GUID prefix, then random submessages) so they reach the submessage parser. Returns how many
// were sent.
int SprayUdp(int domain, int count, std::mt19937& rng) {
  const int base = 7400 + 250 * domain;
  std::vector<std::pair<std::string, int>> targets = {{"239.255.0.1", base}, {"239.255.0.1", base + 1},
                                                      {"127.0.0.1", base}, {"127.0.0.1", base + 1}};
  for (int p = 0; p < 16; ++p) {
    targets.push_back({"127.0.0.1", base + 10 + 2 * p});
    targets.push_back({"127.0.0.1", base + 11 + 2 * p});
  }
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return 0;
  const unsigned char ttl = 0;  // multicast stays on this host
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
  std::uniform_int_distribution<int> byte(0, 255), len(1, 1400), kind(0, 1);
  std::vector<unsigned char> buf;
  int sent = 0;
  for (int i = 0; i < count; ++i) {
    buf.resize(static_cast<std::size_t>(len(rng)));
    for (auto& b : buf) b = static_cast<unsigned char>(byte(rng));
    if (kind(rng) == 1 && buf.size() >= 20) {
      const unsigned char header[8] = {'R', 'T', 'P', 'S', 2, 3, 0x01, 0x0f};
      std::copy(header, header + 8, buf.begin());
      // Submessages with plausible ids (DATA 0x15, HEARTBEAT 0x07, ACKNACK 0x06, INFO_TS 0x09 ...).
      const unsigned char ids[] = {0x15, 0x07, 0x06, 0x09, 0x0e, 0x08, 0x16, 0x01, 0x0c};
      for (std::size_t at = 20; at + 4 <= buf.size(); at += 4 + static_cast<std::size_t>(byte(rng) % 64)) {
        buf[at] = ids[static_cast<std::size_t>(byte(rng)) % sizeof ids];
        buf[at + 1] = static_cast<unsigned char>(byte(rng) & 0x03);  // endianness and flags
      }
    }
    const auto& t = targets[static_cast<std::size_t>(i) % targets.size()];
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<uint16_t>(t.second));
    inet_pton(AF_INET, t.first.c_str(), &to.sin_addr);
    if (sendto(fd, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to) >= 0) ++sent;
  }
  close(fd);
  return sent;
}

// A key hash for raw samples that need not decode: FNV-1a of the bytes, spread over 16 bytes.
bool GarbageKeyHash(const std::uint8_t* data, std::size_t size, std::uint8_t hash[16]) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 1099511628211ULL;
  for (int i = 0; i < 16; ++i) hash[i] = static_cast<std::uint8_t>(h >> (8 * (i % 8))) ^ static_cast<std::uint8_t>(i);
  return true;
}

// Garbage MoveBoxGoal payloads: empty, shorter than the encapsulation, a wrong encapsulation,
// random bodies, a real goal cut short at every length, string lengths beyond the bound or the
// buffer.
std::vector<std::vector<std::uint8_t>> GoalGarbage(std::mt19937& rng, int random_count) {
  std::vector<std::vector<std::uint8_t>> out = {{}, {0x00}, {0x00, 0x01}, {0x00, 0x01, 0x00}, {0x00, 0x01, 0x00, 0x00}};
  api::MoveBoxGoal g;
  g.goal_id("garbage-template");
  g.target().x(0.48);
  const std::vector<std::uint8_t> real = pivot::operator_gateway::EncodeMoveBoxGoal(g);
  for (std::size_t n = 1; n < real.size(); ++n) out.emplace_back(real.begin(), real.begin() + static_cast<long>(n));
  for (std::uint32_t len : {0u, 1000u, 0xFFFFFFF0u, 0x7FFFFFFFu, 65u}) {
    auto v = real;
    for (int i = 0; i < 4; ++i) v[static_cast<std::size_t>(4 + i)] = static_cast<std::uint8_t>(len >> (8 * i));
    out.push_back(v);
  }
  std::uniform_int_distribution<int> byte(0, 255), len(0, 300);
  for (int i = 0; i < random_count; ++i) {
    std::vector<std::uint8_t> v(static_cast<std::size_t>(len(rng)));
    for (auto& b : v) b = static_cast<std::uint8_t>(byte(rng));
    if (i % 3 == 0 && v.size() >= 4) {  // a valid little-endian CDR header over a random body
      v[0] = 0x00;
      v[1] = 0x01;
      v[2] = v[3] = 0x00;
    } else if (i % 3 == 1 && !real.empty()) {  // a real goal with a few random bytes changed
      v = real;
      for (int k = 0; k < 1 + byte(rng) % 4; ++k) v[static_cast<std::size_t>(byte(rng)) % v.size()] = static_cast<std::uint8_t>(byte(rng));
    }
    out.push_back(v);
  }
  return out;
}

// EStop payloads that must not decode: a boolean byte other than 0 and 1 (fastcdr throws
// BadParamException there), an odd encapsulation byte, cut short. None of them may engage the
// e-stop, and none may kill a reader.
std::vector<std::vector<std::uint8_t>> EStopGarbage() {
  std::vector<std::vector<std::uint8_t>> out;
  for (int b = 2; b < 256; b += 7) {
    out.push_back({0x00, 0x01, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00, 'j', 'u', 'n', 'k', 0x00,
                   static_cast<std::uint8_t>(b), 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00});
  }
  out.push_back({0x00, 0x07, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00, 'j', 'u', 'n', 'k', 0x00, 0x01});
  out.push_back({0x00, 0x01, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00, 'j', 'u', 'n'});
  out.push_back({0x00, 0x01});
  return out;
}

}  // namespace

// 3. Garbage on the wire: random UDP datagrams at the domain's RTPS ports, raw DDS DATA of
// garbage bytes under the goal, cancel and e-stop types (a writer of another type on
// pivot/api/goal, which Fast DDS never matches), and malformed goal fields. Afterwards the
// operator gateway and the robot gateway still run, the robot still steps, nothing engaged the
// e-stop, and the gateway accepts and answers a valid goal.
TEST(Faults, GarbageOnTheWireDoesNotCrashOrWedgeTheGateways) {
  Mesh mesh("garbage");
  mesh.Start({"hrp2_gateway", "--domain", kD, "--mode", "lockstep", "--seed", "3", "--box-pose", "0.38", "0", "0"});
  mesh.Start({"hold_commander", "--domain", kD, "--duration", "100000"});
  mesh.Start({"operator_gateway", "--domain", kD, "--box-pose", "0.38", "0", "0"});
  Watcher w(kDomain);
  ASSERT_TRUE(WaitUntil([&] { return w.GatewayMatched() && w.LatestStamp() > 0.5; }, kUp)) << mesh.Logs();
  std::mt19937 rng(20261214);

  // (a) UDP.
  const int udp = SprayUdp(kDomain, 3000, rng);

  // (b) Raw DDS DATA under the real type names (a second participant: a type used typed in the
  // watcher cannot be raw there).
  pivot::mesh::Node garbage(pivot::mesh::Node::Options::For("faults_garbage", kDomain));
  auto raw = [&](const std::string& topic, const std::string& type, const std::string& profile) -> pivot::mesh::RawWriter& {
    pivot::mesh::RawTypeInfo info;
    info.type_name = type;
    info.keyed = true;
    info.key_hash = GarbageKeyHash;
    return garbage.CreateRawWriter(topic, info, profile);
  };
  auto& goal_raw = raw("pivot/api/goal", "pivot::api::MoveBoxGoal", pivot::operator_gateway::kGoalProfile);
  auto& cancel_raw = raw("pivot/api/cancel", "pivot::api::CancelGoal", pivot::operator_gateway::kGoalProfile);
  auto& estop_raw = raw("pivot/safety/estop", "pivot::safety::EStop", pivot::mesh::profile::kLatched);
  // A topic has one type per participant: the writer of another type needs its own.
  pivot::mesh::Node other(pivot::mesh::Node::Options::For("faults_other_type", kDomain));
  pivot::mesh::RawTypeInfo other_info;
  other_info.type_name = "pivot::faults::NotAGoal";
  other_info.keyed = true;
  other_info.key_hash = GarbageKeyHash;
  auto& other_raw = other.CreateRawWriter("pivot/api/goal", other_info, pivot::operator_gateway::kGoalProfile);
  ASSERT_TRUE(goal_raw.WaitForReaders(1, 20s));
  ASSERT_TRUE(cancel_raw.WaitForReaders(1, 20s));
  ASSERT_TRUE(estop_raw.WaitForReaders(2, 20s)) << "the operator gateway and the robot gateway read the e-stop";
  int raw_sent = 0;
  for (const auto& bytes : GoalGarbage(rng, 400)) {
    raw_sent += goal_raw.Write(pivot::mesh::RawSample{bytes});
    raw_sent += cancel_raw.Write(pivot::mesh::RawSample{bytes});
  }
  for (const auto& bytes : EStopGarbage()) raw_sent += estop_raw.Write(pivot::mesh::RawSample{bytes});
  raw_sent += other_raw.Write(pivot::mesh::RawSample{{0x00, 0x01, 0x00, 0x00, 0xde, 0xad}});
  const int other_matched = other_raw.MatchedReaders();
  EXPECT_TRUE(goal_raw.WaitForAcknowledgments(20s));
  EXPECT_TRUE(estop_raw.WaitForAcknowledgments(20s));

  // (c) Malformed goal fields through a well-formed writer: each one REJECTED with a reason.
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Bad {
    std::string id;
    double x, y, yaw, tol, yaw_tol;
  };
  const std::vector<Bad> bad = {
      {"m-nan-x", nan, 0, 0, 0, 0},          {"m-inf-y", 0.48, inf, 0, 0, 0},
      {"m-minus-inf-yaw", 0.48, 0, -inf, 0, 0}, {"m-huge-x", 1e308, 0, 0, 0, 0},
      {"m-huge-yaw", 0.48, 0, 1e300, 0, 0},  {"m-nan-tol", 0.48, 0, 0, nan, 0},
      {"m-inf-tol", 0.48, 0, 0, inf, 0},     {"m-negative-yaw-tol", 0.48, 0, 0, 0, -0.1},
      {"", 0.48, 0, 0, 0, 0},                {std::string(64, 'x'), nan, 0, 0, 0, 0},
      {"m-\x01\x7f-control", nan, 0, 0, 0, 0}, {"m-\xff\xfe-not-utf8", nan, 0, 0, 0, 0},
      {"   ", nan, 0, 0, 0, 0},
  };
  int rejected = 0;
  for (const Bad& b : bad) {
    w.Send(b.id, b.x, b.y, b.yaw, b.tol, b.yaw_tol);
    const bool answered = w.WaitFor(b.id, api::GOAL_REJECTED, 10s);
    EXPECT_TRUE(answered) << "'" << b.id << "' not rejected\n" << mesh.Logs();
    if (!answered) continue;
    ++rejected;
    EXPECT_FALSE(ReasonOf(w.Find(b.id, api::GOAL_REJECTED)).empty()) << b.id;
    EXPECT_FALSE(w.Find(b.id, api::GOAL_ACCEPTED)) << b.id;
  }

  // Everything survived: processes up, the robot steps, no e-stop engaged by garbage, and a
  // valid goal is accepted.
  for (const char* p : {"hrp2_gateway", "hold_commander", "operator_gateway"})
    EXPECT_TRUE(mesh.Running(p)) << p << " died\n" << mesh.Logs();
  ASSERT_TRUE(w.WaitSim(0.5, 30s)) << "the robot stopped stepping\n" << mesh.Logs();
  EXPECT_FALSE(w.LatestState()->holding) << "garbage engaged the e-stop";
  w.Send("after-garbage", 0.48, 0.0, 0.0);
  ASSERT_TRUE(w.WaitAccepted("after-garbage", 10s)) << mesh.Logs();
  w.Cancel("after-garbage");
  EXPECT_TRUE(w.WaitFor("after-garbage", api::GOAL_CANCELED, 10s) || w.Terminal("after-garbage")) << mesh.Logs();
  EXPECT_EQ(other_matched, 0) << "a writer of another type matched the goal reader";
  const std::string glog = mesh.LogOf("operator_gateway");
  std::string dropped = "0";
  const std::regex dropped_re(R"((\d+) samples that do not decode)");
  for (std::sregex_iterator it(glog.begin(), glog.end(), dropped_re), end; it != end; ++it) dropped = (*it)[1];
  std::printf("garbage: %d UDP datagrams, %d raw DDS samples (goal, cancel, e-stop types; the other type matched %d "
              "readers), %d/%zu malformed goals rejected; the operator gateway logged at least %s undecodable samples dropped; "
              "all processes alive, robot stepping, a valid goal accepted\n",
              udp, raw_sent, other_matched, rejected, bad.size(), dropped.c_str());
}

// 5. SIGKILL of the estimator mid-goal under `pivot launch` (restart: on-failure): the launcher
// restarts it, the new process publishes estimates again, and the goal goes on meanwhile (the
// controller does not depend on the estimator's liveness). The goal is 0.5 m ahead (several
// cycles) so the box is still held when the new estimator joins; it is canceled at the end.
// 5b. The object estimate in the loop (issue 6), with the test standing in for the estimator
// (none runs): a gross estimate (3x the plan's mass) is refused; a plausible one (3.3 kg,
// observable, residual RMS 1 sigma, grasps not observable) takes effect at exactly its newest
// sample's step + 200 (pivot_control --estimate-delay, EstimateSchedule), whatever the wall
// clock did, and the mass in use moves to it at 1 kg/s; the box pose stays on the nominal grasp.
TEST(Faults, ObjectEstimatesAreTakenAtTheirStepOnlyWhenPlausible) {
  Mesh mesh("estimate_in_loop");
  mesh.StartScene(kDomain, false);
  Watcher w(kDomain);
  ASSERT_TRUE(WaitUntil([&] { return w.Ready(); }, kUp)) << mesh.Logs();
  ASSERT_NO_FATAL_FAILURE(StartShortGoal(w, mesh, "with-estimates"));
  auto estimate = [&](double mass) {
    const ctl::ControlStatus now = w.Status();
    pivot::estimator::ObjectEstimate e;
    e.step(now.step());
    e.stamp(now.stamp());
    e.valid(true);
    e.mass(mass);
    e.mass_std(0.02);
    e.mass_observable(true);
    e.residual_rms(1.0);
    e.message("faults_test");
    w.PublishEstimate(e);
    return e;
  };
  const auto gross = estimate(9.0);
  ASSERT_TRUE(WaitUntil([&] { return w.Status().step() > gross.step() + 300; }, 30s)) << mesh.Logs();
  EXPECT_FALSE(w.FirstEstimateMassUse().has_value()) << "a 9 kg estimate of a 3 kg plan was used";
  EXPECT_DOUBLE_EQ(w.Status().box_mass_used(), 3.0);
  const auto good = estimate(3.3);
  ASSERT_TRUE(WaitUntil([&] { return w.FirstEstimateMassUse().has_value(); }, 30s))
      << "the 3.3 kg estimate was never used; " << mesh.Logs();
  const ctl::ControlStatus first = *w.FirstEstimateMassUse();
  EXPECT_EQ(first.step(), good.step() + 200);
  EXPECT_FALSE(first.estimate_grasp_used());
  ASSERT_TRUE(WaitUntil([&] { return w.Status().step() > first.step() + 100; }, 30s)) << mesh.Logs();
  const ctl::ControlStatus later = w.Status();
  EXPECT_TRUE(later.estimate_mass_used()) << later.message();
  EXPECT_NEAR(later.box_mass_used(), 3.3, 1e-9);
  EXPECT_EQ(later.phase() == ctl::PHASE_FAULT, false) << later.message();
  w.Cancel("with-estimates");
  EXPECT_TRUE(w.WaitFor("with-estimates", api::GOAL_CANCELED, 10s)) << mesh.Logs();
  EXPECT_FALSE(w.Fell());
  std::printf("estimate in the loop: 9 kg refused; 3.3 kg of step %llu used from step %llu, mass in use %.3f kg "
              "at step %llu\n",
              static_cast<unsigned long long>(good.step()), static_cast<unsigned long long>(first.step()),
              later.box_mass_used(), static_cast<unsigned long long>(later.step()));
}

TEST(Faults, EstimatorKilledUnderLaunchIsRestartedAndTheGoalSucceeds) {
  if (access((pivot::testing::BinDir() + "/pivot_estimator").c_str(), X_OK) != 0) GTEST_SKIP() << "no pivot_estimator";
  const std::string dir = pivot::testing::MakeTempDir("pivot_faults_estimator");
  const std::string spec = dir + "/faults.yaml";
  {
    std::ofstream f(spec);
    f << "name: faults_estimator\n"
         "processes:\n"
         "  - name: robot\n"
         "    command: hrp2_gateway\n"
         "    args: [--mode, lockstep, --seed, \"1\", --force-noise, \"0.5\", --box-size, \"0.2\", \"0.35\", \"1.2\",\n"
         "           --box-mass, \"3\", --box-pose, \"0.38\", \"0\", \"0\", --box-friction, \"0.5\"]\n"
         "  - name: control\n"
         "    command: pivot_control\n"
         "  - name: estimator\n"
         "    command: pivot_estimator\n"
         "    required: false\n"
         "    restart: on-failure\n"
         "    max_restarts: 3\n"
         "  - name: operator_gateway\n"
         "    command: operator_gateway\n"
         "    args: [--box-size, \"0.2\", \"0.35\", \"1.2\", --box-mass, \"3\", --box-pose, \"0.38\", \"0\", \"0\"]\n";
  }
  // The launcher's children inherit PIVOT_PROFILE: the suite's UDP-only profile (Mesh).
  const std::string udp_profile = WriteUdpOnlyProfile(dir);
  ASSERT_FALSE(udp_profile.empty()) << "deploy/profiles/pivot_default.xml has no pivot.participant <rtps>";
  pivot::testing::Subprocess launcher({"pivot", "--domain", kD, "launch", spec, "--grace", "3"},
                                      {{"PIVOT_PROFILE", udp_profile}}, dir + "/launch.log");
  // The launcher's children run in their own process groups: stop them through the launcher,
  // and SIGKILL any it leaves behind (by pid, from its log).
  struct Stop {
    pivot::testing::Subprocess& l;
    ~Stop() {
      l.Signal(SIGTERM);
      if (!l.Wait(30s)) l.Signal(SIGKILL);
      const std::string out = l.Output();
      const std::regex pid_re(R"(\(pid (\d+))");
      for (std::sregex_iterator it(out.begin(), out.end(), pid_re), end; it != end; ++it) {
        const pid_t pid = std::stoi((*it)[1]);
        if (kill(pid, 0) == 0) kill(pid, SIGKILL);
      }
    }
  } stop{launcher};
  Watcher w(kDomain);
  ASSERT_TRUE(WaitUntil([&] { return w.Ready(); }, kUp)) << launcher.Output();
  // 0.1 m ahead, the kill in the first cycle: the goal's next cycles hold the box again when the
  // new estimator joins (it publishes only while the hands squeeze the box).
  const std::string id = "estimator-killed";
  w.Send(id, 0.48, 0.0, 0.0);
  ASSERT_TRUE(w.WaitAccepted(id, 10s)) << launcher.Output();
  ASSERT_TRUE(w.WaitPhase(ctl::PHASE_MANIPULATE, 60s)) << launcher.Output();
  ASSERT_TRUE(WaitUntil([&] { return w.EstimateCount() > 0; }, 30s)) << "no estimates before the kill\n"
                                                                     << launcher.Output();
  std::smatch m;
  std::string out = launcher.Output();
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(started 'estimator' \(pid (\d+)\))"))) << out;
  const pid_t first_pid = std::stoi(m[1]);
  const auto writers_before = w.EstimateWriters();
  const long estimates_before = w.EstimateCount();
  const std::size_t states_before = w.StatesOf(id).size();
  const double sim_at_kill = w.LatestStamp();
  const auto t_kill = Clock::now();
  ASSERT_EQ(kill(first_pid, SIGKILL), 0);
  ASSERT_TRUE(WaitUntil([&] {
    out = launcher.Output();
    return std::regex_search(out, m, std::regex(R"(restarted 'estimator' \(pid (\d+), restart 1 of 3\))"));
  }, 20s)) << out;
  const double to_restart = Seconds(t_kill);
  const pid_t second_pid = std::stoi(m[1]);
  EXPECT_NE(second_pid, first_pid);
  // The new process publishes again (a writer not seen before the kill).
  ASSERT_TRUE(WaitUntil([&] {
    const std::string latest = w.LatestEstimateWriter();
    return !latest.empty() && writers_before.count(latest) == 0;
  }, 60s)) << "no estimate from the restarted estimator\n" << launcher.Output();
  const double to_estimates = Seconds(t_kill);
  const double sim_at_estimates = w.LatestStamp();
  // The goal went on meanwhile: EXECUTING updates after the kill, and no end that blames the
  // estimator.
  ASSERT_TRUE(WaitUntil([&] {
    const auto all = w.StatesOf(id);
    for (std::size_t i = states_before; i < all.size(); ++i)
      if (all[i].status() == api::GOAL_EXECUTING) return true;
    return w.Terminal(id).has_value();
  }, 30s)) << launcher.Output();
  int executing_after = 0;
  const auto all = w.StatesOf(id);
  for (std::size_t i = states_before; i < all.size(); ++i) executing_after += all[i].status() == api::GOAL_EXECUTING;
  EXPECT_GT(executing_after, 0) << "the goal did not go on after the estimator died";
  EXPECT_TRUE(launcher.running()) << launcher.Output();
  // And the goal still succeeds (the issue's must-show).
  EXPECT_TRUE(WaitUntil([&] { return w.Terminal(id).has_value(); }, 400s)) << "the goal did not end\n"
                                                                          << launcher.Output();
  const auto end = w.Terminal(id);
  ASSERT_TRUE(end.has_value());
  EXPECT_EQ(end->status(), api::GOAL_SUCCEEDED) << end->reason();
  EXPECT_FALSE(Contains(end->reason().to_string(), "estimat")) << end->reason();
  std::printf("estimator SIGKILLed (pid %d) at sim %.3f s: restarted as pid %d %.2f s (wall) later, estimates from "
              "the new process %.2f s after the kill (sim %.3f s); %ld estimates before; goal '%s': %d EXECUTING "
              "updates after the kill, %s\n",
              first_pid, sim_at_kill, second_pid, to_restart, to_estimates, sim_at_estimates, estimates_before,
              id.c_str(), executing_after,
              (std::string("ended ") + std::to_string(static_cast<int>(end->status())) + " '" +
               end->reason().to_string() + "'").c_str());
}

namespace {

// Writes lossy copies of the mesh's default profile file and of the operator API profiles into
// `dir`: the participant uses only the test transport registered by --test-drop-data (no shared
// memory, so every sample crosses the lossy UDP), and every writer sends heartbeats every 10 ms
// (Fast DDS's default 3 s would stall a reliable, in-order lockstep stream for seconds on each
// lost sample: a lossy link's profile tunes that), and the participant lease is longer (below).
// Returns {mesh profile, operator profile}.
std::pair<std::string, std::string> WriteLossyProfiles(const std::string& dir) {
  const std::regex writer(R"((<data_writer profile_name="[^"]+">))");
  const std::string times =
      "$1\n      <times><heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod></times>";
  std::string mesh = DefaultProfileOnTransport("pivot_test_lossy_udp", "");
  if (mesh.empty()) return {};
  mesh = std::regex_replace(mesh, writer, times);
  // The participant's own announcements (SPDP DATA) are dropped too: with a 3 s lease and one
  // announcement a second, three lost in a row made the others drop the participant and rematch
  // (the lockstep stalled 3.5 s, the goal aborted as "robot went silent"). 10 s, 4 a second.
  mesh = std::regex_replace(mesh, std::regex(R"(<leaseDuration><sec>3</sec></leaseDuration>)"),
                            "<leaseDuration><sec>10</sec></leaseDuration>");
  mesh = std::regex_replace(mesh, std::regex(R"(<leaseAnnouncement><sec>1</sec></leaseAnnouncement>)"),
                            "<leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>");
  std::string api = std::regex_replace(pivot::testing::ReadFile(pivot::operator_gateway::OperatorProfilePath()), writer, times);
  const std::string mesh_path = dir + "/lossy_mesh.xml", api_path = dir + "/lossy_operator_api.xml";
  std::ofstream(mesh_path) << mesh;
  std::ofstream(api_path) << api;
  return {mesh_path, api_path};
}

}  // namespace

// 6. Packet loss: the robot gateway and the operator gateway send over Fast DDS's test UDP
// transport dropping 20 % of their DATA submessages (robot state, ground truth, goal states,
// plans, commands, and discovery's DATA too); the controller and the test talk to them over UDP.
// The short goal is accepted, its first pivot cycle runs to DONE and the next cycle is planned,
// with nothing aborted; the mesh runs slower (every loss waits for a repair). The whole goal:
// PacketLossTwentyPercentShortGoalSucceeds.
namespace {
void RunLossyGoal(bool to_the_end) {
  Mesh mesh(to_the_end ? "loss_full" : "loss");
  const auto [profile, api_profile] = WriteLossyProfiles(mesh.dir());
  ASSERT_FALSE(profile.empty()) << "deploy/profiles/pivot_default.xml has no pivot.participant <rtps>";
  mesh.Start({"hrp2_gateway", "--domain", kD, "--mode", "lockstep", "--seed", "1", "--force-noise", "0.5",
              "--box-size", "0.2", "0.35", "1.2", "--box-mass", "3", "--box-pose", "0.38", "0", "0", "--box-friction",
              "0.5", "--profile", profile, "--test-drop-data", "20"});
  mesh.Start({"pivot_control", "--domain", kD});
  // Default timeouts (robot 1 s, status 2 s). Before the gateway timed robot states at their
  // arrival, pauses of its own thread under this loss read as 1-2.5 s of robot silence and
  // aborted 4 of 5 whole goals.
  mesh.Start({"operator_gateway", "--domain", kD, "--box-size", "0.2", "0.35", "1.2", "--box-pose", "0.38", "0",
              "0", "--box-mass", "3", "--profile", profile, "--test-drop-data", "20"},
             "", {{"PIVOT_OPERATOR_PROFILE", api_profile}});
  Watcher w(kDomain);
  ASSERT_TRUE(WaitUntil([&] { return w.Ready(); }, 90s)) << mesh.Logs();
  const std::string id = "lossy";
  const auto t0 = Clock::now();
  w.ResetGap();
  w.Send(id, 0.48, 0.0, 0.0);
  // Under loss the ACCEPTED is often superseded before its repair (about 1 run of 5).
  ASSERT_TRUE(w.WaitAccepted(id, 60s)) << mesh.Logs();
  const double to_accept = Seconds(t0);
  const bool accepted_first = w.StatesOf(id).front().status() == api::GOAL_ACCEPTED;
  EXPECT_FALSE(w.Find(id, api::GOAL_REJECTED));
  const double sim0 = w.LatestStamp();
  bool ok = false;
  if (to_the_end) {
    ok = WaitUntil([&] { return w.Terminal(id).has_value(); }, 170s);
  } else {
    ok = WaitUntil([&] {
      return w.Status().plan_id().to_string().rfind(id + "#2.", 0) == 0 || w.Terminal(id).has_value();
    }, 100s);
  }
  const double wall = Seconds(t0), sim = w.LatestStamp() - sim0;
  const bool accepted_seen = w.Find(id, api::GOAL_ACCEPTED).has_value();
  const auto end = w.Terminal(id);
  ASSERT_TRUE(ok) << (to_the_end ? "the goal did not end" : "the first cycle did not finish") << "\n" << mesh.Logs();
  if (end) {
    EXPECT_NE(end->status(), api::GOAL_ABORTED) << end->reason();
    EXPECT_FALSE(Contains(end->reason().to_string(), "silent")) << end->reason();
  }
  if (to_the_end) {
    ASSERT_TRUE(end);
    EXPECT_EQ(end->status(), api::GOAL_SUCCEEDED) << end->reason();
  }
  EXPECT_FALSE(w.Fell());
  for (const char* p : {"hrp2_gateway", "pivot_control", "operator_gateway"}) EXPECT_TRUE(mesh.Running(p)) << p;
  std::printf("packet loss 20%% of DATA from hrp2_gateway and operator_gateway: goal answered %.2f s after the write "
              "(first state seen %s; ACCEPTED %s); %s after %.1f s wall / %.1f s sim (RTF %.2f), longest "
              "robot-state stall %.2f s; %s\n",
              to_accept, accepted_first ? "ACCEPTED" : "a later one", accepted_seen ? "seen" : "never delivered",
              to_the_end ? "goal ended" : "first cycle done", wall, sim, wall > 0 ? sim / wall : 0.0, w.MaxStateGap(),
              end ? (std::string("ended ") + std::to_string(static_cast<int>(end->status())) + " '" +
                     end->reason().to_string() + "'").c_str()
                  : "still running");
  if (!end) w.Cancel(id);
}
}  // namespace

TEST(Faults, PacketLossTwentyPercentTheFirstCycleCompletes) { RunLossyGoal(false); }
// The issue's must-show itself: the whole goal under the loss. About 85-110 s of wall time alone
// (RTF 0.5-0.6), more beside other tests: its CTest case has its own longer timeout.
TEST(Faults, PacketLossTwentyPercentShortGoalSucceeds) { RunLossyGoal(true); }
