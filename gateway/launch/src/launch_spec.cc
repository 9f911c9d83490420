#include "pivot/launch/launch_spec.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "pivot/mesh/errors.h"

namespace pivot::launch {
namespace {

using pivot::mesh::MeshError;

class SpecReader {
 public:
  explicit SpecReader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& message) const {
    const YAML::Mark mark = node.Mark();
    std::ostringstream out;
    out << origin_ << ":" << (mark.line >= 0 ? mark.line + 1 : 0) << ":"
        << (mark.column >= 0 ? mark.column + 1 : 0) << ": " << message;
    throw MeshError(out.str());
  }

  void OnlyKeys(const YAML::Node& map, const std::set<std::string>& allowed,
                const std::string& where) const {
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (allowed.count(key) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(kv.first, "unknown key '" + key + "' in " + where + " (allowed: " + list + ")");
      }
    }
  }

  template <class T>
  T Scalar(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) Fail(node, what + " must be a scalar");
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      Fail(node, what + " has the wrong type: '" + node.Scalar() + "'");
    }
  }

  ProcessSpec Process(const YAML::Node& node, std::set<std::string>* names) const {
    if (!node.IsMap()) Fail(node, "each process must be a map");
    OnlyKeys(node,
             {"name", "command", "args", "required", "restart", "max_restarts", "env",
              "start_delay"},
             "a process");
    ProcessSpec p;
    if (!node["name"]) Fail(node, "process without 'name'");
    p.name = Scalar<std::string>(node["name"], "name");
    static const std::regex kNamePattern("[A-Za-z0-9_-]+");
    if (!std::regex_match(p.name, kNamePattern)) {
      Fail(node["name"], "process name '" + p.name + "' may only use letters, digits, _ and -");
    }
    if (!names->insert(p.name).second) Fail(node["name"], "duplicate process name '" + p.name + "'");
    if (!node["command"]) Fail(node, "process '" + p.name + "' has no 'command'");
    p.command = Scalar<std::string>(node["command"], "command");
    if (p.command.empty()) Fail(node["command"], "empty command");
    if (const auto args = node["args"]) {
      if (!args.IsSequence()) Fail(args, "args must be a list");
      for (const auto& a : args) p.args.push_back(Scalar<std::string>(a, "an argument"));
    }
    if (const auto r = node["required"]) p.required = Scalar<bool>(r, "required");
    if (const auto r = node["restart"]) {
      const auto text = Scalar<std::string>(r, "restart");
      if (text == "never") {
        p.restart = RestartPolicy::kNever;
      } else if (text == "on-failure") {
        p.restart = RestartPolicy::kOnFailure;
      } else if (text == "always") {
        p.restart = RestartPolicy::kAlways;
      } else {
        Fail(r, "restart must be never, on-failure or always, not '" + text + "'");
      }
    }
    if (const auto m = node["max_restarts"]) {
      p.max_restarts = Scalar<int>(m, "max_restarts");
      if (p.max_restarts < 0) Fail(m, "max_restarts must be >= 0");
    }
    if (const auto e = node["env"]) {
      if (!e.IsMap()) Fail(e, "env must be a map of NAME: value");
      for (const auto& kv : e) {
        p.env[Scalar<std::string>(kv.first, "env name")] = Scalar<std::string>(kv.second, "env value");
      }
    }
    if (const auto d = node["start_delay"]) {
      p.start_delay_s = Scalar<double>(d, "start_delay");
      if (!(p.start_delay_s >= 0.0)) Fail(d, "start_delay must be >= 0");
    }
    return p;
  }

  LaunchSpec Spec(const YAML::Node& root) const {
    if (!root.IsMap()) Fail(root, "a launch spec must be a map with a 'processes' list");
    OnlyKeys(root, {"name", "processes"}, "the launch spec");
    LaunchSpec spec;
    if (const auto n = root["name"]) spec.name = Scalar<std::string>(n, "name");
    const auto processes = root["processes"];
    if (!processes) Fail(root, "no 'processes' list");
    if (!processes.IsSequence() || processes.size() == 0) {
      Fail(processes, "'processes' must be a non-empty list");
    }
    std::set<std::string> names;
    for (const auto& p : processes) spec.processes.push_back(Process(p, &names));
    return spec;
  }

 private:
  std::string origin_;
};

}  // namespace

LaunchSpec ParseLaunchSpec(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw MeshError(origin + ":" + std::to_string(e.mark.line + 1) + ":" +
                    std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  return SpecReader(origin).Spec(root);
}

LaunchSpec LoadLaunchSpec(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw MeshError(path + ":0:0: cannot open launch spec");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseLaunchSpec(buffer.str(), path);
}

}  // namespace pivot::launch
