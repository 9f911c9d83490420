// `pivot scenario FILE.yaml --out DIR` (DESIGN §7): runs a whole scene as separate processes on
// a private domain — hrp2_gateway (Bullet, lockstep), pivot_control, pivot_estimator when
// built — records every topic to DIR/run.mcap, sends the scene's plan (a `sequence:` scene) or
// runs `pivot move` for each of its goals in turn (a `goals:` scene, with operator_gateway in
// the mesh), follows it to the end,
// stops everything, scores the recording into DIR/summary.json (ground truth is read here, by
// the scorer, never by the services) and exits 0 only if the scene's `expect:` bounds held.
#include <fcntl.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <thread>

#include <pivot_idl/control.h>
#include <pivot_idl/controlPubSubTypes.h>
#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "commands.h"
#include "pivot/bag/recorder.h"
#include "pivot/launch/launcher.h"
#include "pivot/mesh/domain.h"
#include "pivot/mesh/profiles.h"
#include "pivot/plot/plot.h"
#include "pivot/scenario/expectations.h"
#include "pivot/scenario/plan_message.h"
#include "pivot/scenario/scenario.h"
#include "pivot/scenario/summary.h"

namespace pivot::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
namespace ctl = pivot::control;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Sim time at which a scene's plan starts: late enough that the processes have met and the
// plan has arrived (about 1 s of wall time at RTF 2), fixed so that a lockstep scene repeats
// exactly. Until then the robot stands.
constexpr double kPlanStartTime = 5.0;
// A goal scene's goals go out this much sim time before a whole second: operator_gateway makes
// a goal's first plan from the status at the next grid point strictly after the latest status
// it has when the goal arrives (0.5 s, ExecutiveOptions::plan_start_grid_s), so the first goal
// is planned from the robot as it stands at kPlanStartTime, as a sequence scene's plan starts.
// Off the grid on purpose: a goal sent exactly at a grid point is planned there or 0.5 s later,
// depending on whether the gateway has handled that point's status yet. 0.4 s: the goal may
// reach the gateway up to 0.4 s of sim time (over 100 ms of wall time at the scenes' RTF of
// 2-3) after it was sent and still be planned at the same grid point.
constexpr double kGoalLead = 0.4;

// Where a scene's processes live: its private domain, the robot name (`pivot --robot NAME
// scenario ...`: several scenes may share a domain, one robot each) and the profile given to
// `pivot`.
struct MeshPlace {
  int domain = 0;
  std::string robot;
  std::string profile;
};

void AddMeshArgs(const MeshPlace& mesh, std::vector<std::string>* args) {
  args->insert(args->end(), {"--domain", std::to_string(mesh.domain)});
  if (!mesh.robot.empty()) args->insert(args->end(), {"--robot", mesh.robot});
  if (!mesh.profile.empty()) args->insert(args->end(), {"--profile", mesh.profile});
}

pivot::launch::LaunchSpec ProcessesFor(const pivot::scenario::ScenarioSpec& spec, const MeshPlace& mesh,
                                       const std::string& bin_dir, std::uint64_t seed) {
  pivot::launch::LaunchSpec launch;
  launch.name = "scenario " + spec.name;
  auto common = [&](pivot::launch::ProcessSpec* p) { AddMeshArgs(mesh, &p->args); };
  pivot::launch::ProcessSpec gw;
  gw.name = "hrp2_gateway";
  gw.command = "hrp2_gateway";
  const auto& b = spec.box;
  gw.args = {"--mode", pivot::scenario::ModeName(spec.mode), "--duration", Num(spec.time_limit_s),
             "--seed", std::to_string(seed), "--force-noise", Num(spec.force_std),
             "--box-size", Num(b.size[0]), Num(b.size[1]), Num(b.size[2]),
             "--box-mass", Num(b.mass),
             "--box-pose", Num(b.pose[0]), Num(b.pose[1]), Num(b.pose[2]),
             "--box-com", Num(b.com_offset[0]), Num(b.com_offset[1]), Num(b.com_offset[2]),
             "--box-friction", Num(b.friction)};
  common(&gw);
  launch.processes.push_back(gw);
  pivot::launch::ProcessSpec control;
  control.name = "pivot_control";
  control.command = "pivot_control";
  control.args = {"--impedance-mass", Num(spec.impedance.mass), "--impedance-damping",
                  Num(spec.impedance.damping)};
  common(&control);
  launch.processes.push_back(control);
  if (fs::exists(fs::path(bin_dir) / "pivot_estimator")) {
    pivot::launch::ProcessSpec est;
    est.name = "pivot_estimator";
    est.command = "pivot_estimator";
    est.required = false;
    common(&est);
    launch.processes.push_back(est);
  }
  return launch;
}

// A TCP port free on loopback now (the kernel's pick for port 0), for the console; 0 on failure.
int FreeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  close(fd);
  return port;
}

