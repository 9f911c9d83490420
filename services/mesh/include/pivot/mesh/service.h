#pragma once
// The lifecycle every pivot process shares (ros2_control / ROS 2 managed-node style):
//
//   UNCONFIGURED --Configure()--> INACTIVE --Activate()--> ACTIVE
//        ACTIVE --Deactivate()--> INACTIVE --Shutdown()--> FINALIZED
//   any failure --> ERROR (the heartbeat carries the reason, the process exits 1)
//
// RunService() drives a Service through it: it parses nothing itself (flags are the
// caller's, via AddCommonOptions), sets up logging, turns SIGINT/SIGTERM into a stop request,
// creates the Node, publishes the heartbeat at 4 Hz with the state, loop statistics and
// counters, and tears everything down in reverse order.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "pivot/mesh/loop_stats.h"
#include "pivot/mesh/node.h"

namespace pivot::mesh {

/// Flags every service accepts.
struct CommonOptions {
  std::string name;                 ///< process name in heartbeats; default: the service's
  std::optional<int> domain;        ///< --domain; else PIVOT_DOMAIN; else 0
  std::string robot;                ///< --robot; else PIVOT_ROBOT; else "" (ResolveRobot)
  std::string profile;              ///< --profile; else PIVOT_PROFILE; else the default file
  std::string log_level = "info";   ///< trace, debug, info, warn, error, critical, off
};

/// Adds --name, --domain, --robot, --profile, --log-level to `app`.
void AddCommonOptions(CLI::App& app, CommonOptions* options);

/// Configures the default spdlog logger: stderr, "[time] [level] [name] message".
void SetupLogging(const std::string& name, const std::string& level);

/// A stop request shared by the signal thread and the service's threads.
class StopToken {
 public:
  bool stop_requested() const { return stop_.load(std::memory_order_acquire); }
  /// Waits up to `timeout`; returns true if a stop was requested. Not for loop threads that
  /// must not block; they poll stop_requested().
  bool WaitFor(std::chrono::nanoseconds timeout) const;
  void RequestStop();

 private:
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
};

/// Counters a service exposes on its heartbeat (and so on `pivot status`).
class Counters {
 public:
  /// Returns a stable reference; safe to increment from any thread.
  std::atomic<uint64_t>& Get(const std::string& name);
  std::vector<std::pair<std::string, uint64_t>> Values() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, std::unique_ptr<std::atomic<uint64_t>>>> counters_;
};

/// What a service sees of its runtime.
struct ServiceContext {
  Node& node;
  const StopToken& stop;
  LoopMonitor& loop;   ///< the service's main loop reports here (optional)
  Counters& counters;
  /// Sets the heartbeat's detail text (any thread).
  std::function<void(const std::string&)> set_detail;
};

class Service {
 public:
  virtual ~Service() = default;
  /// Create topics, writers, readers; read configuration. Throw MeshError on bad config.
  virtual void OnConfigure(ServiceContext& context) = 0;
  virtual void OnActivate(ServiceContext&) {}
  /// The service's work; return when context.stop is requested (or when done: a service
  /// that finishes on its own returns its exit code).
  virtual int Run(ServiceContext& context) = 0;
  virtual void OnDeactivate(ServiceContext&) {}
  virtual void OnShutdown(ServiceContext&) {}
};

/// Runs `service` through its lifecycle; returns the process exit code (0 clean, 1 error,
/// or what Run returned).
int RunService(Service& service, const CommonOptions& options, const std::string& default_name);

/// The process's stop token, which SIGINT/SIGTERM trigger once InstallStopSignals ran.
StopToken& ProcessStopToken();

/// Blocks SIGINT/SIGTERM in the calling thread (call first in main, before any thread
/// exists, so every thread inherits it) and starts a thread that turns them into
/// ProcessStopToken().RequestStop(). Idempotent.
void InstallStopSignals();

/// This machine's host name.
std::string HostName();

}  // namespace pivot::mesh
