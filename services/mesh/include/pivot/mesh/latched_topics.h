#pragma once
// The project's latched topics: their writers keep the last sample per key for late joiners
// (transient-local, profile kLatched). A tool that writes or reads topics it does not know by
// type (the replayer, the operator console) asks here, so the list lives in one place.
#include <string>

namespace pivot::mesh {

inline bool IsLatchedTopic(const std::string& topic) {
  return topic == "pivot/api/goal_state" || topic == "pivot/control/plan" || topic == "pivot/safety/estop" ||
         topic == "pivot/operator/box_belief";
}

}  // namespace pivot::mesh
