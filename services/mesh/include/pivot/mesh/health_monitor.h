#pragma once
// Watches pivot/mesh/heartbeat and keeps the set of live processes of a domain. A process is
// declared dead when no heartbeat arrived for `silence_timeout` (heartbeats come at 4 Hz, so
// the default 1 s is four missed beats) or when its writer's liveliness is lost; a process
// whose last heartbeat said FINALIZED has exited cleanly.

#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <pivot_idl/health.h>
#include <pivot_idl/healthPubSubTypes.h>

#include "pivot/mesh/node.h"

namespace pivot::mesh {

struct ProcessHealth {
  pivot::health::Heartbeat last;             ///< the latest heartbeat
  std::chrono::steady_clock::time_point last_seen;
  enum class Status { kAlive, kDead, kExited } status = Status::kAlive;
  double silent_s = 0.0;                     ///< seconds since the last heartbeat
};

struct HealthEvent {
  enum class Kind { kAppeared, kStateChanged, kDied, kExited } kind;
  ProcessHealth process;
};

class HealthMonitor {
 public:
  explicit HealthMonitor(Node& node,
                         std::chrono::milliseconds silence_timeout = std::chrono::milliseconds(1000));

  /// Applies timeouts and returns what changed since the last call (any thread).
  std::vector<HealthEvent> Poll();
  /// Every process seen so far, by "name@host:pid".
  std::map<std::string, ProcessHealth> Processes();

  static std::string KeyOf(const pivot::health::Heartbeat& beat);
  static const char* StateName(pivot::health::LifecycleState state);

 private:
  void OnHeartbeat(const pivot::health::Heartbeat& beat);
  void ApplyTimeoutsLocked();
  std::chrono::milliseconds timeout_;
  std::mutex mutex_;
  std::map<std::string, ProcessHealth> processes_;
  std::vector<HealthEvent> pending_;
};

}  // namespace pivot::mesh
