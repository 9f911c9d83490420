#pragma once
// The goal state machine of the operator API (DESIGN §3): per goal exactly one ACCEPTED or
// REJECTED, then EXECUTING updates, then exactly one terminal state (SUCCEEDED, ABORTED,
// CANCELED). At most one goal is active; a new valid goal preempts it (old CANCELED first, then
// new ACCEPTED). The tracker only decides which states to publish: it knows nothing of DDS or
// of the robot (the Executive drives it).
//
// Duplicate ids. goal_state keeps the last sample per goal id (keyed, transient-local), so the
// REJECTED answer to a goal that reuses an id lands on the key of the earlier goal. The tracker
// therefore publishes the REJECTED (with the reason "already used") and then re-publishes the
// earlier goal's latest state, so the key's latched value is again the earlier goal's own.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pivot/pivot_geometry/box_geometry.h"

namespace pivot::operator_gateway {

enum class GoalStatus { kAccepted, kRejected, kExecuting, kSucceeded, kAborted, kCanceled };
const char* GoalStatusName(GoalStatus s);  // "ACCEPTED", ...
bool IsTerminal(GoalStatus s);              // SUCCEEDED, ABORTED, CANCELED (and REJECTED)

// One GoalState to publish.
struct GoalUpdate {
  std::string goal_id;
  GoalStatus status = GoalStatus::kAccepted;
  std::string reason;  // why rejected/aborted/canceled; empty otherwise
  pivot_geometry::FloorPose box;
  std::uint32_t steps_done = 0;
  std::uint32_t steps_planned = 0;
};

class GoalTracker {
 public:
  // True when `id` was seen before (any outcome).
  bool IsUsed(const std::string& id) const { return last_.count(id) > 0; }
  // The active goal (accepted, not yet terminal), if any.
  const std::optional<std::string>& active() const { return active_; }
  // Latest state published for `id`, if any.
  const GoalUpdate* Last(const std::string& id) const;

  // A goal whose validation failed: REJECTED with `reason`; the active goal is untouched.
  // A reused id also re-publishes the earlier goal's state (see above).
  void Reject(const std::string& id, const std::string& reason,
              const pivot_geometry::FloorPose& box, std::vector<GoalUpdate>* out);
  // A valid goal: CANCELED for the active goal (reason names the new one), then ACCEPTED.
  // Returns the preempted id, if any. Precondition: !IsUsed(id) (validation checks it).
  std::optional<std::string> Accept(const std::string& id, const pivot_geometry::FloorPose& box,
                                    std::uint32_t steps_planned, std::vector<GoalUpdate>* out);
  // Cancel request. True (and CANCELED published) only for the active goal; a cancel for an
  // unknown or finished goal is ignored (false, nothing published).
  bool Cancel(const std::string& id, const std::string& reason,
              const pivot_geometry::FloorPose& box, std::vector<GoalUpdate>* out);
  // EXECUTING update of the active goal (ignored without one).
  void Executing(std::uint32_t steps_done, std::uint32_t steps_planned,
                 const pivot_geometry::FloorPose& box, std::vector<GoalUpdate>* out);
  // Terminal state of the active goal: SUCCEEDED or ABORTED (CANCELED goes through Cancel).
  // Ignored without an active goal.
  void Finish(GoalStatus terminal, const std::string& reason,
              const pivot_geometry::FloorPose& box, std::vector<GoalUpdate>* out);
  // The same with the final progress figures.
  void Finish(GoalStatus terminal, const std::string& reason, const pivot_geometry::FloorPose& box,
              std::uint32_t steps_done, std::uint32_t steps_planned, std::vector<GoalUpdate>* out);

 private:
  void Emit(GoalUpdate u, std::vector<GoalUpdate>* out);
  // The running goal -> CANCELED (keeping its step counts); no goal runs afterwards.
  void CancelActive(const pivot_geometry::FloorPose& box, std::vector<GoalUpdate>* out);
  std::map<std::string, GoalUpdate> last_;
  std::optional<std::string> active_;
};

}  // namespace pivot::operator_gateway
