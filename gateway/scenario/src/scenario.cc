#include "pivot/scenario/scenario.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "pivot/scenario/summary.h"

namespace pivot::scenario {

namespace {

std::string Located(const std::string& file, int line, int column, const std::string& message) {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message;
}

std::string BaseName(const std::string& path) {
  std::string base = path.substr(path.find_last_of('/') == std::string::npos
                                     ? 0
                                     : path.find_last_of('/') + 1);
  for (const char* ext : {".yaml", ".yml"}) {
    const std::string e(ext);
    if (base.size() > e.size() && base.compare(base.size() - e.size(), e.size(), e) == 0) {
      return base.substr(0, base.size() - e.size());
    }
  }
  return base;
}

std::string JoinKeys(const std::vector<std::string>& keys, const char* last = " or ") {
  std::string s;
  for (size_t i = 0; i < keys.size(); ++i) {
    if (i > 0) s += (i + 1 == keys.size()) ? last : ", ";
    s += keys[i];
  }
  return s;
}

// Parsing context: the file name for messages and the helpers that check one node.
class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  SourceLocation Where(const YAML::Node& node) const {
    const YAML::Mark m = node.Mark();
    SourceLocation loc;
    loc.file = source_;
    // yaml-cpp marks are 0-based; a node without a mark (-1) points at the start of the file.
    loc.line = m.line >= 0 ? m.line + 1 : 1;
    loc.column = m.column >= 0 ? m.column + 1 : 1;
    return loc;
  }

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key,
                         const std::string& problem) const {
    const SourceLocation loc = Where(node);
    throw ScenarioError(source_, loc.line, loc.column, key.empty() ? problem : key + ": " + problem);
  }

  static std::string Describe(const YAML::Node& node) {
    if (!node.IsDefined() || node.IsNull()) return "nothing (null)";
    if (node.IsSequence()) return "a list of " + std::to_string(node.size()) + " items";
    if (node.IsMap()) return "a map";
    if (node.Tag() == "!") return "the text \"" + node.Scalar() + "\"";
    return "'" + node.Scalar() + "'";
  }