// The operator gateway with the scene's box; required by a `goals:` scene, optional with the
// console. Added once.
void AddOperatorGateway(const pivot::scenario::ScenarioSpec& spec, const MeshPlace& mesh, bool required,
                        pivot::launch::LaunchSpec* launch) {
  for (auto& p : launch->processes) {
    if (p.name == "operator_gateway") {
      p.required = p.required || required;
      return;
    }
  }
  const auto& b = spec.box;
  pivot::launch::ProcessSpec gw;
  gw.name = gw.command = "operator_gateway";
  gw.args = {"--box-size", Num(b.size[0]), Num(b.size[1]), Num(b.size[2]), "--box-mass", Num(b.mass),
             "--box-pose", Num(b.pose[0]), Num(b.pose[1]), Num(b.pose[2]),
             "--grasp-height", Num(spec.grasp.height), "--grasp-force", Num(spec.grasp.force)};
  AddMeshArgs(mesh, &gw.args);
  gw.required = required;
  launch->processes.push_back(gw);
}

// --console: the operator console (live view in a browser or Foxglove) and the operator
// gateway its goal fields talk to, when they are built. Neither is required by the scene.
void AddConsole(const pivot::scenario::ScenarioSpec& spec, const MeshPlace& mesh, const std::string& bin_dir,
                int port, pivot::launch::LaunchSpec* launch) {
  if (fs::exists(fs::path(bin_dir) / "operator_gateway"))
    AddOperatorGateway(spec, mesh, /*required=*/false, launch);
  if (fs::exists(fs::path(bin_dir) / "operator_console")) {
    pivot::launch::ProcessSpec console;
    console.name = console.command = "operator_console";
    console.args = {"--port", std::to_string(port)};
    AddMeshArgs(mesh, &console.args);
    console.required = false;
    launch->processes.push_back(console);
  }
}

// What the run loop follows, filled by DDS callbacks.
struct Progress {
  std::mutex mutex;
  bool have_status = false;
  ctl::ControlStatus status;
  bool have_result = false;
  ctl::PlanResult result;
  bool fell = false;
  double truth_stamp = 0.0;
  // The last plan the controller finished, and the stamp of the status where it turned DONE: a
  // lockstep run reaches it at the same step every time, unlike the wall-clock moment the runner
  // sees the goal end.
  std::string done_plan;
  double done_stamp = -1.0;
};

// The recorder has readers for the controller's topics and data already flows through them, and
// its plan-result reader has matched the controller's writer, so the plan result (a volatile
// event) written in answer to the plan is recorded too (a clean-clone CI run of bad-plan-vertex
// sent its plan 0.5 s into the scene and recorded no plan result: summary plan.accepted null).
bool RecorderReady(pivot::bag::Recorder& recorder) {
  const auto topics = recorder.RecordedTopics();
  for (const char* t : {"pivot/robot/state", "pivot/sim/ground_truth", "pivot/control/status",
                        "pivot/control/plan_result"}) {
    if (std::find(topics.begin(), topics.end(), t) == topics.end()) return false;
  }
  return recorder.MatchedWriters("pivot/control/plan_result") > 0 && recorder.counters().received.load() >= 20;
}

// A child process of this tool: one `pivot move` of a goal scene, sharing this terminal (its
// progress bar is the scene's progress while it runs), or one seed's `pivot scenario` of a
// parallel seed sweep, its output in a file.
struct ChildProcess {
  pid_t pid = -1;
  int exit_code = -1;

  // `output` empty: the child writes to this terminal; else stdout and stderr go to that file.
  bool Start(const std::vector<std::string>& argv, const std::string& output = "") {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (!output.empty()) {
      posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    }
    const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    return rc == 0;
  }
  // True once it has exited (exit_code set: its status, or 128 + signal).
  bool Done() {
    if (pid <= 0) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) != pid) return false;
    exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    pid = -1;
    return true;
  }
  // Ctrl-C semantics: `pivot move` cancels its goal on SIGINT and exits, `pivot scenario` stops
  // its mesh and writes what it has; SIGKILL after `grace`.
  void Interrupt(std::chrono::milliseconds grace = std::chrono::seconds(5)) {
    if (pid <= 0) return;
    kill(pid, SIGINT);
    const auto deadline = std::chrono::steady_clock::now() + grace;
    while (!Done() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
      pid = -1;
    }
  }
};

bool StatusFlowing(Progress& progress) {
  std::lock_guard<std::mutex> lock(progress.mutex);
  return progress.have_status;
}

// `summary_out`, when given, receives the run's summary (null if it could not be scored).
// A scene's private domain: the flag or PIVOT_DOMAIN when given (tests), else one from the pid.
int SceneDomain(const CliContext& context) {
  const bool explicit_domain = context.common.domain.has_value() || std::getenv("PIVOT_DOMAIN");
  return explicit_domain ? pivot::mesh::ResolveDomain(context.common.domain) : 100 + static_cast<int>(getpid() % 100);
}

