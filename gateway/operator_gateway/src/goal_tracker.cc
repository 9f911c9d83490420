#include "pivot/operator_gateway/goal_tracker.h"

namespace pivot::operator_gateway {

const char* GoalStatusName(GoalStatus s) {
  switch (s) {
    case GoalStatus::kAccepted: return "ACCEPTED";
    case GoalStatus::kRejected: return "REJECTED";
    case GoalStatus::kExecuting: return "EXECUTING";
    case GoalStatus::kSucceeded: return "SUCCEEDED";
    case GoalStatus::kAborted: return "ABORTED";
    case GoalStatus::kCanceled: return "CANCELED";
  }
  return "UNKNOWN";
}

bool IsTerminal(GoalStatus s) {
  return s == GoalStatus::kRejected || s == GoalStatus::kSucceeded || s == GoalStatus::kAborted ||
         s == GoalStatus::kCanceled;
}

const GoalUpdate* GoalTracker::Last(const std::string& id) const {
  const auto it = last_.find(id);
  return it == last_.end() ? nullptr : &it->second;
}

void GoalTracker::Emit(GoalUpdate u, std::vector<GoalUpdate>* out) {
  last_[u.goal_id] = u;
  out->push_back(std::move(u));
}

void GoalTracker::Reject(const std::string& id, const std::string& reason,
                         const pivot_geometry::FloorPose& box, std::vector<GoalUpdate>* out) {
  GoalUpdate u;
  u.goal_id = id;
  u.status = GoalStatus::kRejected;
  u.reason = reason;
  u.box = box;
  const auto it = last_.find(id);
  if (it != last_.end()) {
    // Reused id: answer on its key, then put the earlier goal's own state back.
    const GoalUpdate earlier = it->second;
    out->push_back(u);
    out->push_back(earlier);
    return;
  }
  Emit(std::move(u), out);
}

std::optional<std::string> GoalTracker::Accept(const std::string& id,
                                               const pivot_geometry::FloorPose& box,
                                               std::uint32_t steps_planned,
                                               std::vector<GoalUpdate>* out) {
  std::optional<std::string> preempted;
  if (active_) {
    preempted = active_;
    CancelActive(box, out);
  }
  GoalUpdate a;
  a.goal_id = id;
  a.status = GoalStatus::kAccepted;
  a.box = box;
  a.steps_planned = steps_planned;
  active_ = id;
  Emit(std::move(a), out);
  return preempted;
}

bool GoalTracker::Cancel(const std::string& id, const std::string& reason,
                         const pivot_geometry::FloorPose& box, std::vector<GoalUpdate>* out) {
  if (!active_ || *active_ != id) return false;
  (void)reason;  // logged by the caller; the API's reason field stays empty for CANCELED
  CancelActive(box, out);
  return true;
}

void GoalTracker::CancelActive(const pivot_geometry::FloorPose& box, std::vector<GoalUpdate>* out) {
  const GoalUpdate* prev = Last(*active_);
  GoalUpdate c;
  c.goal_id = *active_;
  c.status = GoalStatus::kCanceled;
  // The API's reason is for REJECTED/ABORTED only ("empty otherwise").
  c.box = box;
  if (prev) {
    c.steps_done = prev->steps_done;
    c.steps_planned = prev->steps_planned;
  }
  active_.reset();
  Emit(std::move(c), out);
}

void GoalTracker::Executing(std::uint32_t steps_done, std::uint32_t steps_planned,
                            const pivot_geometry::FloorPose& box, std::vector<GoalUpdate>* out) {
  if (!active_) return;
  GoalUpdate u;
  u.goal_id = *active_;
  u.status = GoalStatus::kExecuting;
  u.box = box;
  u.steps_done = steps_done;
  u.steps_planned = steps_planned;
  Emit(std::move(u), out);
}

void GoalTracker::Finish(GoalStatus terminal, const std::string& reason,
                         const pivot_geometry::FloorPose& box, std::vector<GoalUpdate>* out) {
  if (!active_) return;
  if (terminal != GoalStatus::kSucceeded && terminal != GoalStatus::kAborted) terminal = GoalStatus::kAborted;
  const GoalUpdate* prev = Last(*active_);
  GoalUpdate u;
  u.goal_id = *active_;
  u.status = terminal;
  u.reason = terminal == GoalStatus::kSucceeded ? std::string() : reason;
  u.box = box;
  if (prev) {
    u.steps_done = prev->steps_done;
    u.steps_planned = prev->steps_planned;
  }
  active_.reset();
  Emit(std::move(u), out);
}

void GoalTracker::Finish(GoalStatus terminal, const std::string& reason,
                         const pivot_geometry::FloorPose& box, std::uint32_t steps_done,
                         std::uint32_t steps_planned, std::vector<GoalUpdate>* out) {
  if (!active_) return;
  const std::size_t n = out->size();
  Finish(terminal, reason, box, out);
  if (out->size() == n + 1) {
    out->back().steps_done = steps_done;
    out->back().steps_planned = steps_planned;
    last_[out->back().goal_id] = out->back();
  }
}

}  // namespace pivot::operator_gateway
