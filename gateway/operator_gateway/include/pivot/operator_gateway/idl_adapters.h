#pragma once
// The operator gateway's thin DDS adapters: generated IDL types (idl/operator_api.idl,
// idl/control.idl) <-> the DDS-free structs of the core. No entities here, only conversions and
// the CDR decoding the fuzz tests exercise.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <pivot_idl/control.h>
#include <pivot_idl/operator_api.h>

#include "pivot/operator_gateway/executive.h"

namespace pivot::operator_gateway {

GoalRequest FromIdl(const pivot::api::MoveBoxGoal& g);
ControlSnapshot FromIdl(const pivot::control::ControlStatus& s);
PlanAnswer FromIdl(const pivot::control::PlanResult& r);

pivot::api::GoalState ToIdl(const GoalUpdate& u);
pivot::api::GoalStatus ToIdl(GoalStatus s);
GoalStatus FromIdl(pivot::api::GoalStatus s);
// The PivotPlan of a request (box, mass, grasp from the model). Throws std::length_error beyond
// 64 items (the plan's sequence bound).
pivot::control::PivotPlan ToIdl(const PlanRequest& r, const GatewayModel& model);
pivot::control::ControlCommand ToIdl(const CommandRequest& c, std::uint64_t seq);

// Fast DDS profiles of the operator API topics (profiles/operator_api.xml): the QoS of
// DESIGN §3 with room for 5000 goal ids (Fast DDS's default resource limits allow 10 instances).
inline constexpr const char* kGoalProfile = "pivot.api.goal";             // goal, cancel
inline constexpr const char* kGoalStateProfile = "pivot.api.goal_state";  // goal_state
// The gateway's box belief (idl/gateway.idl), latched: not part of the operator API.
inline constexpr const char* kBoxBeliefTopic = "pivot/operator/box_belief";
// Where that file is: env PIVOT_OPERATOR_PROFILE, else the source tree's copy.
std::string OperatorProfilePath();
// Validates and loads it into Fast DDS (pivot::mesh::LoadProfiles); call before creating the
// API endpoints. Throws pivot::mesh::MeshError naming the problem.
void LoadOperatorProfiles();

// Floor pose of a box frame given as position [x y z] and quaternion [w x y z].
pg::FloorPose FloorOf(const std::array<double, 3>& position, const std::array<double, 4>& wxyz);

// Decodes a serialized MoveBoxGoal (encapsulation header + CDR body, as on the wire). Nothing
// when the bytes do not decode. Never throws.
std::optional<pivot::api::MoveBoxGoal> DecodeMoveBoxGoal(const std::uint8_t* data, std::size_t size);
// Serializes a goal exactly as the wire does (for tests and seeds).
std::vector<std::uint8_t> EncodeMoveBoxGoal(const pivot::api::MoveBoxGoal& g);

}  // namespace pivot::operator_gateway
