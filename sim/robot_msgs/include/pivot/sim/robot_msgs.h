// Conversions between the plain robot I/O types (pivot/sim/robot_backend.h) and their IDL
// messages (idl/robot.idl). One place, so the gateway, the replay backend and the controller
// agree field by field. Allocation-free except GroundTruth's contact sequence (resized).
#pragma once

#include <pivot_idl/robot.h>

#include "pivot/sim/robot_backend.h"

namespace pivot {
namespace sim {

void ToIdl(const RobotSample& s, pivot::robot::RobotState* out);
void FromIdl(const pivot::robot::RobotState& s, RobotSample* out);
void ToIdl(const TruthSample& t, pivot::robot::GroundTruth* out);
void ToIdl(const Pose& p, pivot::robot::Pose3D* out);

}  // namespace sim
}  // namespace pivot
