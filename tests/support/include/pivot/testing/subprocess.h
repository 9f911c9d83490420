#pragma once
// Real processes for cross-process tests: started with fork/exec, output captured to a file,
// waited for with generous deadlines (never fixed sleeps), killed on destruction.

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pivot::testing {

/// Directory of the project's executables (env PIVOT_BIN_DIR, set by pivot_test).
std::string BinDir();
/// The project's source root (env PIVOT_SOURCE_DIR).
std::string SourceDir();
/// A fresh directory /tmp/PREFIX_XXXXXX. Removed when the test that made it passes (made outside
/// a test: when its suite, or the whole program, passes); kept and named on stdout when it fails,
/// or always with PIVOT_KEEP_TEST_DIRS set. Only in a gtest program: elsewhere nobody removes it.
std::string MakeTempDir(const std::string& prefix);
/// The same directory for a program without gtest (a benchmark): removed when this object is
/// destroyed unless Keep() was called (say, because an error message names a log in it) or
/// PIVOT_KEEP_TEST_DIRS is set; a kept directory is named on stderr.
class ScopedTempDir {
 public:
  explicit ScopedTempDir(const std::string& prefix);
  ~ScopedTempDir();
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;
  const std::string& path() const { return path_; }
  void Keep() { keep_ = true; }

 private:
  std::string path_;
  bool keep_ = false;
};
/// The whole content of a file ("" if it cannot be read).
std::string ReadFile(const std::string& path);

class Subprocess {
 public:
  /// Starts argv[0] (a bare name is looked up in BinDir(), then PATH) with `env` added to
  /// this process's environment; stdout and stderr go to `output_path`.
  Subprocess(std::vector<std::string> argv, std::vector<std::pair<std::string, std::string>> env,
             std::string output_path);
  ~Subprocess();  // SIGKILLs the process group if still running
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;

  pid_t pid() const { return pid_; }
  /// Everything the process wrote so far.
  std::string Output() const;
  /// Signals the process (its whole group if `group`).
  void Signal(int signal_number, bool group = false) const;
  /// Waits for exit; returns the raw waitpid status, or nothing on timeout.
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  bool running() const { return !status_.has_value(); }

 private:
  pid_t pid_ = -1;
  std::string output_path_;
  std::optional<int> status_;
};

/// Polls `condition` every 20 ms until it holds or `timeout` passes.
bool WaitUntil(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

/// Runs a command to completion (timeout kills it) and returns its exit status and output.
struct RunResult {
  int exit_code = -1;  ///< -1 if killed or timed out
  std::string output;
};
RunResult RunCommand(std::vector<std::string> argv, std::vector<std::pair<std::string, std::string>> env,
              std::chrono::milliseconds timeout);

}  // namespace pivot::testing
