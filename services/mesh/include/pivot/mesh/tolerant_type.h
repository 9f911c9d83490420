#pragma once
// Tolerant<PubSubT>: a generated Fast DDS type support (fastddsgen's FooPubSubType) whose
// deserialize never throws. fastddsgen 2.x code catches only fastcdr's NotEnoughMemoryException;
// a sample whose bytes are garbage of another kind (an unknown encapsulation byte, a boolean
// byte other than 0/1: fastcdr's BadParamException) escaped into Fast DDS's listener thread and
// terminated the process (tests/faults GarbageOnTheWire). Here any exception makes the sample
// "not deserializable": Fast DDS drops it and the reader goes on. Same type name, same wire
// format: a drop-in for Node::CreateReader<Tolerant<FooPubSubType>>(...). Used by the two
// gateways that face other machines' traffic (operator_gateway, hrp2_gateway).
#include <atomic>
#include <cstdint>
#include <exception>

#include <fastdds/rtps/common/SerializedPayload.h>

namespace pivot::mesh {

// Samples refused by every Tolerant<> type support of this process so far.
inline std::atomic<std::uint64_t>& UndecodableSamples() {
  static std::atomic<std::uint64_t> count{0};
  return count;
}

template <class PubSubT>
class Tolerant : public PubSubT {
 public:
  using type = typename PubSubT::type;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      if (PubSubT::deserialize(payload, data)) return true;
    } catch (...) {
      // Garbage: counted and dropped below.
    }
    UndecodableSamples().fetch_add(1, std::memory_order_relaxed);
    return false;
  }
};

}  // namespace pivot::mesh
