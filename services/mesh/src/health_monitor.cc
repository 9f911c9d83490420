#include "pivot/mesh/health_monitor.h"

#include "pivot/mesh/profiles.h"

namespace pivot::mesh {

using Status = ProcessHealth::Status;
using Kind = HealthEvent::Kind;

HealthMonitor::HealthMonitor(Node& node, std::chrono::milliseconds silence_timeout)
    : state_(std::make_shared<State>(silence_timeout)) {
  node.CreateReader<pivot::health::HeartbeatPubSubType>(
      "pivot/mesh/heartbeat", profile::kHeartbeat,
      [state = state_](const pivot::health::Heartbeat& beat, const SampleMeta&) { state->OnHeartbeat(beat); });
}

std::string HealthMonitor::KeyOf(const pivot::health::Heartbeat& beat) {
  return beat.name().to_string() + "@" + beat.host().to_string() + ":" + std::to_string(beat.pid());
}

const char* HealthMonitor::StateName(pivot::health::LifecycleState state) {
  switch (state) {
    case pivot::health::STATE_UNCONFIGURED: return "unconfigured";
    case pivot::health::STATE_INACTIVE: return "inactive";
    case pivot::health::STATE_ACTIVE: return "active";
    case pivot::health::STATE_FINALIZED: return "finalized";
    case pivot::health::STATE_ERROR: return "error";
  }
  return "unknown";
}

void HealthMonitor::State::OnHeartbeat(const pivot::health::Heartbeat& beat) {
  std::lock_guard<std::mutex> lock(mutex);
  const auto now = std::chrono::steady_clock::now();
  const std::string key = KeyOf(beat);
  auto it = processes.find(key);
  if (it == processes.end()) {
    ProcessHealth p;
    p.last = beat;
    p.last_seen = now;
    p.status = beat.state() == pivot::health::STATE_FINALIZED ? Status::kExited : Status::kAlive;
    processes[key] = p;
    pending.push_back({Kind::kAppeared, p});
    return;
  }
  ProcessHealth& p = it->second;
  const bool state_changed = p.last.state() != beat.state();
  p.last = beat;
  p.last_seen = now;
  if (beat.state() == pivot::health::STATE_FINALIZED) {
    if (p.status != Status::kExited) {
      p.status = Status::kExited;
      pending.push_back({Kind::kExited, p});
    }
    return;
  }
  if (p.status != Status::kAlive) {
    p.status = Status::kAlive;
    pending.push_back({Kind::kAppeared, p});
  } else if (state_changed) {
    pending.push_back({Kind::kStateChanged, p});
  }
}

void HealthMonitor::State::ApplyTimeoutsLocked() {
  const auto now = std::chrono::steady_clock::now();
  for (auto& [key, p] : processes) {
    p.silent_s = std::chrono::duration<double>(now - p.last_seen).count();
    if (p.status == Status::kAlive && now - p.last_seen > timeout) {
      p.status = Status::kDead;
      pending.push_back({Kind::kDied, p});
    }
  }
}

std::vector<HealthEvent> HealthMonitor::Poll() {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->ApplyTimeoutsLocked();
  std::vector<HealthEvent> events;
  events.swap(state_->pending);
  return events;
}

std::map<std::string, ProcessHealth> HealthMonitor::Processes() {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->ApplyTimeoutsLocked();  // events stay queued for the caller of Poll()
  return state_->processes;
}

}  // namespace pivot::mesh
