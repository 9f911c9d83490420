#pragma once
// Scenario -> the messages the `pivot scenario` command sends: the PivotPlan of a `sequence:`
// scenario (pivot/control/plan) and the MoveBoxGoal of each `goals:` item (pivot/api/goal).
//
// Plan content passes through unjudged, as the scenario file layer leaves it (scenario.h): an
// unknown vertex keeps its raw text (a longer text is cut to the field's 16 characters, which can
// never turn it into a valid name), non-finite angles/durations stay non-finite, so the
// controller must refuse the plan with its own reason. Omitted axes are filled as ToPivotSteps
// does: incline -> PaperInclineAxis(vertex) (zeros for an unknown vertex), rotate -> +z.
#include <string>


#include <pivot_idl/control.h>
#include <pivot_idl/operator_api.h>
#include "pivot/scenario/scenario.h"

namespace pivot::scenario {

/// Fills *out with the spec's box, grasp and sequence. False with *why (may be null) when the plan
/// cannot be expressed as a message: more than 64 items, or a plan_id over 64 characters.
bool ToPivotPlan(const ScenarioSpec& spec, const std::string& plan_id,
                 pivot::control::PivotPlan* out, std::string* why);

/// The goal as a MoveBoxGoal (values unchanged: 0 tolerances mean the API defaults). False with
/// *why when goal_id is empty or over 64 characters.
bool ToMoveBoxGoal(const GoalSpec& goal, const std::string& goal_id, pivot::api::MoveBoxGoal* out,
                   std::string* why);

}  // namespace pivot::scenario
