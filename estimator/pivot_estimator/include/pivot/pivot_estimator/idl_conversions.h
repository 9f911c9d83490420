#pragma once
// The thin layer between the IDL messages and the pipeline's plain structs (both directions:
// the process reads states/statuses/plans and writes estimates; test publishers do the reverse).

#include <pivot_idl/control.h>
#include <pivot_idl/estimator.h>
#include <pivot_idl/robot.h>

#include "pivot/pivot_estimator/pipeline.h"

namespace pivot::pivot_estimator {

void FromIdl(const pivot::robot::RobotState& msg, StateInput* out);
void FromIdl(const pivot::control::ControlStatus& msg, StatusInput* out);
void FromIdl(const pivot::control::PivotPlan& msg, PlanInfo* out);
// Grasp offsets as the IDL and the run summary read them: position = contact point minus the
// plan's nominal grasp point (box frame), rotation = the rotation vector of the hand frame
// relative to its nominal grasp frame.
void ToIdl(const EstimateOutput& e, pivot::estimator::ObjectEstimate* out);

// Reverse directions (synthetic publishers in tests). Fields the estimator does not read are
// left as they are in *out.
void ToIdl(const StateInput& s, pivot::robot::RobotState* out);
void ToIdl(const StatusInput& s, pivot::control::ControlStatus* out);
void ToIdl(const PlanInfo& p, pivot::control::PivotPlan* out);

}  // namespace pivot::pivot_estimator