int RunScenario(CliContext& context, const std::string& file, const std::string& out_dir,
                bool plots, bool console, std::uint64_t seed, nlohmann::json* summary_out = nullptr) {
  pivot::scenario::ScenarioSpec spec;
  try {
    spec = pivot::scenario::LoadScenario(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
    return 2;
  }
  const int domain = SceneDomain(context);
  MeshPlace mesh;
  mesh.domain = domain;
  mesh.profile = context.common.profile;
  try {
    mesh.robot = pivot::mesh::ResolveRobot(context.common.robot);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const std::string mcap = (fs::path(out_dir) / "run.mcap").string();
  const std::string log_path = (fs::path(out_dir) / "processes.log").string();
  std::printf("scenario %s: domain %d%s, recording %s, process logs %s\n", spec.name.c_str(), domain,
              mesh.robot.empty() ? "" : (", robot " + mesh.robot).c_str(), mcap.c_str(), log_path.c_str());
  std::fflush(stdout);

  pivot::mesh::Node::Options node_options;
  node_options.name = "pivot-scenario";
  node_options.domain = domain;
  node_options.robot = mesh.robot;
  node_options.profile_path = pivot::mesh::ResolveProfilePath(context.common.profile);
  // Before the nodes: their DDS threads call back into these until the nodes are destroyed.
  Progress progress;
  pivot::mesh::TopicWatcher watcher;
  pivot::mesh::Node node(node_options);
  auto record_options = node_options;
  record_options.name += "-record";
  record_options.on_discovery = [&watcher](const pivot::mesh::DiscoveredEndpoint& e) {
    watcher.OnDiscovery(e);
  };
  pivot::mesh::Node record_node(record_options);
  pivot::bag::RecorderOptions ro;
  ro.output = mcap;
  ro.domain = domain;
  pivot::bag::Recorder recorder(record_node, watcher, ro);

  node.CreateReader<ctl::ControlStatusPubSubType>(
      "pivot/control/status", pivot::mesh::profile::kStream,
      [&](const ctl::ControlStatus& s, const pivot::mesh::SampleMeta&) {
        std::lock_guard<std::mutex> lock(progress.mutex);
        // A plan ends where the phase turns DONE (a plan being swapped in shows DONE from the
        // start, after the previous one's DONE: not an end).
        if (s.phase() == ctl::PHASE_DONE && progress.have_status && progress.status.phase() != ctl::PHASE_DONE) {
          progress.done_plan = s.plan_id();
          progress.done_stamp = s.stamp();
        }
        progress.status = s;
        progress.have_status = true;
      });
  node.CreateReader<ctl::PlanResultPubSubType>(
      "pivot/control/plan_result", pivot::mesh::profile::kEvent,
      [&](const ctl::PlanResult& r, const pivot::mesh::SampleMeta&) {
        std::lock_guard<std::mutex> lock(progress.mutex);
        progress.result = r;
        progress.have_result = true;
      });
  node.CreateReader<pivot::robot::GroundTruthPubSubType>(
      "pivot/sim/ground_truth", pivot::mesh::profile::kStream,
      [&](const pivot::robot::GroundTruth& t, const pivot::mesh::SampleMeta&) {
        std::lock_guard<std::mutex> lock(progress.mutex);
        progress.fell = progress.fell || t.fell();
        progress.truth_stamp = t.stamp();
      });
  auto& plan_writer =
      node.CreateWriter<ctl::PivotPlanPubSubType>("pivot/control/plan", pivot::mesh::profile::kLatched);

  pivot::launch::LauncherOptions lo;
  lo.bin_dir = pivot::launch::ExecutableDir();
  FILE* log = std::fopen(log_path.c_str(), "w");
  lo.out = log ? log : stderr;
  auto launch = ProcessesFor(spec, mesh, lo.bin_dir, seed);
  if (spec.has_goals) {
    if (!fs::exists(fs::path(lo.bin_dir) / "operator_gateway") || !fs::exists(fs::path(lo.bin_dir) / "pivot")) {
      std::fprintf(stderr, "%s: a `goals:` scene needs operator_gateway and pivot in %s\n", file.c_str(),
                   lo.bin_dir.c_str());
      return 2;
    }
    AddOperatorGateway(spec, mesh, /*required=*/true, &launch);
  }
  if (console) {
    const int port = FreeLoopbackPort();
    if (port == 0 || !fs::exists(fs::path(lo.bin_dir) / "operator_console")) {
      std::printf("operator console: not available (%s)\n",
                  port == 0 ? "no free loopback port" : "operator_console is not built");
    } else {
      AddConsole(spec, mesh, lo.bin_dir, port, &launch);
      std::printf("operator console: http://127.0.0.1:%d/  (Foxglove: open connection ws://127.0.0.1:%d/)\n",
                  port, port);
    }
    std::fflush(stdout);
  }
  pivot::mesh::StopToken launch_stop;
  pivot::launch::LaunchSummary launch_summary;
  const auto wall0 = Clock::now();
  std::atomic<bool> launch_ended{false};
  std::thread launcher([&] {
    launch_summary = pivot::launch::RunLaunch(launch, lo, launch_stop);
    launch_ended.store(true);
  });

  // The plan goes out once the controller's plan reader is there (latched: a late match still
  // gets it) and the recorder has the controller's topics.
  const std::string plan_id = spec.name + "-plan";
  // Goal scenes: goal i goes out with `pivot move` once goal i-1 has ended, or at its
  // preempt_at while goal i-1 still runs (that one's `pivot move` then sees it CANCELED).
  constexpr int kRunning = -1000;
  std::vector<std::string> goal_ids;
  std::vector<int> goal_exits(spec.goals.size(), kRunning);
  ChildProcess move, preempted;  // the current goal's `pivot move`; a preempted one still ending
  size_t preempted_goal = 0;
  bool goals_ended = false;
  auto move_argv = [&](size_t i) {
    const auto& g = spec.goals[i];
    std::vector<std::string> argv = {(fs::path(lo.bin_dir) / "pivot").string()};
    AddMeshArgs(mesh, &argv);
    argv.insert(argv.end(), {"move", Num(g.target[0]), Num(g.target[1]), Num(g.target[2]), "--tolerance",
                             Num(g.position_tolerance), "--yaw-tolerance", Num(g.yaw_tolerance), "--id",
                             goal_ids[i], "--answer-timeout", "60"});
    // On the sim clock, so that a lockstep goal scene repeats: the first goal kGoalLead before
    // a sequence scene's plan would start; a next one kGoalLead before the whole 2 s at least
    // 4 s after the previous goal's last plan finished (when that goal succeeded: its last
    // plan's DONE is a fixed step of the run), else at least 1 s after the runner saw the
    // previous goal end (a rejected or aborted goal has no such anchor; that send time follows
    // the wall clock).
    double at = kPlanStartTime - kGoalLead;
    if (g.preempt_at > 0.0) {
      at = g.preempt_at;
    } else if (i > 0) {
      std::lock_guard<std::mutex> lock(progress.mutex);
      const std::string& previous = goal_ids[i - 1];
      const bool anchored = goal_exits[i - 1] == 0 && progress.done_stamp >= 0.0 &&
                            progress.done_plan.compare(0, previous.size(), previous) == 0;
      at = (anchored ? 2.0 * std::ceil((progress.done_stamp + 4.0) / 2.0)
                     : 2.0 * std::ceil((progress.truth_stamp + 1.0) / 2.0)) -
           kGoalLead;
      spdlog::debug("goal {}: previous exit {}, last plan done '{}' at {} s, anchored {}", i + 1, goal_exits[i - 1],
                    progress.done_plan, progress.done_stamp, anchored);
    }
    argv.insert(argv.end(), {"--at", Num(at)});
    return argv;
  };
  bool sent = false, ended = false;
  std::string end_reason;
  double end_at = -1.0;  // sim time at which to stop (a little after the end, to see the hold)
  auto last_print = Clock::now();
  const bool tty = isatty(STDOUT_FILENO);
  while (!ended) {
    recorder.Poll();
    if (context.stop().WaitFor(std::chrono::milliseconds(50))) {
      end_reason = "interrupted";
      break;
    }
    const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
    if (spec.has_goals && sent && end_reason.empty() && !goals_ended) {
      if (preempted.pid > 0 && preempted.Done()) goal_exits[preempted_goal] = preempted.exit_code;
      const size_t cur = goal_ids.size() - 1;
      if (goal_exits[cur] == kRunning && move.Done()) goal_exits[cur] = move.exit_code;
      const size_t next = goal_ids.size();
      if (next < spec.goals.size()) {
        double t_now;
        {
          std::lock_guard<std::mutex> lock(progress.mutex);
          t_now = progress.truth_stamp;
        }
        // A preempting goal goes out a second of sim time early with --at, so that it is
        // written on the controller's clock exactly (lockstep scenes repeat).
        const double preempt_at = spec.goals[next].preempt_at;
        const bool preempt = preempt_at > 0.0 && goal_exits[cur] == kRunning && t_now >= preempt_at - 1.0;
        if (preempt) {
          preempted = move;
          preempted_goal = cur;
          move = ChildProcess{};
        }
        if (preempt || goal_exits[cur] != kRunning) {
          goal_ids.push_back(spec.name + "-goal-" + std::to_string(next + 1));
          const auto argv = move_argv(next);
          std::printf("goal %zu of %zu: pivot move %s %s %s at sim time %s s%s\n", next + 1, spec.goals.size(),
                      Num(spec.goals[next].target[0]).c_str(), Num(spec.goals[next].target[1]).c_str(),
                      Num(spec.goals[next].target[2]).c_str(), argv.back().c_str(),
                      preempt ? (" (preempting goal " + std::to_string(cur + 1) + ")").c_str() : "");
          std::fflush(stdout);
          if (!move.Start(argv)) {
            end_reason = "cannot start pivot move";
            break;
          }
        }
      } else if (preempted.pid <= 0 && goal_exits[cur] != kRunning) {
        goals_ended = true;
        int ok_count = 0;
        for (int c : goal_exits) ok_count += c == 0;
        end_reason = "goals done: " + std::to_string(ok_count) + " of " + std::to_string(goal_exits.size()) +
                     " succeeded";
      }
    }
    if (spec.has_goals && !sent && RecorderReady(recorder) && StatusFlowing(progress)) {
      goal_ids.push_back(spec.name + "-goal-1");
      std::printf("goal 1 of %zu: pivot move %s %s %s\n", spec.goals.size(), Num(spec.goals[0].target[0]).c_str(),
                  Num(spec.goals[0].target[1]).c_str(), Num(spec.goals[0].target[2]).c_str());
      std::fflush(stdout);
      if (!move.Start(move_argv(0))) {
        end_reason = "cannot start pivot move";
        break;
      }
      sent = true;
    }
    if (!spec.has_goals && !sent && plan_writer.MatchedReaders() > 0 && RecorderReady(recorder) &&
        StatusFlowing(progress)) {
      // Items go through unchanged (an unknown vertex or a NaN angle included): refusing a
      // bad plan is the controller's job, and a scene may test it.
      ctl::PivotPlan plan;
      std::string why;
      if (!pivot::scenario::ToPivotPlan(spec, plan_id, &plan, &why)) {
        end_reason = "cannot make a plan message: " + why;
        break;
      }
      plan.start_time(kPlanStartTime);
      plan_writer.Write(plan);
      sent = true;
    }
    if (!sent && wall > 60.0) {
      end_reason = "the processes did not come up within 60 s (see " + log_path + ")";
      break;
    }
    bool have_status, have_result, fell, accepted = false;
    ctl::ControlStatus st;
    std::string reason;
    double t_sim;
    {
      std::lock_guard<std::mutex> lock(progress.mutex);
      have_status = progress.have_status;
      st = progress.status;
      have_result = progress.have_result;
      if (have_result) {
        accepted = progress.result.accepted();
        reason = progress.result.reason().to_string();
      }
      fell = progress.fell;
      t_sim = progress.truth_stamp;
    }
    if (end_at < 0.0 && spec.has_goals) {
      // Faults and aborts end a goal, not the scene: the gateway reports them on goal_state.
      if (!end_reason.empty() && goals_ended) {
        end_at = t_sim + 0.5;
      } else if (fell) {
        end_reason = "the robot fell";
        end_at = t_sim + 0.5;
      }
    } else if (end_at < 0.0) {
      if (have_result && !accepted) {
        end_reason = "plan refused: " + reason;
        end_at = t_sim + 1.0;
      } else if (have_status && st.phase() == ctl::PHASE_DONE) {
        end_reason = "sequence done";
        end_at = t_sim + 0.5;
      } else if (have_status && st.phase() == ctl::PHASE_FAULT) {
        end_reason = "controller fault: " + st.message().to_string();
        end_at = t_sim + 1.0;
      } else if (fell) {
        end_reason = "the robot fell";
        end_at = t_sim + 0.5;
      }
    }
    if (end_at >= 0.0 && t_sim >= end_at) ended = true;
    if (t_sim >= spec.time_limit_s - 0.01) {
      if (end_reason.empty()) end_reason = "time limit";
      ended = true;
    }
    if (launch_ended.load() && !ended) {
      end_reason = "the launch ended: " + launch_summary.reason + " (see " + log_path + ")";
      ended = true;
    }
    // While `pivot move` runs, its progress bar is the scene's.
    const bool move_running = spec.has_goals && move.pid > 0;
    if (!move_running && (Clock::now() - last_print > std::chrono::seconds(1) || ended)) {
      last_print = Clock::now();
      const char* phase_names[] = {"idle", "approach", "grasp", "manipulate", "step", "release", "done", "fault"};
      std::printf("%s t %6.2f s  %-10s  primitive %2d/%-2d  Fr %5.1f N  Fl %5.1f N  steps %d  rtf %.2f%s",
                  tty ? "\r" : "", t_sim, have_status ? phase_names[st.phase()] : "-",
                  have_status ? st.segment_index() + 1 : 0, have_status ? st.segment_count() : 0,
                  st.normal_force_right(), st.normal_force_left(), have_status ? st.steps_done() : 0,
                  wall > 0 ? t_sim / wall : 0.0, tty ? "" : "\n");
      std::fflush(stdout);
    }
  }
  move.Interrupt();  // a goal still running at the time limit or on Ctrl-C is cancelled
  preempted.Interrupt();
  const double wall_time = std::chrono::duration<double>(Clock::now() - wall0).count();
  if (tty) std::printf("\n");
  std::printf("scene ended: %s\n", end_reason.c_str());
  launch_stop.RequestStop();
  launcher.join();
  // Trailing samples (the gateway waits for their acknowledgment before it exits).
  const auto drain_until = Clock::now() + std::chrono::milliseconds(500);
  while (Clock::now() < drain_until) {
    recorder.Poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  recorder.Stop();
  if (log) std::fclose(log);
  const auto& rc = recorder.counters();
  std::printf("recorded %lu messages (dropped %lu, lost %lu) in %s\n", rc.written.load(),
              rc.dropped.load(), rc.lost.load(), mcap.c_str());

  nlohmann::json summary;
  std::vector<pivot::scenario::ExpectationResult> results;
  try {
    pivot::scenario::RunInfo run;
    run.wall_time_s = wall_time;
    run.out_dir = out_dir;
    run.goal_ids = goal_ids;
    summary = pivot::scenario::ComputeSummary(spec, recorder.Files().empty() ? mcap : recorder.Files().front(), run);
    summary["end_reason"] = end_reason;
    summary["domain"] = domain;
    summary["robot"] = mesh.robot;
    summary["recording"] = {{"written", rc.written.load()}, {"dropped", rc.dropped.load()},
                            {"lost", rc.lost.load()}};
    results = pivot::scenario::CheckExpectations(spec, summary);
    pivot::scenario::FinishSummary(&summary, results);
    pivot::scenario::WriteSummary(summary, (fs::path(out_dir) / "summary.json").string());
    if (summary_out != nullptr) *summary_out = summary;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scoring %s failed: %s\n", mcap.c_str(), e.what());
    return 2;
  }
  if (plots) {
    try {
      const auto plotted = pivot::plot::PlotRun(mcap, (fs::path(out_dir) / "plots").string());
      (void)plotted;
      std::printf("figures in %s\n", (fs::path(out_dir) / "plots").c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "plots: %s\n", e.what());
    }
  }
  std::printf("%s", pivot::scenario::SummaryReport(summary).c_str());
  std::printf("summary: %s\n", (fs::path(out_dir) / "summary.json").c_str());
  const bool ok = summary.value("ok", false);
  return ok ? 0 : 1;
}

// "A" or "A-B" (A <= B, at most 1000 seeds) -> [first, last]; false with a reason otherwise.
bool ParseSeedRange(const std::string& text, std::uint64_t* first, std::uint64_t* last, std::string* why) {
  const std::regex re(R"(^\s*(\d{1,9})\s*(?:-\s*(\d{1,9})\s*)?$)");
  std::smatch m;
  if (!std::regex_match(text, m, re)) {
    *why = "--seeds wants FIRST-LAST or one seed, e.g. 1-10 (got '" + text + "')";
    return false;
  }
  *first = std::stoull(m[1].str());
  *last = m[2].matched ? std::stoull(m[2].str()) : *first;
  if (*last < *first) {
    *why = "--seeds: the last seed is below the first ('" + text + "')";
    return false;
  }
  if (*last - *first >= 1000) {
    *why = "--seeds: at most 1000 seeds at a time ('" + text + "')";
    return false;
  }
  return true;
}

// What the seed table shows of one run (`summary` null when the run wrote none).
nlohmann::json SeedRow(std::uint64_t seed, int exit_code, const std::string& dir, const nlohmann::json& summary) {
  nlohmann::json row = {{"seed", seed}, {"exit_code", exit_code}, {"out", dir}};
  if (!summary.is_object()) return row;
  using Ptr = nlohmann::json::json_pointer;
  row["ok"] = summary.value("ok", false);
  row["fell"] = summary.value("fell", false);
  row["max_ps_error_m"] = summary.value(Ptr("/balance/max_ps_error_m"), nlohmann::json());
  row["goals"] = nlohmann::json::array();
  for (const auto& g : summary.value("goals", nlohmann::json::array())) {
    row["goals"].push_back({{"status", g.value("status", "")},
                            {"error_m", g.value("error_m", nlohmann::json())},
                            {"error_yaw_rad", g.value("error_yaw_rad", nlohmann::json())}});
  }
  return row;
}

// `jobs` seeds at a time, each a child `pivot scenario --seed N` on its own domain (base + slot)
// with its output in OUT/seed-N/scenario.log. The scenes run in lockstep, so a seed's result
// does not depend on how many run beside it; on 2 cores two at a time give ~1.4x the runs per
// hour. Returns the rows in seed order (fewer when stopped).
std::vector<nlohmann::json> RunSeedsInParallel(CliContext& context, const std::string& file,
                                               const std::string& out_dir, bool plots, std::uint64_t first,
                                               std::uint64_t last, int jobs) {
  const int base = SceneDomain(context);
  const std::string exe = (fs::path(pivot::launch::ExecutableDir()) / "pivot").string();
  std::error_code ec;
  struct Slot {
    ChildProcess child;
    std::uint64_t seed = 0;
    std::string dir;
    bool busy = false;
  };
  std::vector<Slot> slots(static_cast<std::size_t>(jobs));
  std::map<std::uint64_t, nlohmann::json> rows;
  const std::uint64_t count = last - first + 1;
  std::uint64_t next = first;
  auto busy = [&] { return std::any_of(slots.begin(), slots.end(), [](const Slot& s) { return s.busy; }); };
  // A run that ended, interrupted or not: its row from what it wrote.
  auto finish = [&](Slot& s) {
    s.busy = false;
    std::ifstream in(fs::path(s.dir) / "summary.json");
    const nlohmann::json summary = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
    rows[s.seed] = SeedRow(s.seed, s.child.exit_code, s.dir, summary.is_discarded() ? nlohmann::json() : summary);
    std::string goals;
    for (const auto& g : rows[s.seed].value("goals", nlohmann::json::array()))
      goals += " " + g["status"].get<std::string>();
    std::printf("seed %llu: exit %d%s (%zu of %llu done)\n", static_cast<unsigned long long>(s.seed),
                s.child.exit_code, goals.c_str(), rows.size(), static_cast<unsigned long long>(count));
    std::fflush(stdout);
  };
  while (next <= last || busy()) {
    if (context.stop().stop_requested()) {
      // The children had the terminal's SIGINT too; each stops its mesh and scores what it has.
      for (Slot& s : slots) {
        if (!s.busy) continue;
        s.child.Interrupt(std::chrono::seconds(60));
        finish(s);
      }
      break;
    }
    for (std::size_t k = 0; k < slots.size(); ++k) {
      Slot& s = slots[k];
      if (s.busy || next > last) continue;
      s.seed = next++;
      s.dir = (fs::path(out_dir) / ("seed-" + std::to_string(s.seed))).string();
      fs::create_directories(s.dir, ec);
      MeshPlace mesh;  // the robot name, if any, the child resolves as this process would
      mesh.domain = base + static_cast<int>(k);
      mesh.robot = context.common.robot;
      mesh.profile = context.common.profile;
      std::vector<std::string> argv = {exe, "--log-level", context.common.log_level};
      AddMeshArgs(mesh, &argv);
      argv.insert(argv.end(), {"scenario", file, "--out", s.dir, "--seed", std::to_string(s.seed)});
      if (!plots) argv.push_back("--no-plots");
      const std::string log = (fs::path(s.dir) / "scenario.log").string();
      s.busy = s.child.Start(argv, log);
      if (!s.busy) {
        std::fprintf(stderr, "seed %llu: cannot start %s\n", static_cast<unsigned long long>(s.seed), exe.c_str());
        rows[s.seed] = SeedRow(s.seed, 2, s.dir, nullptr);
        continue;
      }
      std::printf("seed %llu: started on domain %d, output %s\n", static_cast<unsigned long long>(s.seed),
                  mesh.domain, log.c_str());
      std::fflush(stdout);
    }
    for (Slot& s : slots)
      if (s.busy && s.child.Done()) finish(s);
    context.stop().WaitFor(std::chrono::milliseconds(200));
  }
  std::vector<nlohmann::json> ordered;
  for (auto& [seed, row] : rows) ordered.push_back(std::move(row));
  return ordered;
}

// One scene over a range of the simulator's noise seeds: run N in OUT/seed-N, then a table of
// what each run did and OUT/seeds.json. A scene runs on seed 1 everywhere else; this shows how
// robust that result is. Exit 0 when every run met the scene's expect: bounds, 1 when one did
// not, 2 when one could not be run or scored.
int RunSeeds(CliContext& context, const std::string& file, const std::string& out_dir, bool plots,
             std::uint64_t first, std::uint64_t last, int jobs) {
  nlohmann::json rows = nlohmann::json::array();
  const std::uint64_t count = last - first + 1;
  if (jobs > 1) {
    for (auto& row : RunSeedsInParallel(context, file, out_dir, plots, first, last, jobs)) rows.push_back(std::move(row));
  } else {
    for (std::uint64_t seed = first; seed <= last && !context.stop().stop_requested(); ++seed) {
      const std::string dir = (fs::path(out_dir) / ("seed-" + std::to_string(seed))).string();
      std::printf("=== seed %llu (%llu of %llu) ===\n", static_cast<unsigned long long>(seed),
                  static_cast<unsigned long long>(seed - first + 1), static_cast<unsigned long long>(count));
      std::fflush(stdout);
      nlohmann::json summary;
      const int rc = RunScenario(context, file, dir, plots, false, seed, &summary);
      rows.push_back(SeedRow(seed, rc, dir, summary));
    }
  }
  int passed = 0;
  bool unscored = false;
  for (const auto& row : rows) {
    const int rc = row["exit_code"].get<int>();
    if (rc == 0) ++passed;
    if (rc == 2 || !row.contains("ok")) unscored = true;
  }
  auto num = [](const nlohmann::json& v) {
    if (!v.is_number()) return std::string("-");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", v.get<double>());
    return std::string(buf);
  };
  std::printf("\n%-6s %-5s %-6s %-9s %s\n", "SEED", "EXIT", "FELL", "MAX_PS_M", "GOALS (status error_m error_yaw_rad)");
  for (const auto& r : rows) {
    std::string goals;
    for (const auto& g : r.value("goals", nlohmann::json::array())) {
      goals += g["status"].get<std::string>() + " " + num(g["error_m"]) + " " +
               num(g["error_yaw_rad"]) + "  ";
    }
    std::printf("%-6llu %-5d %-6s %-9s %s\n", static_cast<unsigned long long>(r["seed"].get<std::uint64_t>()),
                r["exit_code"].get<int>(), r.value("fell", false) ? "yes" : "no",
                num(r.value("max_ps_error_m", nlohmann::json())).c_str(),
                goals.c_str());
  }
  std::printf("%d of %zu runs met the scene's expect: bounds%s\n", passed, rows.size(),
              rows.size() < count ? " (stopped early)" : "");
  const nlohmann::json all = {{"scenario", file}, {"first_seed", first}, {"last_seed", last},
                              {"runs", rows.size()}, {"passed", passed}, {"rows", rows}};
  const std::string json_path = (fs::path(out_dir) / "seeds.json").string();
  try {
    pivot::scenario::WriteSummary(all, json_path);  // pretty JSON, throws naming the path
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  std::printf("table: %s\n", json_path.c_str());
  if (unscored) return 2;
  return passed == static_cast<int>(count) ? 0 : 1;
}

}  // namespace

void AddScenarioCommand(CLI::App& app, CliContext& context) {
  auto* cmd = app.add_subcommand("scenario", "run a scene (deploy/scenarios/*.yaml) as separate processes, "
                                              "record it, write summary.json, check its expectations");
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto no_plots = std::make_shared<bool>(false);
  cmd->add_option("file", *file, "scenario file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", *out, "output folder (recording, summary.json, plots)")->required();
  cmd->add_flag("--no-plots", *no_plots, "skip the figures");
  auto console = std::make_shared<bool>(false);
  cmd->add_flag("--console", *console, "also run the operator console (browser / Foxglove live view, on "
                                        "loopback) and the operator gateway, and print the console's address");
  // The sensor-noise seed is not a scene key (DESIGN §7 fixes them): every scene runs on seed 1,
  // so its result is reproducible; other seeds show how robust that result is.
  auto seed = std::make_shared<std::uint64_t>(1);
  auto* seed_opt = cmd->add_option("--seed", *seed, "sensor noise seed of the simulator (default 1, as the tests run)");
  auto seeds = std::make_shared<std::string>();
  cmd->add_option("--seeds", *seeds,
                  "run the scene once per seed of FIRST-LAST (e.g. 1-10), each in OUT/seed-N, and print a "
                  "table of the runs (also OUT/seeds.json)")
      ->excludes(seed_opt)
      ->excludes("--console");
  auto jobs = std::make_shared<int>(1);
  cmd->add_option("--jobs", *jobs,
                  "with --seeds: run this many seeds at a time, each as its own `pivot scenario` on domains "
                  "D, D+1, ... (output in OUT/seed-N/scenario.log; default 1, in this process)")
      ->check(CLI::Range(1, 16))
      ->needs("--seeds");
  cmd->callback([&context, file, out, no_plots, console, seed, seeds, jobs] {
    context.run = [&context, file, out, no_plots, console, seed, seeds, jobs] {
      if (!seeds->empty()) {
        std::uint64_t first = 0, last = 0;
        std::string why;
        if (!ParseSeedRange(*seeds, &first, &last, &why)) {
          std::fprintf(stderr, "%s\n", why.c_str());
          return 2;
        }
        return RunSeeds(context, *file, *out, !*no_plots, first, last, *jobs);
      }
      return RunScenario(context, *file, *out, !*no_plots, *console, *seed);
    };
  });
}

}  // namespace pivot::cli
