#pragma once
// The Foxglove WebSocket protocol, subprotocol "foxglove.websocket.v1", as its public
// specification (github.com/foxglove/ws-protocol, docs/spec.md) describes it: the messages this
// server sends and the client requests it understands, with no networking in here.
//
// Server -> client: JSON text frames serverInfo, status, advertise, unadvertise; binary frames
// "message data" = opcode 0x01, uint32 subscription id, uint64 timestamp [ns], payload (all
// integers little-endian).
// Client -> server: JSON text frames subscribe, unsubscribe, advertise (client channels for
// publishing), unadvertise; binary frames "client message data" = opcode 0x01, uint32 client
// channel id, payload.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace pivot::console {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

/// A request a client got wrong; what() is a sentence meant for the client's status display.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A server channel (one DDS topic).
struct ChannelInfo {
  uint32_t id = 0;
  std::string topic;
  std::string encoding;         ///< "cdr" (or "json" for the console page)
  std::string schema_name;      ///< fully qualified IDL type name
  std::string schema;           ///< self-contained IDL text
  std::string schema_encoding;  ///< "omgidl"
};

enum class StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };

std::string ServerInfoJson(const std::string& name, const std::vector<std::string>& capabilities,
                           const std::vector<std::string>& supported_encodings,
                           const std::string& session_id);
std::string AdvertiseJson(const std::vector<ChannelInfo>& channels);
std::string UnadvertiseJson(const std::vector<uint32_t>& channel_ids);
std::string StatusJson(StatusLevel level, const std::string& message);

/// Binary "message data" frame: opcode 0x01, subscription id, timestamp, payload.
std::string MessageDataFrame(uint32_t subscription_id, uint64_t timestamp_ns, const uint8_t* payload,
                             size_t size);

// ---- client requests ----

struct SubscribeRequest {
  /// (subscription id, channel id) pairs.
  std::vector<std::pair<uint32_t, uint32_t>> subscriptions;
};
struct UnsubscribeRequest {
  std::vector<uint32_t> subscription_ids;
};
struct ClientChannel {
  uint32_t id = 0;
  std::string topic;
  std::string encoding;
  std::string schema_name;  ///< may be empty
};
struct ClientAdvertiseRequest {
  std::vector<ClientChannel> channels;
};
struct ClientUnadvertiseRequest {
  std::vector<uint32_t> channel_ids;
};
using ClientRequest =
    std::variant<SubscribeRequest, UnsubscribeRequest, ClientAdvertiseRequest, ClientUnadvertiseRequest>;

/// Parses a client text frame. Throws ProtocolError for text that is not JSON, is not an
/// object with a string "op", names an operation this server does not support (parameters,
/// services, connection graph, assets), or has a field missing or of the wrong kind (ids must
/// be integers in [0, 2^32)).
ClientRequest ParseClientText(std::string_view text);

/// A client binary frame "client message data"; `payload` points into the frame.
struct ClientMessageData {
  uint32_t channel_id = 0;
  const uint8_t* payload = nullptr;
  size_t size = 0;
};

/// Parses a client binary frame. Throws ProtocolError for an empty frame, an opcode other than
/// 0x01, or a frame too short for its header.
ClientMessageData ParseClientBinary(const uint8_t* data, size_t size);

}  // namespace pivot::console
