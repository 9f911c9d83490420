#pragma once
// Fault injection for tests (tests/faults PacketLoss): registers Fast DDS's test transport
// (test_UDPv4TransportDescriptor, UDP that drops a share of the DATA submessages it sends) under
// the transport id kLossyTransportId. Fast DDS 2.9's XML has no element for the test transport,
// so a profile can only name it by id: a participant profile with
//   <userTransports><transport_id>pivot_test_lossy_udp</transport_id></userTransports>
//   <useBuiltinTransports>false</useBuiltinTransports>
// uses it, provided this ran BEFORE the profile file was parsed (the parser resolves transport
// ids as it reads). Not for production: the drop is the point.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

namespace pivot::mesh {

inline constexpr const char* kLossyTransportId = "pivot_test_lossy_udp";

// `percent` of the DATA submessages this process sends are dropped (0-100). Throws
// std::invalid_argument outside that range.
inline void RegisterLossyTransport(int percent) {
  if (percent < 0 || percent > 100) {
    throw std::invalid_argument("--test-drop-data must be a percentage 0-100, not " + std::to_string(percent));
  }
  auto descriptor = std::make_shared<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
  descriptor->dropDataMessagesPercentage = static_cast<std::uint8_t>(percent);
  eprosima::fastrtps::xmlparser::XMLProfileManager::insertTransportById(kLossyTransportId, descriptor);
}

}  // namespace pivot::mesh
