#pragma once
// Checking a scenario's `expect:` bounds against its run summary.
//
// In the scenario file, `expect:` maps a summary path to a bound:
//   expect:
//     fell: false                          # scalar: must equal (bool, number, string)
//     goals[0].status: SUCCEEDED
//     box.error_vs_plan[0]: {abs_max: 0.01}
//     contact_force.right.settle_time_s: {min: 0.1, max: 1.0}
// A map bound may hold any of min, max, abs_max (numbers; the actual value must be a number and
// satisfy all of them). Paths are validated against SummaryPaths() when the file is loaded.
// A missing or null actual value fails every bound.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pivot/scenario/scenario.h"

namespace pivot::scenario {

struct ExpectationResult {
  std::string path;    ///< as written in the scenario
  std::string bound;   ///< Expectation::BoundText()
  std::string actual;  ///< the summary value as JSON text ("null" when missing)
  bool ok = false;
  std::string reason;  ///< why it failed, in words; empty when ok
};

/// Looks up `elements` in `summary`; returns nullptr when any step of the path is missing.
const nlohmann::json* FindSummaryValue(const nlohmann::json& summary,
                                       const std::vector<PathElement>& elements);

/// One result per spec.expect entry, in order.
std::vector<ExpectationResult> CheckExpectations(const ScenarioSpec& spec,
                                                 const nlohmann::json& summary);

/// Sets summary["ok"] = every result ok (true when there are none) and summary["expectations"]
/// = [{path, bound, actual, ok, reason}, ...]. Returns the ok value.
bool FinishSummary(nlohmann::json* summary, const std::vector<ExpectationResult>& results);

}  // namespace pivot::scenario
