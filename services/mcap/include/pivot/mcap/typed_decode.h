#pragma once
// Decodes a recorded message with the generated (fastddsgen) type of its schema, for tools that
// read a recording with the project's own types (the scorer, offline estimator runs). Header
// only: the MCAP library itself does not depend on Fast DDS, the tools that include this do.

#include <cstdint>
#include <cstring>
#include <exception>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "pivot/mcap/reader.h"

namespace pivot::mcap {

/// Deserializes `m` (CDR with its encapsulation header) into `out`. False, never a throw, for
/// a payload that is too short, implausibly large (over 64 MiB) or does not decode as the type
/// (a recording of an older IDL, a corrupt message).
template <class PubSubType, class T>
bool DecodeTyped(const MessageView& m, T* out) {
  static PubSubType type;
  if (m.size < 4 || m.size > (1u << 26)) return false;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(m.size));
  std::memcpy(payload.data, m.data, m.size);
  payload.length = static_cast<uint32_t>(m.size);
  try {
    return type.deserialize(&payload, out);
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace pivot::mcap
