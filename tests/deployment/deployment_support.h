#pragma once
// Support for the deployment tests: three "hosts" as network namespaces (netns.sh), services
// started inside them, the robot's lockstep mesh as the scenario and operator gateway tests
// start it.
#include <sys/types.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pivot/testing/subprocess.h"

namespace pivot::deployment_test {

using Env = std::vector<std::pair<std::string, std::string>>;

inline std::string DeployDir() { return pivot::testing::SourceDir() + "/deploy"; }
inline std::string TestsDir() { return pivot::testing::SourceDir() + "/tests/deployment"; }

/// Why the netns tests cannot run here (not root, no `ip`, no `fastdds`), or empty.
std::string NetnsUnavailable();

/// The namespaces PREFIX-ds 10.80.0.1, PREFIX-robot 10.80.0.2, PREFIX-op 10.80.0.3 joined by a
/// bridge in PREFIX-sw. The constructor first removes leftovers of a crashed run, the
/// destructor removes everything (and so kills what still runs inside), also when a test
/// assertion failed. Throws std::runtime_error if the network cannot be made.
class NetnsHosts {
 public:
  explicit NetnsHosts(std::string prefix);
  ~NetnsHosts();
  NetnsHosts(const NetnsHosts&) = delete;
  NetnsHosts& operator=(const NetnsHosts&) = delete;
  std::string Ns(const std::string& host) const { return prefix_ + "-" + host; }
  /// Bytes received so far on the host's eth0 (its link to the others), -1 if unknown.
  long long RxBytes(const std::string& host) const;

 private:
  std::string prefix_;
};

/// Processes of one test, logs in one folder, all killed (process groups) on destruction.
class Processes {
 public:
  explicit Processes(const std::string& name) : dir_(pivot::testing::MakeTempDir(name)) {}
  /// Starts argv (a bare project executable name resolves to BinDir()) inside namespace `ns`
  /// (empty: this one) with `env` added; its output goes to <dir>/<log>.log.
  pivot::testing::Subprocess& Start(const std::string& log, const std::string& ns, std::vector<std::string> argv,
                                    const Env& env);
  /// The robot host's services on `domain` in lockstep: hrp2_gateway (the paper's box at
  /// x 0.38), pivot_control, pivot_estimator. `env_for` gives each its environment (profile).
  void StartRobot(const std::string& ns, int domain, const Env& sim_env, const Env& control_env,
                  const Env& estimator_env);
  /// operator_gateway configured for that box.
  pivot::testing::Subprocess& StartGateway(const std::string& ns, int domain, const Env& env);
  /// Stops the process started as `log` (SIGINT, then SIGKILL after 10 s) and starts it again
  /// with the same command and environment: a new DDS participant, so new discovery and new
  /// security handshakes with every peer. Its output goes to <dir>/<log>.<k>.log for the k-th
  /// restart; Log(log) is the new process's. Throws std::invalid_argument for an unknown log.
  pivot::testing::Subprocess& Restart(const std::string& log);
  const std::string& dir() const { return dir_; }
  /// The tail of every log, for failure messages.
  std::string Logs() const;
  std::string Log(const std::string& log) const;
  /// Whether every process started is still running (polls them).
  bool AllRunning();

 private:
  struct Started {
    std::string log;
    std::vector<std::string> argv;  ///< as run (namespace prefix included)
    Env env;
    int restarts = 0;
    std::unique_ptr<pivot::testing::Subprocess> process;
  };
  std::string dir_;
  std::vector<Started> procs_;
};

/// argv run inside `ns` (empty: unchanged).
std::vector<std::string> InNs(const std::string& ns, std::vector<std::string> argv);

/// A client (`pivot move`, `pivot echo`) run in namespace `ns` (empty: this one), started
/// afresh up to `attempts` times while its output contains `undiscovered`: the message it ends
/// with when it never discovered its peer and so sent nothing, which makes a new participant
/// (a new discovery, a new TCP connection, a new security handshake) safe to try. `argv_for`
/// gives the argv of attempt k (e.g. a fresh goal id). Each missed attempt's output and the
/// namespace's TCP socket table (`ss -tan`) are appended to *misses (may be null) for the
/// failure message. About one TCP-only client start in ten never discovers its peer (Fast DDS
/// 2.9, docs/deployment.md §3); a DDS Security client has once not authenticated with the
/// running gateway within 60 s in a clean-clone CI run. Returns the last attempt's result.
pivot::testing::RunResult RunDiscoveringClient(const std::string& ns,
                                               const std::function<std::vector<std::string>(int)>& argv_for,
                                               const Env& env, std::chrono::seconds timeout,
                                               const std::string& undiscovered, int attempts, std::string* misses);

/// Count of non-overlapping occurrences of `what` in `text`.
int Count(const std::string& text, const std::string& what);

}  // namespace pivot::deployment_test
