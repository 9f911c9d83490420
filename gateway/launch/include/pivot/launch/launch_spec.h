#pragma once
// Launch specs: YAML files listing the processes of a mesh (deploy/launch/*.yaml).
//
//   name: local                 # optional, shown in logs
//   processes:
//     - name: robot             # unique, [A-Za-z0-9_-]+
//       command: hrp2_gateway   # bare names are looked up next to `pivot`, then in PATH
//       args: [--mode, lockstep]
//       required: true          # default true: if it dies, everything stops
//       restart: never          # never | on-failure | always (default never)
//       max_restarts: 3         # default 3, for on-failure/always
//       env: {KEY: value}       # added to the launcher's environment
//       start_delay: 0.5        # seconds after the previous process started (default 0)
//
// Unknown keys, wrong types and duplicate names are errors naming file, line and column.

#include <map>
#include <string>
#include <vector>

namespace pivot::launch {

enum class RestartPolicy { kNever, kOnFailure, kAlways };

struct ProcessSpec {
  std::string name;
  std::string command;
  std::vector<std::string> args;
  bool required = true;
  RestartPolicy restart = RestartPolicy::kNever;
  int max_restarts = 3;
  std::map<std::string, std::string> env;
  double start_delay_s = 0.0;
};

struct LaunchSpec {
  std::string name;
  std::vector<ProcessSpec> processes;
};

/// Parses and checks a spec file. Throws pivot::mesh::MeshError("file:line:col: problem").
LaunchSpec LoadLaunchSpec(const std::string& path);

/// Same, from text; `origin` names the text in messages.
LaunchSpec ParseLaunchSpec(const std::string& yaml_text, const std::string& origin);

}  // namespace pivot::launch
