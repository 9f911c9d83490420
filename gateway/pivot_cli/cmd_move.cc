// `pivot move X Y YAW`: one "move the box" goal to the operator gateway (DESIGN §3), followed to
// its end. Progress on stderr (a live line on a terminal), Ctrl-C cancels the goal and waits for
// CANCELED; exit 0 on SUCCEEDED, else non-zero with the reason (2 rejected, 3 aborted,
// 4 canceled, 5 no answer / no gateway); --json prints the final GoalState on stdout.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>
#include <pivot_idl/control.h>
#include <pivot_idl/controlPubSubTypes.h>
#include <pivot_idl/gateway.h>
#include <pivot_idl/gatewayPubSubTypes.h>
#include <pivot_idl/operator_api.h>
#include <pivot_idl/operator_apiPubSubTypes.h>

#include "commands.h"
#include "pivot/mesh/domain.h"
#include "pivot/mesh/profiles.h"
#include "pivot/operator_gateway/idl_adapters.h"

namespace pivot::cli {
namespace {

namespace api = pivot::api;
namespace og = pivot::operator_gateway;
using Clock = std::chrono::steady_clock;

struct MoveArgs {
  double x = 0.0, y = 0.0, yaw = 0.0;
  double tolerance = 0.0, yaw_tolerance = 0.0;
  bool relative = false, json = false;
  double at = -1.0;  // send when the simulation clock reaches this [s]; < 0: at once
  double wait_s = 10.0;  // for the operator gateway's goal reader (discovery) [s]
  std::string id;
  double answer_timeout_s = 10.0;
  double cancel_timeout_s = 15.0;
};

struct Seen {
  std::mutex mutex;
  std::vector<api::GoalState> mine;  // states of our goal, in arrival order
  std::optional<api::GoalState> latest_any;  // latest goal_state of any goal (source time)
  int64_t latest_any_ns = 0;
  std::map<std::string, bool> ids;            // ids with a latched state
  std::optional<og::ControlSnapshot> status;  // latest controller status
  std::optional<pivot::gateway::BoxBelief> belief;  // the gateway's box pose (latched)
};

std::string GeneratedId() {
  std::random_device rd;
  char buf[64];
  std::snprintf(buf, sizeof buf, "move-%d-%08x", static_cast<int>(getpid()), rd());
  return buf;
}

bool Terminal(api::GoalStatus s) {
  return s == api::GOAL_SUCCEEDED || s == api::GOAL_ABORTED || s == api::GOAL_CANCELED ||
         s == api::GOAL_REJECTED;
}

nlohmann::json ToJson(const api::GoalState& s, const api::MoveBoxGoal& goal) {
  const double dx = s.box().x() - goal.target().x(), dy = s.box().y() - goal.target().y();
  const double dyaw = std::remainder(s.box().yaw() - goal.target().yaw(), 2.0 * M_PI);
  return {{"goal_id", s.goal_id().to_string()},
          {"status", og::GoalStatusName(og::FromIdl(s.status()))},
          {"reason", s.reason().to_string()},
          {"box", {{"x", s.box().x()}, {"y", s.box().y()}, {"yaw", s.box().yaw()}}},
          {"steps_done", s.steps_done()},
          {"steps_planned", s.steps_planned()},
          {"target", {{"x", goal.target().x()}, {"y", goal.target().y()}, {"yaw", goal.target().yaw()}}},
          {"distance_left_m", std::hypot(dx, dy)},
          {"yaw_left_rad", std::abs(dyaw)}};
}

int RunMove(CliContext& context, const MoveArgs& a) {
  // Before the node: its DDS threads call the callbacks below until it is destroyed.
  Seen seen;
  const std::string id = a.id.empty() ? GeneratedId() : a.id;
  auto node = context.MakeNode("pivot-move");
  og::LoadOperatorProfiles();
  auto& goal_writer = node->CreateWriter<api::MoveBoxGoalPubSubType>("pivot/api/goal", og::kGoalProfile);
  auto& cancel_writer = node->CreateWriter<api::CancelGoalPubSubType>("pivot/api/cancel", og::kGoalProfile);
  auto& state_reader = node->CreateReader<api::GoalStatePubSubType>(
      "pivot/api/goal_state", og::kGoalStateProfile,
      [&seen, &id](const api::GoalState& s, const pivot::mesh::SampleMeta& meta) {
        std::lock_guard<std::mutex> lock(seen.mutex);
        const std::string gid = s.goal_id().to_string();
        seen.ids[gid] = true;
        if (gid == id) seen.mine.push_back(s);
        if (!seen.latest_any || meta.source_timestamp_ns >= seen.latest_any_ns) {
          seen.latest_any = s;
          seen.latest_any_ns = meta.source_timestamp_ns;
        }
      });
  pivot::mesh::ReaderBase* belief_reader = nullptr;
  if (a.relative) {
    belief_reader = &node->CreateReader<pivot::gateway::BoxBeliefPubSubType>(
        og::kBoxBeliefTopic, pivot::mesh::profile::kLatched,
        [&seen](const pivot::gateway::BoxBelief& b, const pivot::mesh::SampleMeta&) {
          std::lock_guard<std::mutex> lock(seen.mutex);
          seen.belief = b;
        });
  }
  if (a.relative || a.at >= 0.0) {
    node->CreateReader<pivot::control::ControlStatusPubSubType>(
        "pivot/control/status", pivot::mesh::profile::kStream,
        [&seen](const pivot::control::ControlStatus& s, const pivot::mesh::SampleMeta&) {
          og::ControlSnapshot snap = og::FromIdl(s);
          std::lock_guard<std::mutex> lock(seen.mutex);
          seen.status = std::move(snap);
        });
  }
  const int domain = pivot::mesh::ResolveDomain(context.common.domain);
  if (!goal_writer.WaitForReaders(1, std::chrono::milliseconds(static_cast<long>(1000.0 * a.wait_s)))) {
    std::fprintf(stderr, "pivot move: no operator_gateway on domain %d within %g s (nothing reads pivot/api/goal)\n",
                 domain, a.wait_s);
    return 5;
  }
  // The gateway's latched goal states (transient-local history) arrive right after matching.
  if (state_reader.WaitForWriters(1, std::chrono::seconds(5))) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // And so does the gateway's box belief: the pose a relative goal is taken from.
  if (belief_reader != nullptr && belief_reader->WaitForWriters(1, std::chrono::seconds(5))) {
    const auto until = Clock::now() + std::chrono::seconds(2);
    while (Clock::now() < until) {
      {
        std::lock_guard<std::mutex> lock(seen.mutex);
        if (seen.belief) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  if (a.at >= 0.0) {
    // Scripted runs: the goal goes out on the controller's clock (sim time in a simulation).
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(seen.mutex);
        if (seen.status && seen.status->stamp >= a.at) break;
      }
      if (context.stop().WaitFor(std::chrono::milliseconds(1))) return 4;
      if (std::chrono::steady_clock::now() > give_up) {
        std::fprintf(stderr, "pivot move --at %g: the controller's clock did not get there within 120 s\n", a.at);
        return 5;
      }
    }
  }
  api::MoveBoxGoal goal;
  {
    std::lock_guard<std::mutex> lock(seen.mutex);
    if (seen.ids.count(id)) {
      std::fprintf(stderr, "pivot move: goal id '%s' was already used on this domain; give a new --id\n", id.c_str());
      return 2;
    }
    double x = a.x, y = a.y, yaw = a.yaw;
    if (a.relative) {
      // The gateway's own belief first (what it will plan from), else what a gateway without
      // one (an older build) shows: the controller's estimate, the last goal state.
      std::optional<pivot::pivot_geometry::FloorPose> box;
      std::string from;
      if (seen.belief) {
        box = pivot::pivot_geometry::FloorPose{seen.belief->x(), seen.belief->y(), seen.belief->yaw()};
        from = "the gateway's " + seen.belief->source().to_string() + " box pose";
      } else if (seen.status && seen.status->box_estimate_valid) {
        box = seen.status->box_estimate;
        from = "the controller's estimate";
      } else if (seen.latest_any) {
        box = pivot::pivot_geometry::FloorPose{seen.latest_any->box().x(), seen.latest_any->box().y(),
                                               seen.latest_any->box().yaw()};
        from = "the last goal state";
      }
      if (!box) {
        std::fprintf(stderr, "pivot move --relative: no box pose seen (no box belief from the gateway, no goal "
                             "state, no controller estimate); give an absolute target\n");
        return 5;
      }
      std::fprintf(stderr, "relative to the box at (%.3f, %.3f, %.3f rad), %s\n", box->x, box->y, box->yaw,
                   from.c_str());
      // X forward and Y left in the box's own frame, YAW added to its heading.
      const double c = std::cos(box->yaw), s = std::sin(box->yaw);
      x = box->x + c * a.x - s * a.y;
      y = box->y + s * a.x + c * a.y;
      yaw = box->yaw + a.yaw;
    }
    goal.goal_id(id);
    goal.target().x(x);
    goal.target().y(y);
    goal.target().yaw(yaw);
    goal.position_tolerance(a.tolerance);
    goal.yaw_tolerance(a.yaw_tolerance);
  }
  std::fprintf(stderr, "goal '%s': box to (%.3f, %.3f, %.3f rad)\n", id.c_str(), goal.target().x(),
               goal.target().y(), goal.target().yaw());
  goal_writer.Write(goal);

  const bool tty = isatty(STDERR_FILENO);
  const auto sent = Clock::now();
  std::size_t shown = 0;
  bool answered = false, cancel_sent = false;
  Clock::time_point cancel_at{};
  std::optional<api::GoalState> final_state;
  auto last_print = Clock::now() - std::chrono::seconds(1);
  while (!final_state) {
    if (!cancel_sent && context.stop().stop_requested()) {
      api::CancelGoal c;
      c.goal_id(id);
      cancel_writer.Write(c);
      cancel_sent = true;
      cancel_at = Clock::now();
      std::fprintf(stderr, "%scanceling goal '%s' ...\n", tty ? "\n" : "", id.c_str());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::vector<api::GoalState> fresh;
    {
      std::lock_guard<std::mutex> lock(seen.mutex);
      fresh.assign(seen.mine.begin() + static_cast<std::ptrdiff_t>(shown), seen.mine.end());
      shown = seen.mine.size();
    }
    for (const auto& s : fresh) {
      // The first state of this goal is the gateway's answer: ACCEPTED or REJECTED, or, when
      // packet loss dropped ACCEPTED and the gateway's one-state-per-goal history replaced it
      // before the repair, EXECUTING or a terminal state, which imply it was accepted.
      if (s.status() == api::GOAL_ACCEPTED || s.status() == api::GOAL_REJECTED) {
        if (answered) continue;  // one answer per goal; a second belongs to a reused id
      }
      answered = true;
      if (Terminal(s.status())) {
        final_state = s;
        break;
      }
      // A live line on a terminal; one line a second into a log.
      if (Clock::now() - last_print > std::chrono::milliseconds(tty ? 200 : 1000)) {
        last_print = Clock::now();
        const auto j = ToJson(s, goal);
        std::fprintf(stderr, "%s%-9s steps %3u/%-3u  distance left %.3f m  yaw left %.3f rad%s",
                     tty ? "\r" : "", og::GoalStatusName(og::FromIdl(s.status())), s.steps_done(),
                     s.steps_planned(), j["distance_left_m"].get<double>(), j["yaw_left_rad"].get<double>(),
                     tty ? "   " : "\n");
      }
    }
    if (final_state) break;
    const double waited = std::chrono::duration<double>(Clock::now() - sent).count();
    if (!answered && waited > a.answer_timeout_s) {
      std::fprintf(stderr, "pivot move: the gateway did not answer goal '%s' within %.0f s\n", id.c_str(),
                   a.answer_timeout_s);
      return 5;
    }
    if (cancel_sent && std::chrono::duration<double>(Clock::now() - cancel_at).count() > a.cancel_timeout_s) {
      std::fprintf(stderr, "pivot move: no CANCELED for '%s' within %.0f s\n", id.c_str(), a.cancel_timeout_s);
      return 5;
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  const auto j = ToJson(*final_state, goal);
  const auto status = final_state->status();
  std::fprintf(stderr, "goal '%s' %s%s%s: box (%.3f, %.3f, %.3f rad), %.3f m / %.3f rad from the target\n",
               id.c_str(), og::GoalStatusName(og::FromIdl(status)), final_state->reason().to_string().empty() ? "" : ": ",
               final_state->reason().c_str(), final_state->box().x(), final_state->box().y(),
               final_state->box().yaw(), j["distance_left_m"].get<double>(), j["yaw_left_rad"].get<double>());
  if (a.json) std::printf("%s\n", j.dump(2).c_str());
  std::fflush(stdout);
  switch (status) {
    case api::GOAL_SUCCEEDED: return 0;
    case api::GOAL_REJECTED: return 2;
    case api::GOAL_ABORTED: return 3;
    case api::GOAL_CANCELED: return 4;
    default: return 5;
  }
}

}  // namespace

void AddMoveCommand(CLI::App& app, CliContext& context) {
  auto args = std::make_shared<MoveArgs>();
  auto* cmd = app.add_subcommand("move", "move the box to X Y YAW (world frame, m and rad) through the "
                                         "operator gateway; Ctrl-C cancels the goal");
  cmd->add_option("x", args->x, "target x [m]")->required();
  cmd->add_option("y", args->y, "target y [m]")->required();
  cmd->add_option("yaw", args->yaw, "target yaw [rad]")->required();
  cmd->add_option("--tolerance", args->tolerance, "position tolerance [m] (0: the API default 0.02)");
  cmd->add_option("--yaw-tolerance", args->yaw_tolerance, "yaw tolerance [rad] (0: the API default 0.05)");
  cmd->add_flag("--relative", args->relative,
                "X Y YAW relative to the latest box pose seen (X forward, Y left in the box frame)");
  cmd->add_flag("--json", args->json, "print the final GoalState as JSON on stdout");
  cmd->add_option("--id", args->id, "goal id (default: generated)");
  cmd->add_option("--wait", args->wait_s,
                  "seconds to wait for the operator gateway to be discovered (10; DDS Security handshakes "
                  "on a loaded machine can take longer)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--at", args->at, "send the goal when the controller's clock (sim time) reaches this [s]");
  cmd->add_option("--answer-timeout", args->answer_timeout_s, "seconds to wait for ACCEPTED/REJECTED (10)");
  cmd->callback([&context, args] { context.run = [&context, args] { return RunMove(context, *args); }; });
}

}  // namespace pivot::cli
