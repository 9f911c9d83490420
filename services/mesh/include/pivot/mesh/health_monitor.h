#pragma once
// Watches pivot/mesh/heartbeat and keeps the set of live processes of a domain. A process is
// declared dead when no heartbeat arrived for `silence_timeout` (heartbeats come at 4 Hz, so
// the default 1 s is four missed beats) or when its writer's liveliness is lost; a process
// whose last heartbeat said FINALIZED has exited cleanly.
//
// The heartbeat reader belongs to the Node and lives until the Node is destroyed, so its
// callback may still run after the monitor is gone (a monitor declared after its Node is
// destroyed first). The callback therefore shares the monitor's state rather than pointing
// at the monitor: the monitor may be destroyed before or after its Node.

#include <chrono>
#include <map>
#include <memory>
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
  struct State {
    explicit State(std::chrono::milliseconds t) : timeout(t) {}
    void OnHeartbeat(const pivot::health::Heartbeat& beat);
    void ApplyTimeoutsLocked();
    const std::chrono::milliseconds timeout;
    std::mutex mutex;
    std::map<std::string, ProcessHealth> processes;
    std::vector<HealthEvent> pending;
  };
  std::shared_ptr<State> state_;  // shared with the reader's callback
};

}  // namespace pivot::mesh
