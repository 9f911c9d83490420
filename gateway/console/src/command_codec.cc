#include "pivot/console/command_codec.h"

#include <cstdio>
#include <limits>

#include <nlohmann/json.hpp>

#include "pivot/idl_codec/idl_codec.h"

namespace pivot::console {
namespace {

namespace codec = pivot::idl_codec;
using nlohmann::json;

const codec::Type& TypeOf(const std::string& topic) {
  return codec::ProjectTypes().Get(PublishTypeName(topic));
}

// The canonical JSON of a well-formed sample: decoding the re-encoded bytes gives every member
// with its exact wire value (enums by name, bounds checked twice).
json Canonical(const codec::Type& type, const json& value) {
  codec::EncodeOptions strict;  // no missing, no unknown members, bounds checked
  const std::vector<uint8_t> cdr = codec::Encode(type, value, strict);
  return codec::Decode(type, cdr);
}

double Number(const json& j) {
  // Non-finite numbers arrive as the codec's "NaN"/"Infinity" strings; they are kept so that the
  // operator gateway rejects the goal with its own reason, as it would a DDS goal.
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "NaN") return std::numeric_limits<double>::quiet_NaN();
    if (s == "Infinity") return std::numeric_limits<double>::infinity();
    if (s == "-Infinity") return -std::numeric_limits<double>::infinity();
  }
  return j.get<double>();
}

}  // namespace

const std::vector<std::string>& PublishableTopics() {
  static const std::vector<std::string> topics = {kGoalTopic, kCancelTopic, kEStopTopic};
  return topics;
}

std::string PublishTypeName(const std::string& topic) {
  if (topic == kGoalTopic) return "pivot::api::MoveBoxGoal";
  if (topic == kCancelTopic) return "pivot::api::CancelGoal";
  if (topic == kEStopTopic) return "pivot::safety::EStop";
  throw CommandError("publishing on '" + topic + "' is not allowed (only " + kGoalTopic + ", " +
                     kCancelTopic + ", " + kEStopTopic + ")");
}

Command DecodeCommand(const std::string& topic, const std::string& encoding, const uint8_t* data,
                      size_t size) {
  const codec::Type& type = TypeOf(topic);
  json sample;
  try {
    if (encoding == "cdr") {
      codec::DecodeOptions options;
      options.allow_trailing_bytes = true;  // CDR writers may pad the end to 4 bytes
      sample = Canonical(type, codec::Decode(type, data, size, options));
    } else if (encoding == "json") {
      json value = json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
      if (value.is_discarded()) throw CommandError(topic + ": payload is not valid JSON");
      sample = Canonical(type, value);
    } else {
      throw CommandError(topic + ": unsupported encoding '" + encoding + "' (use cdr or json)");
    }
  } catch (const codec::CdrError& e) {
    throw CommandError(topic + ": not a well-formed " + type.name + ": " + e.what());
  } catch (const CommandError&) {
    throw;
  } catch (const std::exception& e) {
    throw CommandError(topic + ": payload refused: " + e.what());
  }
  try {
    if (topic == kGoalTopic) {
      pivot::api::MoveBoxGoal g;
      g.goal_id(sample.at("goal_id").get<std::string>());
      g.target().x(Number(sample.at("target").at("x")));
      g.target().y(Number(sample.at("target").at("y")));
      g.target().yaw(Number(sample.at("target").at("yaw")));
      g.position_tolerance(Number(sample.at("position_tolerance")));
      g.yaw_tolerance(Number(sample.at("yaw_tolerance")));
      return g;
    }
    if (topic == kCancelTopic) {
      pivot::api::CancelGoal c;
      c.goal_id(sample.at("goal_id").get<std::string>());
      return c;
    }
    pivot::safety::EStop e;
    e.source(sample.at("source").get<std::string>());
    e.engaged(sample.at("engaged").get<bool>());
    e.reason(sample.at("reason").get<std::string>());
    return e;
  } catch (const json::exception& e) {
    // Canonical() produced every member, so this means the IDL and this code disagree.
    throw CommandError(topic + ": sample does not have the expected members: " + e.what());
  }
}

std::string Describe(const Command& command) {
  char buf[512];
  if (const auto* g = std::get_if<pivot::api::MoveBoxGoal>(&command)) {
    std::snprintf(buf, sizeof buf, "goal '%s' -> (%.3f m, %.3f m, %.3f rad)", g->goal_id().c_str(),
                  g->target().x(), g->target().y(), g->target().yaw());
  } else if (const auto* c = std::get_if<pivot::api::CancelGoal>(&command)) {
    std::snprintf(buf, sizeof buf, "cancel '%s'", c->goal_id().c_str());
  } else {
    const auto& e = std::get<pivot::safety::EStop>(command);
    std::snprintf(buf, sizeof buf, "e-stop from '%s' %s", e.source().c_str(),
                  e.engaged() ? "engaged" : "released");
  }
  return buf;
}

}  // namespace pivot::console