  // Checks a map's keys: each known, none twice. Returns the keys in file order.
  void CheckMap(const YAML::Node& node, const std::string& key,
                const std::vector<std::string>& allowed) const {
    if (!node.IsMap()) Fail(node, key, "expected a map, got " + Describe(node));
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string name = ScalarKey(it->first, key);
      const std::string full = key.empty() ? name : key + "." + name;
      bool known = false;
      for (const auto& a : allowed) known = known || a == name;
      if (!known) Fail(it->first, full, "unknown key (expected " + JoinKeys(allowed) + ")");
      if (!seen.insert(name).second) Fail(it->first, full, "key given twice");
    }
  }

  std::string ScalarKey(const YAML::Node& k, const std::string& parent) const {
    if (!k.IsScalar()) Fail(k, parent, "map keys must be plain names, got " + Describe(k));
    return k.Scalar();
  }

  double Number(const YAML::Node& node, const std::string& key) const {
    double v = 0.0;
    if (!node.IsScalar() || node.Tag() == "!" || !YAML::convert<double>::decode(node, v)) {
      Fail(node, key, "expected a number, got " + Describe(node));
    }
    return v;
  }

  // A finite number satisfying `lo` (strict or not); `what` describes the range in messages.
  double Bounded(const YAML::Node& node, const std::string& key, double lo, bool strict,
                 const char* what) const {
    const double v = Number(node, key);
    if (!std::isfinite(v) || (strict ? !(v > lo) : !(v >= lo))) {
      Fail(node, key, std::string("expected ") + what + ", got " + node.Scalar());
    }
    return v;
  }

  double Finite(const YAML::Node& node, const std::string& key) const {
    const double v = Number(node, key);
    if (!std::isfinite(v)) Fail(node, key, "expected a finite number, got " + node.Scalar());
    return v;
  }

  std::array<double, 3> Vec3(const YAML::Node& node, const std::string& key, bool finite) const {
    if (!node.IsSequence() || node.size() != 3) {
      Fail(node, key, "expected a list of 3 numbers, got " + Describe(node));
    }
    std::array<double, 3> v{};
    for (size_t i = 0; i < 3; ++i) {
      const std::string k = key + "[" + std::to_string(i) + "]";
      v[i] = finite ? Finite(node[i], k) : Number(node[i], k);
    }
    return v;
  }

  std::string Text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) Fail(node, key, "expected a text value, got " + Describe(node));
    return node.Scalar();
  }

  bool Bool(const YAML::Node& node, const std::string& key) const {
    bool b = false;
    if (!node.IsScalar() || node.Tag() == "!" || !YAML::convert<bool>::decode(node, b)) {
      Fail(node, key, "expected true or false, got " + Describe(node));
    }
    return b;
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

void ParseBox(const Parser& p, const YAML::Node& node, BoxSpec* box) {
  p.CheckMap(node, "box", {"size", "mass", "pose", "friction", "com_offset"});
  if (const auto n = node["size"]) {
    if (!n.IsSequence() || n.size() != 3) {
      p.Fail(n, "box.size", "expected a list of 3 numbers, got " + Parser::Describe(n));
    }
    for (size_t i = 0; i < 3; ++i) {
      box->size[i] = p.Bounded(n[i], "box.size[" + std::to_string(i) + "]", 0.0, true,
                               "a positive size in metres");
    }
  }
  if (const auto n = node["mass"]) box->mass = p.Bounded(n, "box.mass", 0.0, true, "a positive mass in kg");
  if (const auto n = node["pose"]) box->pose = p.Vec3(n, "box.pose", true);
  if (const auto n = node["friction"]) {
    box->friction = p.Bounded(n, "box.friction", 0.0, false, "a friction coefficient >= 0");
  }
  if (const auto n = node["com_offset"]) box->com_offset = p.Vec3(n, "box.com_offset", true);
}

SequenceItem ParseSequenceItem(const Parser& p, const YAML::Node& node, const std::string& key) {
  SequenceItem item;
  item.where = p.Where(node);
  if (!node.IsMap()) p.Fail(node, key, "expected a map {type: ...}, got " + Parser::Describe(node));
  const auto type = node["type"];
  if (!type) p.Fail(node, key, "missing key 'type' (incline, rotate or step)");
  const std::string t = p.Text(type, key + ".type");
  std::vector<std::string> required;
  if (t == "incline" || t == "rotate") {
    item.type = t == "incline" ? SequenceItem::Type::kIncline : SequenceItem::Type::kRotate;
    p.CheckMap(node, key, {"type", "axis", "angle_deg", "duration", "vertex"});
    required = {"angle_deg", "duration", "vertex"};
  } else if (t == "step") {
    item.type = SequenceItem::Type::kStep;
    p.CheckMap(node, key, {"type", "distance", "duration"});
    required = {"distance"};
  } else {
    p.Fail(type, key + ".type", "unknown type '" + t + "' (expected incline, rotate or step)");
  }
  for (const auto& r : required) {
    if (!node[r]) p.Fail(node, key, "missing key '" + r + "' (" + t + " needs " + JoinKeys(required, " and ") + ")");
  }
  // Plan content is only type-checked: the controller must see and refuse bad values itself.
  if (const auto n = node["axis"]) item.axis = p.Vec3(n, key + ".axis", false);
  if (const auto n = node["angle_deg"]) item.angle_deg = p.Number(n, key + ".angle_deg");
  if (const auto n = node["duration"]) item.duration_s = p.Number(n, key + ".duration");
  if (const auto n = node["vertex"]) item.vertex = p.Text(n, key + ".vertex");
  if (const auto n = node["distance"]) item.distance_m = p.Number(n, key + ".distance");
  return item;
}

GoalSpec ParseGoal(const Parser& p, const YAML::Node& node, const std::string& key) {
  GoalSpec goal;
  goal.where = p.Where(node);
  p.CheckMap(node, key, {"target", "position_tolerance", "yaw_tolerance", "preempt_at"});
  const auto target = node["target"];
  if (!target) p.Fail(node, key, "missing key 'target' ([x, y, yaw], yaw in radians)");
  // Goal values are only type-checked: the operator gateway must reject bad goals itself.
  goal.target = p.Vec3(target, key + ".target", false);
  if (const auto n = node["position_tolerance"]) {
    goal.position_tolerance = p.Number(n, key + ".position_tolerance");
  }
  if (const auto n = node["yaw_tolerance"]) goal.yaw_tolerance = p.Number(n, key + ".yaw_tolerance");
  if (const auto n = node["preempt_at"]) {
    goal.preempt_at = p.Number(n, key + ".preempt_at");
    if (!(goal.preempt_at > 0.0)) p.Fail(n, key + ".preempt_at", "must be a sim time > 0 s");
  }
  return goal;
}

Expectation ParseExpectation(const Parser& p, const YAML::Node& key_node, const YAML::Node& value) {
  Expectation e;
  e.path = p.ScalarKey(key_node, "expect");
  e.where = p.Where(key_node);
  const std::string key = "expect." + e.path;
  e.elements = ParseSummaryPath(e.path, e.where);
  if (value.IsMap()) {
    p.CheckMap(value, key, {"min", "max", "abs_max"});
    if (value.size() == 0) p.Fail(value, key, "empty bound (give min, max or abs_max)");
    if (const auto n = value["min"]) e.min = p.Finite(n, key + ".min");
    if (const auto n = value["max"]) e.max = p.Finite(n, key + ".max");
    if (const auto n = value["abs_max"]) {
      e.abs_max = p.Bounded(n, key + ".abs_max", 0.0, false, "a bound >= 0");
    }
    if (e.min && e.max && *e.min > *e.max) {
      p.Fail(value, key, "min " + value["min"].Scalar() + " is above max " + value["max"].Scalar());
    }
  } else if (value.IsScalar()) {
    double d = 0.0;
    bool b = false;
    if (value.Tag() == "!") {
      e.equals = value.Scalar();
    } else if (YAML::convert<bool>::decode(value, b) && !YAML::convert<double>::decode(value, d)) {
      e.equals = b;
    } else if (YAML::convert<double>::decode(value, d)) {
      if (!std::isfinite(d)) p.Fail(value, key, "expected a finite number, got " + value.Scalar());
      e.equals = d;
    } else {
      e.equals = value.Scalar();
    }
  } else {
    p.Fail(value, key,
           "expected a value to equal or a map {min, max, abs_max}, got " + Parser::Describe(value));
  }
  return e;
}

std::string FormatNumber(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

}  // namespace

ScenarioError::ScenarioError(const std::string& file, int line, int column,
                             const std::string& message)
    : std::runtime_error(Located(file, line, column, message)),
      file_(file),
      line_(line),
      column_(column),
      message_(message) {}

std::string SourceLocation::ToString() const {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

const char* SequenceItemTypeName(SequenceItem::Type t) {
  switch (t) {
    case SequenceItem::Type::kIncline: return "incline";
    case SequenceItem::Type::kRotate: return "rotate";
    case SequenceItem::Type::kStep: return "step";
  }
  return "?";
}

const char* ModeName(Mode m) { return m == Mode::kRealtime ? "realtime" : "lockstep"; }

std::string Expectation::BoundText() const {
  if (!equals.is_null()) {
    if (equals.is_number()) return "== " + FormatNumber(equals.get<double>());
    return "== " + equals.dump();
  }
  std::string s;
  auto add = [&s](const char* name, const std::optional<double>& v) {
    if (!v) return;
    if (!s.empty()) s += ", ";
    s += std::string(name) + " " + FormatNumber(*v);
  };
  add("min", min);
  add("max", max);
  add("abs_max", abs_max);
  return s;
}

std::vector<PathElement> ParseSummaryPath(const std::string& path, const SourceLocation& where) {
  auto fail = [&](const std::string& problem) -> void {
    throw ScenarioError(where.file, where.line, where.column, "expect." + path + ": " + problem);
  };
  std::vector<PathElement> out;
  size_t i = 0;
  bool need_key = true;
  while (i < path.size()) {
    const char c = path[i];
    if (c == '[') {
      if (out.empty()) fail("an index must follow a key");
      const size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) fail("malformed index (write name[0])");
      const std::string digits = path.substr(i + 1, close - i - 1);
      for (char d : digits) {
        if (d < '0' || d > '9') fail("index '" + digits + "' is not a non-negative integer");
      }
      if (digits.size() > 6) fail("index " + digits + " is too large");
      PathElement e;
      e.index = std::stoi(digits);
      out.push_back(e);
      i = close + 1;
      need_key = false;
    } else if (c == '.') {
      if (need_key) fail("empty key in the path");
      need_key = true;
      ++i;
    } else {
      if (!need_key) fail("expected '.' or '[' after an index");
      size_t j = i;
      while (j < path.size() && path[j] != '.' && path[j] != '[') {
        const char k = path[j];
        if (!(std::isalnum(static_cast<unsigned char>(k)) || k == '_')) {
          fail(std::string("unexpected character '") + k + "'");
        }
        ++j;
      }
      PathElement e;
      e.key = path.substr(i, j - i);
      out.push_back(e);
      i = j;
      need_key = false;
    }
  }
  if (out.empty() || need_key) fail("empty or incomplete path");
  if (!IsSummaryPath(out)) {
    fail("not a field of the run summary (see SummaryPaths() in pivot/scenario/summary.h, e.g. "
         "fell, box.final[0], goals[0].status, contact_force.right.settle_time_s)");
  }
  return out;
}

ScenarioSpec ParseScenario(const std::string& text, const std::string& source_name) {
  const Parser p(source_name);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source_name, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                        e.mark.column >= 0 ? e.mark.column + 1 : 0, "YAML syntax: " + e.msg);
  }
  if (!root.IsMap()) {
    p.Fail(root, "", "expected a map of scenario keys (name, box, grasp, ...), got " +
                         Parser::Describe(root));
  }
  p.CheckMap(root, "", {"name", "box", "grasp", "impedance", "sequence", "goals", "mode",
                        "time_limit", "noise", "expect"});
  ScenarioSpec spec;
  spec.source = source_name;
  spec.name = BaseName(source_name);
  if (const auto n = root["name"]) {
    spec.name = p.Text(n, "name");
    if (spec.name.empty()) p.Fail(n, "name", "must not be empty");
  }
  if (const auto n = root["box"]) ParseBox(p, n, &spec.box);
  if (const auto n = root["grasp"]) {
    p.CheckMap(n, "grasp", {"height", "force"});
    if (const auto h = n["height"]) {
      spec.grasp.height = p.Bounded(h, "grasp.height", 0.0, true, "a positive height in metres");
    }
    if (const auto f = n["force"]) {
      spec.grasp.force = p.Bounded(f, "grasp.force", 0.0, true, "a positive force in N");
    }
    if (spec.grasp.height > spec.box.size[2]) {
      p.Fail(n["height"] ? n["height"] : n, "grasp.height",
             "is above the top of the box (box.size[2] = " + FormatNumber(spec.box.size[2]) + " m)");
    }
  }
  if (const auto n = root["impedance"]) {
    p.CheckMap(n, "impedance", {"mass", "damping"});
    if (const auto m = n["mass"]) {
      spec.impedance.mass = p.Bounded(m, "impedance.mass", 0.0, true, "a positive mass in kg");
    }
    if (const auto c = n["damping"]) {
      spec.impedance.damping =
          p.Bounded(c, "impedance.damping", 0.0, true, "a positive damping in N s/m");
    }
  }
  const auto seq = root["sequence"];
  const auto goals = root["goals"];
  if (seq && goals) p.Fail(goals, "goals", "give either sequence or goals, not both");
  if (seq) {
    if (!seq.IsSequence()) p.Fail(seq, "sequence", "expected a list of steps, got " + Parser::Describe(seq));
    spec.has_sequence = true;
    for (size_t i = 0; i < seq.size(); ++i) {
      spec.sequence.push_back(ParseSequenceItem(p, seq[i], "sequence[" + std::to_string(i) + "]"));
    }
  }
  if (goals) {
    if (!goals.IsSequence()) p.Fail(goals, "goals", "expected a list of goals, got " + Parser::Describe(goals));
    spec.has_goals = true;
    for (size_t i = 0; i < goals.size(); ++i) {
      spec.goals.push_back(ParseGoal(p, goals[i], "goals[" + std::to_string(i) + "]"));
      if (i == 0 && spec.goals[0].preempt_at > 0.0)
        p.Fail(goals[i]["preempt_at"], "goals[0].preempt_at", "the first goal has nothing to preempt");
    }
  }
  if (const auto n = root["mode"]) {
    const std::string m = p.Text(n, "mode");
    if (m == "lockstep") {
      spec.mode = Mode::kLockstep;
    } else if (m == "realtime") {
      spec.mode = Mode::kRealtime;
    } else {
      p.Fail(n, "mode", "unknown mode '" + m + "' (expected lockstep or realtime)");
    }
  }
  if (const auto n = root["time_limit"]) {
    spec.time_limit_s = p.Bounded(n, "time_limit", 0.0, true, "a positive time in sim seconds");
  }
  if (const auto n = root["noise"]) {
    p.CheckMap(n, "noise", {"force_std"});
    if (const auto f = n["force_std"]) {
      spec.force_std = p.Bounded(f, "noise.force_std", 0.0, false, "a standard deviation >= 0 N");
    }
  }
  if (const auto n = root["expect"]) {
    if (!n.IsMap()) p.Fail(n, "expect", "expected a map {summary.path: bound}, got " + Parser::Describe(n));
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      spec.expect.push_back(ParseExpectation(p, it->first, it->second));
      if (!seen.insert(spec.expect.back().path).second) {
        p.Fail(it->first, "expect." + spec.expect.back().path, "key given twice");
      }
    }
  }
  return spec;
}

