#include "pivot/scenario/expectations.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace pivot::scenario {

namespace {

std::string Text(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

ExpectationResult Check(const Expectation& e, const nlohmann::json& summary) {
  ExpectationResult r;
  r.path = e.path;
  r.bound = e.BoundText();
  const nlohmann::json* v = FindSummaryValue(summary, e.elements);
  r.actual = v ? v->dump() : "null";
  if (!v || v->is_null()) {
    r.reason = "no value in the summary (not measured in this run)";
    return r;
  }
  if (!e.equals.is_null()) {
    if (e.equals.is_boolean()) {
      r.ok = v->is_boolean() && v->get<bool>() == e.equals.get<bool>();
    } else if (e.equals.is_number()) {
      const double want = e.equals.get<double>();
      r.ok = v->is_number() && std::abs(v->get<double>() - want) <= 1e-9 * std::max(1.0, std::abs(want));
    } else {
      r.ok = v->is_string() && v->get<std::string>() == e.equals.get<std::string>();
    }
    if (!r.ok) r.reason = "expected " + e.equals.dump() + ", got " + r.actual;
    return r;
  }
  if (!v->is_number()) {
    r.reason = "a range needs a number, got " + r.actual;
    return r;
  }
  const double x = v->get<double>();
  r.ok = true;
  if (e.min && !(x >= *e.min)) {
    r.ok = false;
    r.reason = r.actual + " is below min " + Text(*e.min);
  } else if (e.max && !(x <= *e.max)) {
    r.ok = false;
    r.reason = r.actual + " is above max " + Text(*e.max);
  } else if (e.abs_max && !(std::abs(x) <= *e.abs_max)) {
    r.ok = false;
    r.reason = "|" + r.actual + "| is above abs_max " + Text(*e.abs_max);
  }
  return r;
}

}  // namespace

const nlohmann::json* FindSummaryValue(const nlohmann::json& summary,
                                       const std::vector<PathElement>& elements) {
  const nlohmann::json* cur = &summary;
  for (const PathElement& e : elements) {
    if (e.index >= 0) {
      if (!cur->is_array() || static_cast<size_t>(e.index) >= cur->size()) return nullptr;
      cur = &(*cur)[static_cast<size_t>(e.index)];
    } else {
      if (!cur->is_object()) return nullptr;
      const auto it = cur->find(e.key);
      if (it == cur->end()) return nullptr;
      cur = &*it;
    }
  }
  return cur;
}

std::vector<ExpectationResult> CheckExpectations(const ScenarioSpec& spec,
                                                 const nlohmann::json& summary) {
  std::vector<ExpectationResult> out;
  out.reserve(spec.expect.size());
  for (const Expectation& e : spec.expect) out.push_back(Check(e, summary));
  return out;
}

bool FinishSummary(nlohmann::json* summary, const std::vector<ExpectationResult>& results) {
  bool ok = true;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& r : results) {
    ok = ok && r.ok;
    list.push_back({{"path", r.path}, {"bound", r.bound}, {"actual", r.actual}, {"ok", r.ok},
                    {"reason", r.reason}});
  }
  (*summary)["ok"] = ok;
  (*summary)["expectations"] = list;
  return ok;
}

}  // namespace pivot::scenario
