#include "pivot/sim/replay_backend.h"

#include <cstring>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/mcap/reader.h"
#include "pivot/robot_model/model.h"
#include "pivot/sim/robot_msgs.h"

namespace pivot {
namespace sim {

bool ReplayBackendOptions::IsValid(std::string* why) const {
  if (file.empty()) {
    if (why) *why = "no recording given (--replay-file)";
    return false;
  }
  if (topic.empty()) {
    if (why) *why = "empty state topic";
    return false;
  }
  return true;
}

ReplayBackend::ReplayBackend(ReplayBackendOptions options) : options_(std::move(options)) {}

bool ReplayBackend::OnConfigure(JointLimitsTable* limits, std::array<double, kNumJoints>* initial,
                                std::string* error) {
  if (!options_.IsValid(error)) return false;
  try {
    const auto model = pivot::robot_model::Model::FromUrdf(
        options_.urdf_path.empty() ? pivot::robot_model::DefaultUrdfPath() : options_.urdf_path);
    for (int j = 0; j < kNumJoints; ++j) {
      const auto& l = model.limits(j);
      (*limits)[j] = {l.lower, l.upper, l.velocity};
    }
    pivot::mcap::Reader reader(options_.file);
    pivot::mcap::ReadFilter filter;
    filter.topics = {options_.topic};
    auto cursor = reader.Messages(filter);
    pivot::mcap::MessageView m;
    pivot::robot::RobotStatePubSubType type;
    pivot::robot::RobotState state;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
    while (cursor.Next(&m)) {
      if (m.size > payload.max_size) {
        *error = options_.file + ": a " + options_.topic + " message is larger than a RobotState";
        return false;
      }
      std::memcpy(payload.data, m.data, m.size);
      payload.length = static_cast<uint32_t>(m.size);
      if (!type.deserialize(&payload, &state)) {
        *error = options_.file + ": a " + options_.topic + " message is not a pivot::robot::RobotState";
        return false;
      }
      // A lockstep gateway re-sends a state while it waits for its command: keep each step once.
      if (!samples_.empty() && state.step() <= samples_.back().step) continue;
      samples_.emplace_back();
      FromIdl(state, &samples_.back());
    }
  } catch (const std::exception& e) {
    *error = e.what();
    return false;
  }
  if (samples_.empty()) {
    *error = options_.file + ": no " + options_.topic + " messages to replay";
    return false;
  }
  *initial = samples_.front().q;
  return true;
}

void ReplayBackend::OnRead(RobotSample* sample) {
  // Steps and stamps count from this replay's start, as a live gateway's would.
  *sample = samples_[index_];
  sample->step = step_;
  sample->stamp = static_cast<double>(step_) * kControlPeriod;
}

bool ReplayBackend::OnAdvance() {
  ++step_;
  if (index_ + 1 < samples_.size()) {
    ++index_;
  } else if (options_.loop) {
    index_ = 0;
  }
  return true;
}

}  // namespace sim
}  // namespace pivot
