#pragma once
// Starts the processes of a LaunchSpec, prefixes their output with their name, restarts them
// by policy, and stops them all (SIGTERM, then SIGKILL after a grace period) on a stop
// request or when a required process dies. Each child runs in its own process group, so a
// terminal's Ctrl-C reaches only the launcher, which then stops the children in order.

#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "pivot/launch/launch_spec.h"
#include "pivot/mesh/service.h"

namespace pivot::launch {

struct LauncherOptions {
  /// Added to every child's environment (e.g. PIVOT_DOMAIN); a process's own env wins.
  std::vector<std::pair<std::string, std::string>> env;
  /// Time between SIGTERM and SIGKILL when stopping.
  std::chrono::milliseconds grace{5000};
  /// Where prefixed child output and launcher messages go.
  FILE* out = stdout;
  /// Directory searched first for bare command names (default: the running executable's).
  std::string bin_dir;
};

/// How one process ended, for the summary.
struct ProcessExit {
  std::string name;
  int pid = 0;
  int exit_code = -1;   ///< valid if signal == 0
  int signal = 0;       ///< terminating signal, 0 if it exited
  bool expected = false;  ///< ended because the launcher stopped it
  std::string Describe() const;
};

struct LaunchSummary {
  /// 0: stopped on request or every process exited 0; 1: a required process died or a
  /// process could not be started.
  int exit_code = 0;
  std::string reason;              ///< what ended the launch, in words
  std::vector<ProcessExit> exits;  ///< every process end, restarts included
};

/// Runs until `stop` is requested, a required process dies, or every process has ended.
LaunchSummary RunLaunch(const LaunchSpec& spec, const LauncherOptions& options,
                        const pivot::mesh::StopToken& stop);

/// Resolves a bare command name: `bin_dir/<name>` if it exists and is executable, else the
/// name unchanged (execvp searches PATH).
std::string ResolveCommand(const std::string& command, const std::string& bin_dir);

/// Directory of the running executable.
std::string ExecutableDir();

}  // namespace pivot::launch
