#include "pivot/console/protocol.h"

#include <cstring>

#include <nlohmann/json.hpp>

namespace pivot::console {
namespace {

using nlohmann::json;

void PutLe(std::string* out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

// Field access with errors that name the operation and the field, so a person reading the
// status line in Foxglove knows which part of their request was wrong.
const json& Field(const json& object, const char* name, const std::string& where) {
  auto it = object.find(name);
  if (it == object.end()) throw ProtocolError(where + ": missing field \"" + name + "\"");
  return *it;
}

uint32_t Id(const json& value, const std::string& where) {
  if (!value.is_number_integer() && !value.is_number_unsigned()) {
    throw ProtocolError(where + " must be an integer, got " + value.dump());
  }
  if (value.is_number_unsigned()) {
    const auto v = value.get<uint64_t>();
    if (v > 0xffffffffULL) throw ProtocolError(where + " is out of range: " + value.dump());
    return static_cast<uint32_t>(v);
  }
  const auto v = value.get<int64_t>();
  if (v < 0 || v > 0xffffffffLL) throw ProtocolError(where + " is out of range: " + value.dump());
  return static_cast<uint32_t>(v);
}

const json& Array(const json& object, const char* name, const std::string& op) {
  const json& v = Field(object, name, op);
  if (!v.is_array()) throw ProtocolError(op + ": \"" + name + "\" must be an array");
  return v;
}

std::vector<uint32_t> IdArray(const json& object, const char* name, const std::string& op) {
  std::vector<uint32_t> out;
  const json& a = Array(object, name, op);
  for (size_t i = 0; i < a.size(); ++i) {
    out.push_back(Id(a[i], op + ": " + name + "[" + std::to_string(i) + "]"));
  }
  return out;
}

std::string String(const json& object, const char* name, const std::string& where, bool required) {
  auto it = object.find(name);
  if (it == object.end()) {
    if (required) throw ProtocolError(where + ": missing field \"" + name + "\"");
    return {};
  }
  if (!it->is_string()) throw ProtocolError(where + ": \"" + name + "\" must be a string");
  return it->get<std::string>();
}

}  // namespace

std::string ServerInfoJson(const std::string& name, const std::vector<std::string>& capabilities,
                           const std::vector<std::string>& supported_encodings,
                           const std::string& session_id) {
  json j = {{"op", "serverInfo"},
            {"name", name},
            {"capabilities", capabilities},
            {"supportedEncodings", supported_encodings},
            {"metadata", json::object()},
            {"sessionId", session_id}};
  return j.dump();
}

std::string AdvertiseJson(const std::vector<ChannelInfo>& channels) {
  json list = json::array();
  for (const auto& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string UnadvertiseJson(const std::vector<uint32_t>& channel_ids) {
  return json{{"op", "unadvertise"}, {"channelIds", channel_ids}}.dump();
}

std::string StatusJson(StatusLevel level, const std::string& message) {
  // error_handler_t::replace: a message quoting a client's bad bytes must still serialize.
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

std::string MessageDataFrame(uint32_t subscription_id, uint64_t timestamp_ns, const uint8_t* payload,
                             size_t size) {
  std::string out;
  out.reserve(13 + size);
  out.push_back(static_cast<char>(0x01));
  PutLe(&out, subscription_id, 4);
  PutLe(&out, timestamp_ns, 8);
  out.append(reinterpret_cast<const char*>(payload), size);
  return out;
}

ClientRequest ParseClientText(std::string_view text) {
  json j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw ProtocolError("malformed JSON: the text frame does not parse");
  if (!j.is_object()) throw ProtocolError("a request must be a JSON object with an \"op\" field");
  const std::string op = String(j, "op", "request", true);
  if (op == "subscribe") {
    SubscribeRequest r;
    const json& subs = Array(j, "subscriptions", op);
    for (size_t i = 0; i < subs.size(); ++i) {
      const std::string where = "subscribe: subscriptions[" + std::to_string(i) + "]";
      if (!subs[i].is_object()) throw ProtocolError(where + " must be an object");
      r.subscriptions.emplace_back(Id(Field(subs[i], "id", where), where + ".id"),
                                   Id(Field(subs[i], "channelId", where), where + ".channelId"));
    }
    return r;
  }
  if (op == "unsubscribe") return UnsubscribeRequest{IdArray(j, "subscriptionIds", op)};
  if (op == "advertise") {
    ClientAdvertiseRequest r;
    const json& chans = Array(j, "channels", op);
    for (size_t i = 0; i < chans.size(); ++i) {
      const std::string where = "advertise: channels[" + std::to_string(i) + "]";
      if (!chans[i].is_object()) throw ProtocolError(where + " must be an object");
      ClientChannel c;
      c.id = Id(Field(chans[i], "id", where), where + ".id");
      c.topic = String(chans[i], "topic", where, true);
      c.encoding = String(chans[i], "encoding", where, true);
      c.schema_name = String(chans[i], "schemaName", where, false);
      r.channels.push_back(std::move(c));
    }
    return r;
  }
  if (op == "unadvertise") return ClientUnadvertiseRequest{IdArray(j, "channelIds", op)};
  throw ProtocolError("unsupported operation \"" + op +
                      "\" (this server supports subscribe, unsubscribe, advertise, unadvertise)");
}

ClientMessageData ParseClientBinary(const uint8_t* data, size_t size) {
  if (size == 0) throw ProtocolError("empty binary frame");
  if (data[0] != 0x01) {
    throw ProtocolError("unsupported binary opcode " + std::to_string(data[0]) +
                        " (only 0x01 client message data)");
  }
  if (size < 5) throw ProtocolError("client message data frame shorter than its 5-byte header");
  ClientMessageData m;
  m.channel_id = static_cast<uint32_t>(data[1]) | (static_cast<uint32_t>(data[2]) << 8) |
                 (static_cast<uint32_t>(data[3]) << 16) | (static_cast<uint32_t>(data[4]) << 24);
  m.payload = data + 5;
  m.size = size - 5;
  return m;
}

}  // namespace pivot::console
