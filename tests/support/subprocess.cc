#include "pivot/testing/subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace pivot::testing {

std::string BinDir() {
  const char* dir = std::getenv("PIVOT_BIN_DIR");
  if (dir == nullptr) throw std::runtime_error("PIVOT_BIN_DIR is not set (run through ctest)");
  return dir;
}

std::string SourceDir() {
  const char* dir = std::getenv("PIVOT_SOURCE_DIR");
  if (dir == nullptr) throw std::runtime_error("PIVOT_SOURCE_DIR is not set (run through ctest)");
  return dir;
}

Subprocess::Subprocess(std::vector<std::string> argv,
                       std::vector<std::pair<std::string, std::string>> env,
                       std::string output_path)
    : output_path_(std::move(output_path)) {
  if (argv.empty()) throw std::invalid_argument("Subprocess: empty argv");
  if (argv[0].find('/') == std::string::npos) {
    const std::string candidate = BinDir() + "/" + argv[0];
    if (access(candidate.c_str(), X_OK) == 0) argv[0] = candidate;
  }
  const int fd = open(output_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create " + output_path_);
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  pid_ = fork();
  if (pid_ == 0) {
    setpgid(0, 0);
    sigset_t none;
    sigemptyset(&none);
    pthread_sigmask(SIG_SETMASK, &none, nullptr);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(fd);
  if (pid_ < 0) throw std::runtime_error("fork failed");
}

Subprocess::~Subprocess() {
  if (running()) {
    kill(-pid_, SIGKILL);
    kill(pid_, SIGKILL);
    Wait(std::chrono::seconds(10));
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Subprocess::Output() const { return ReadFile(output_path_); }

void Subprocess::Signal(int signal_number, bool group) const {
  if (running()) kill(group ? -pid_ : pid_, signal_number);
}

std::optional<int> Subprocess::Wait(std::chrono::milliseconds timeout) {
  if (status_) return status_;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      status_ = status;
      return status_;
    }
    if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

bool WaitUntil(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

RunResult RunCommand(std::vector<std::string> argv, std::vector<std::pair<std::string, std::string>> env,
              std::chrono::milliseconds timeout) {
  char path[] = "/tmp/pivot_run_XXXXXX";
  const int fd = mkstemp(path);
  close(fd);
  RunResult result;
  {
    Subprocess p(std::move(argv), std::move(env), path);
    const auto status = p.Wait(timeout);
    if (status && WIFEXITED(*status)) result.exit_code = WEXITSTATUS(*status);
    result.output = p.Output();
  }
  unlink(path);
  return result;
}

}  // namespace pivot::testing
