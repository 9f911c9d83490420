#pragma once
// What a console client may publish, and how its payload becomes a real DDS sample.
//
// Only three topics take client publishing: pivot/api/goal (MoveBoxGoal), pivot/api/cancel
// (CancelGoal) and pivot/safety/estop (EStop, for the page's E-stop button). A payload is
// accepted in the client channel's encoding, "cdr" (XCDR1 with encapsulation header, as
// @foxglove/omgidl-serialization writes it) or "json" (the idl_codec JSON mapping), and must be
// a well-formed sample of the topic's IDL type: every member present, no unknown member, the
// right kinds, string bounds kept. Whether the goal makes sense (finite numbers, reachable
// target, unique id) is decided by the operator gateway, the same validation every DDS goal
// gets; this layer only makes sure what it writes is exactly one sample of the right type.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <pivot_idl/operator_api.h>
#include <pivot_idl/safety.h>

namespace pivot::console {

/// A payload that is not a well-formed sample; what() names the topic, member and problem.
class CommandError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr const char* kGoalTopic = "pivot/api/goal";
inline constexpr const char* kCancelTopic = "pivot/api/cancel";
inline constexpr const char* kEStopTopic = "pivot/safety/estop";

/// The topics clients may publish on.
const std::vector<std::string>& PublishableTopics();
/// The DDS type name of a publishable topic; throws CommandError for any other topic.
std::string PublishTypeName(const std::string& topic);

using Command = std::variant<pivot::api::MoveBoxGoal, pivot::api::CancelGoal, pivot::safety::EStop>;

/// Decodes and checks one client payload for `topic` in `encoding` ("cdr" or "json").
/// Throws CommandError (unknown topic or encoding, malformed payload) and never anything else.
Command DecodeCommand(const std::string& topic, const std::string& encoding, const uint8_t* data,
                      size_t size);

/// One line for logs: "goal 'g1' -> (1.2, 0.3, 0.1 rad)".
std::string Describe(const Command& command);

}  // namespace pivot::console
