#pragma once
// A live mesh for the Cyclone interop tests: the project's processes started through the
// launcher library (as `pivot scenario` does) on a private domain, stopped on destruction.

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "pivot/launch/launcher.h"

namespace pivot::cyclone_test {

/// The processes of a lockstep mesh on `domain`: hrp2_gateway (Bullet, the paper's box) and
/// pivot_control, plus pivot_estimator and operator_gateway when asked for. Every process
/// gets --domain and --name (its heartbeat name = the process name).
struct MeshOptions {
  int domain = 75;
  bool estimator = false;
  bool operator_gateway = false;
};
pivot::launch::LaunchSpec MeshSpec(const MeshOptions& options);

class MeshRun {
 public:
  /// Starts `spec` now; process output goes to `log_path`.
  MeshRun(pivot::launch::LaunchSpec spec, std::string log_path);
  ~MeshRun();  // stops every process (SIGTERM, then SIGKILL) and waits for the launcher
  MeshRun(const MeshRun&) = delete;
  MeshRun& operator=(const MeshRun&) = delete;

  /// True until the launcher ended (a required process died, or Stop()).
  bool running() const;
  /// Everything the processes wrote so far.
  std::string Log() const;
  const std::string& log_path() const { return log_path_; }
  void Stop();

 private:
  std::string log_path_;
  FILE* log_ = nullptr;
  pivot::mesh::StopToken stop_;
  std::shared_ptr<std::atomic<bool>> ended_;
  pivot::launch::LaunchSummary summary_;
  std::thread thread_;
};

/// Number of non-overlapping occurrences of `needle` in `text`.
int Count(const std::string& text, const std::string& needle);

}  // namespace pivot::cyclone_test
