#pragma once
// Scenario files (DESIGN §7): what `pivot scenario FILE.yaml` runs and how it is judged.
//
// A scenario file is one YAML map. Keys (all optional except where stated; an unknown key at any
// level is an error):
//
//   name: text                                default: the file name without directory and .yaml
//   box:
//     size: [dx, dy, dz]     m, > 0           default [0.2, 0.35, 1.2] (paper: depth x, width y, height z)
//     mass: kg, > 0                           default 3
//     pose: [x, y, yaw]      m, m, RADIANS    default [0.38, 0, 0] (world frame, footprint centre)
//     friction: >= 0                          default 0.5 (box-floor)
//     com_offset: [x, y, z]  m                default [0, 0, 0] (CoM minus the geometric centre, box frame)
//   grasp: {height: m > 0, force: N > 0}      default height 0.62, force 25 (f_xd of eq. 2)
//   impedance: {mass: kg > 0, damping: N s/m > 0}   default 10, 300 (eq. 1)
//   sequence:                                 explicit pivot steps, in order; or
//     - {type: incline|rotate, axis: [x, y, z], angle_deg, duration, vertex: near_right|near_left|far_right|far_left}
//     - {type: step, distance, duration}      (duration optional, 0 = the stepper's own timing)
//   goals:                                    goals sent over pivot/api/goal in order; not with `sequence`
//     - {target: [x, y, yaw], position_tolerance, yaw_tolerance}   yaw in RADIANS; tolerances 0 = API default
//   mode: lockstep|realtime                   default lockstep
//   time_limit: sim seconds > 0               default 60
//   noise: {force_std: N >= 0}                default 0.5 (wrist/ankle force sensor noise)
//   expect: {summary.path: bound, ...}        see expectations.h
//
// Two layers check a scenario. This file layer checks syntax and types: numbers are numbers (a
// quoted "1.0" is text, not a number), lists have the right length, keys are known, `type` and
// `mode` are one of their spellings, the box/grasp/impedance/time/noise values are finite and in
// range (the simulator could not be built otherwise), and every `expect` path is a field the run
// summary can have. It deliberately does NOT judge the plan: a sequence item with a non-finite
// angle (.nan, .inf), an unknown vertex name (kept as the raw text), a negative duration or an
// angle beyond reach loads, and so does a goal with a non-finite target or a negative tolerance,
// so that the plan / goal reaches the controller / operator gateway, which must refuse it with a
// reason (the "malformed plan" and "bad goal" scenarios depend on it). Axes may be omitted:
// incline uses the paper's axis for its vertex (PaperInclineAxis), rotate uses +z.
//
// Every error is a ScenarioError whose what() reads "<file>:<line>:<col>: <key path>: <problem>"
// (line and column 1-based, from yaml-cpp's Mark), e.g.
//   "scenes/a.yaml:4:9: box.size: expected a list of 3 numbers, got 2 items".

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pivot/pivot_geometry/pivot_motion.h"

namespace pivot::scenario {

/// Every failure to load or parse a scenario. what() starts with "file:line:col:".
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(const std::string& file, int line, int column, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }      ///< 1-based; 0 when not known (e.g. file missing)
  int column() const { return column_; }  ///< 1-based; 0 when not known
  const std::string& message() const { return message_; }  ///< without the location prefix

 private:
  std::string file_;
  int line_, column_;
  std::string message_;
};

/// Where a YAML node was: "file:line:col" (1-based), kept so later layers can point at it.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string ToString() const;
};

struct BoxSpec {
  std::array<double, 3> size{{0.2, 0.35, 1.2}};   ///< depth x, width y, height z [m]
  double mass = 3.0;                               ///< [kg]
  std::array<double, 3> pose{{0.38, 0.0, 0.0}};   ///< x, y [m], yaw [rad], world frame
  double friction = 0.5;                           ///< box-floor Coulomb coefficient
  std::array<double, 3> com_offset{{0.0, 0.0, 0.0}};  ///< CoM minus geometric centre, box frame [m]
};

struct GraspSpec {
  double height = 0.62;  ///< contact height above the bottom face [m]
  double force = 25.0;   ///< desired squeeze f_xd [N]
};

struct ImpedanceSpec {
  double mass = 10.0;      ///< m of eq. (1) [kg]
  double damping = 300.0;  ///< c of eq. (1) [N s/m]
};