ScenarioSpec LoadScenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path, 0, 0, "cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, 0, 0, "cannot read the scenario file");
  return ParseScenario(text.str(), path);
}

std::vector<pivot_geometry::PivotStep> ToPivotSteps(const ScenarioSpec& spec, std::string* why) {
  namespace pg = pivot_geometry;
  std::vector<pg::PivotStep> steps;
  for (size_t i = 0; i < spec.sequence.size(); ++i) {
    const SequenceItem& item = spec.sequence[i];
    if (item.type == SequenceItem::Type::kStep) {
      steps.push_back(pg::PivotStep::RobotStep(item.distance_m, item.duration_s));
      continue;
    }
    pg::Vertex v;
    if (!pg::ParseVertex(item.vertex, &v)) {
      if (why) {
        *why = "sequence[" + std::to_string(i) + "].vertex: unknown vertex '" + item.vertex +
               "' (expected near_right, near_left, far_right or far_left)";
      }
      return {};
    }
    const double angle = item.angle_deg * M_PI / 180.0;
    pg::PivotStep s;
    if (item.type == SequenceItem::Type::kIncline) {
      const Eigen::Vector3d axis = item.axis ? Eigen::Vector3d((*item.axis)[0], (*item.axis)[1],
                                                               (*item.axis)[2])
                                             : pg::PaperInclineAxis(v);
      s = pg::PivotStep::Incline(v, axis, angle, item.duration_s);
    } else {
      s = pg::PivotStep::Rotate(v, angle, item.duration_s);
      if (item.axis) s.axis = Eigen::Vector3d((*item.axis)[0], (*item.axis)[1], (*item.axis)[2]);
    }
    steps.push_back(s);
  }
  if (why) why->clear();
  return steps;
}

}  // namespace pivot::scenario
