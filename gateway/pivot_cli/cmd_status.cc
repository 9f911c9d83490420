// pivot status: the live processes of a domain, from their heartbeats.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <thread>

#include "commands.h"
#include "pivot/mesh/health_monitor.h"

namespace pivot::cli {
namespace {

using pivot::mesh::HealthEvent;
using pivot::mesh::HealthMonitor;
using pivot::mesh::ProcessHealth;

const char* StatusName(ProcessHealth::Status s) {
  switch (s) {
    case ProcessHealth::Status::kAlive: return "alive";
    case ProcessHealth::Status::kDead: return "DEAD";
    case ProcessHealth::Status::kExited: return "exited";
  }
  return "?";
}

nlohmann::json ToJson(const ProcessHealth& p) {
  nlohmann::json j;
  j["name"] = p.last.name().to_string();
  j["host"] = p.last.host().to_string();
  j["pid"] = p.last.pid();
  j["robot"] = p.last.robot().to_string();
  j["status"] = StatusName(p.status);
  j["state"] = HealthMonitor::StateName(p.last.state());
  j["uptime_s"] = p.last.uptime_s();
  j["silent_s"] = p.silent_s;
  j["loop"] = {{"cycles", p.last.loop().cycles()},
               {"period_mean_us", p.last.loop().period_mean_us()},
               {"period_p99_us", p.last.loop().period_p99_us()},
               {"work_p99_us", p.last.loop().work_p99_us()},
               {"overruns", p.last.loop().overruns()}};
  nlohmann::json counters = nlohmann::json::object();
  for (const auto& c : p.last.counters()) counters[c.name().to_string()] = c.value();
  j["counters"] = counters;
  j["detail"] = p.last.detail().to_string();
  return j;
}

// Grouped by robot (DESIGN §9: several robots on one domain), the unnamed robot and the
// robot-less tools first; by name within a group.
void PrintTable(const std::map<std::string, ProcessHealth>& processes) {
  std::vector<const ProcessHealth*> rows;
  for (const auto& [key, p] : processes) rows.push_back(&p);
  std::stable_sort(rows.begin(), rows.end(), [](const ProcessHealth* a, const ProcessHealth* b) {
    return std::make_pair(a->last.robot().to_string(), a->last.name().to_string()) <
           std::make_pair(b->last.robot().to_string(), b->last.name().to_string());
  });
  std::printf("%-12s %-20s %-16s %7s %-7s %-12s %9s %10s  %s\n", "ROBOT", "NAME", "HOST", "PID",
              "STATUS", "STATE", "UPTIME_S", "LOOP_P99", "COUNTERS / DETAIL");
  for (const ProcessHealth* p : rows) {
    std::string extra;
    for (const auto& c : p->last.counters()) {
      extra += c.name().to_string() + "=" + std::to_string(c.value()) + " ";
    }
    extra += p->last.detail().to_string();
    const std::string robot = p->last.robot().to_string();
    std::printf("%-12s %-20s %-16s %7d %-7s %-12s %9.1f %8.0fus  %s\n", robot.empty() ? "-" : robot.c_str(),
                p->last.name().c_str(), p->last.host().c_str(), p->last.pid(), StatusName(p->status),
                HealthMonitor::StateName(p->last.state()), p->last.uptime_s(),
                p->last.loop().period_p99_us(), extra.c_str());
  }
  if (processes.empty()) std::printf("(no process heartbeats on this domain)\n");
  std::fflush(stdout);
}

// Only the processes of `robot` when one was named (`pivot --robot NAME status`).
std::map<std::string, ProcessHealth> OfRobot(std::map<std::string, ProcessHealth> processes,
                                             const std::string& robot) {
  if (robot.empty()) return processes;
  for (auto it = processes.begin(); it != processes.end();) {
    it = it->second.last.robot().to_string() == robot ? std::next(it) : processes.erase(it);
  }
  return processes;
}

const char* EventName(HealthEvent::Kind k) {
  switch (k) {
    case HealthEvent::Kind::kAppeared: return "alive";
    case HealthEvent::Kind::kStateChanged: return "state";
    case HealthEvent::Kind::kDied: return "dead";
    case HealthEvent::Kind::kExited: return "exited";
  }
  return "?";
}

}  // namespace

void AddStatusCommand(CLI::App& app, CliContext& context) {
  auto* cmd = app.add_subcommand("status", "list the live processes of the domain from their heartbeats");
  struct Flags {
    double wait_s = 1.5;
    bool json = false;
    bool watch = false;
    double timeout_s = 1.0;
  };
  auto flags = std::make_shared<Flags>();
  cmd->add_option("--wait", flags->wait_s, "seconds to listen before printing (default 1.5)");
  cmd->add_option("--dead-after", flags->timeout_s,
                  "seconds of heartbeat silence after which a process is dead (default 1.0)");
  cmd->add_flag("--json", flags->json, "print JSON (one array; with --watch one event per line)");
  cmd->add_flag("--watch", flags->watch, "keep running and print every change as it happens");
  cmd->callback([&context, flags] {
    context.run = [&context, flags]() -> int {
      auto node = context.MakeNode("pivot-status");
      const std::string robot = node->options().robot;
      HealthMonitor monitor(*node, std::chrono::milliseconds(static_cast<int>(flags->timeout_s * 1000)));
      if (!flags->watch) {
        context.stop().WaitFor(std::chrono::milliseconds(static_cast<int>(flags->wait_s * 1000)));
        const auto processes = OfRobot(monitor.Processes(), robot);
        if (flags->json) {
          nlohmann::json all = nlohmann::json::array();
          for (const auto& [key, p] : processes) all.push_back(ToJson(p));
          std::printf("%s\n", all.dump().c_str());
        } else {
          PrintTable(processes);
        }
        std::fflush(stdout);  // the answer is out before the Node's teardown, however long it takes
        return 0;
      }
      while (!context.stop().WaitFor(std::chrono::milliseconds(100))) {
        for (const auto& e : monitor.Poll()) {
          if (!robot.empty() && e.process.last.robot().to_string() != robot) continue;
          if (flags->json) {
            auto j = ToJson(e.process);
            j["event"] = EventName(e.kind);
            std::printf("%s\n", j.dump().c_str());
          } else {
            const std::string robot_of = e.process.last.robot().to_string();
            std::printf("%-6s %s%s@%s pid %d state %s%s\n", EventName(e.kind),
                        robot_of.empty() ? "" : (robot_of + "/").c_str(), e.process.last.name().c_str(), e.process.last.host().c_str(),
                        e.process.last.pid(), HealthMonitor::StateName(e.process.last.state()),
                        e.kind == HealthEvent::Kind::kDied
                            ? (" (silent " + std::to_string(e.process.silent_s) + " s)").c_str()
                            : "");
          }
          std::fflush(stdout);
        }
      }
      return 0;
    };
  });
}

}  // namespace pivot::cli