/// One `sequence:` item, as written (numbers only type-checked, see the file comment).
struct SequenceItem {
  enum class Type { kIncline, kRotate, kStep };
  Type type = Type::kStep;
  /// incline/rotate: resting-box-frame axis as given; empty when omitted (see ToPivotSteps).
  std::optional<std::array<double, 3>> axis;
  double angle_deg = 0.0;   ///< incline/rotate (required there)
  double duration_s = 0.0;  ///< incline/rotate: required; step: optional, 0 = stepper's timing
  std::string vertex;       ///< incline/rotate (required there): raw text, may be unknown
  double distance_m = 0.0;  ///< step (required there): forward [m]
  SourceLocation where;     ///< the item's map in the file
};
const char* SequenceItemTypeName(SequenceItem::Type t);  ///< "incline", "rotate", "step"

/// One `goals:` item (a MoveBoxGoal without its id).
struct GoalSpec {
  std::array<double, 3> target{{0.0, 0.0, 0.0}};  ///< x, y [m], yaw [rad], world frame (required)
  double position_tolerance = 0.0;  ///< [m]; 0 means the API default 0.02
  double yaw_tolerance = 0.0;       ///< [rad]; 0 means the API default 0.05
  /// [s] of sim time; > 0: sent then, while the goal before it still runs, so that it preempts
  /// it (DESIGN §3: the earlier goal ends CANCELED). 0 (default): sent once the one before ended.
  double preempt_at = 0.0;
  SourceLocation where;
};

enum class Mode { kLockstep, kRealtime };
const char* ModeName(Mode m);  ///< "lockstep", "realtime"

/// A parsed `expect:` path: dotted keys with optional [i] indices, e.g. "goals[0].status".
struct PathElement {
  std::string key;  ///< empty for an index element
  int index = -1;   ///< >= 0 for an index element
};

/// One `expect:` entry: the summary value at `path` must satisfy the bound.
struct Expectation {
  std::string path;                  ///< as written, e.g. "box.error_vs_plan[0]"
  std::vector<PathElement> elements;  ///< parsed path
  /// Scalar bound: the actual value must equal it (bool, string: exactly; number: within
  /// 1e-9 * max(1, |expected|)). Null when the bound is a range.
  nlohmann::json equals;
  std::optional<double> min;      ///< actual >= min
  std::optional<double> max;      ///< actual <= max
  std::optional<double> abs_max;  ///< |actual| <= abs_max
  SourceLocation where;
  /// The bound in words: "== true", "== \"SUCCEEDED\"", "min 0.05, max 0.1", "abs_max 0.01".
  std::string BoundText() const;
};

struct ScenarioSpec {
  std::string name;
  std::string source;  ///< file path (or the name given to ParseScenario)
  BoxSpec box;
  GraspSpec grasp;
  ImpedanceSpec impedance;
  bool has_sequence = false;  ///< a `sequence:` key was given (possibly an empty list)
  std::vector<SequenceItem> sequence;
  bool has_goals = false;     ///< a `goals:` key was given
  std::vector<GoalSpec> goals;
  Mode mode = Mode::kLockstep;
  double time_limit_s = 60.0;  ///< sim seconds
  double force_std = 0.5;      ///< noise.force_std [N]
  std::vector<Expectation> expect;  ///< in file order
};

/// Reads and parses a scenario file. Throws ScenarioError (unreadable file: line 0, col 0).
/// The default name is the file's base name without ".yaml"/".yml".
ScenarioSpec LoadScenario(const std::string& path);

/// Parses scenario text; `source_name` is used in error messages and as the default name.
ScenarioSpec ParseScenario(const std::string& text, const std::string& source_name);

/// Parses an expect path ("a.b[2].c"). Throws ScenarioError at `where` when it is malformed or
/// is not a field the run summary can have (IsSummaryPath in summary.h).
std::vector<PathElement> ParseSummaryPath(const std::string& path, const SourceLocation& where);

/// The sequence as pivot geometry steps (angles in radians, axes in the resting box frame).
/// Omitted axes: incline -> PaperInclineAxis(vertex), rotate -> +z. Numbers pass through
/// unchecked (PredictSequence / the controller judge them). Returns an empty vector and sets
/// *why (may be null) when an item cannot be expressed: an unknown vertex name
/// ("sequence[2].vertex: unknown vertex 'middle' (expected near_right, near_left, far_right or
/// far_left)"); *why is cleared on success. An empty sequence gives an empty vector, why empty.
std::vector<pivot_geometry::PivotStep> ToPivotSteps(const ScenarioSpec& spec, std::string* why);

}  // namespace pivot::scenario
