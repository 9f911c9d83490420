#include "pivot/launch/launcher.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

namespace pivot::launch {
namespace {

using Clock = std::chrono::steady_clock;

struct Child {
  const ProcessSpec* spec = nullptr;
  pid_t pid = -1;
  int out_fd = -1;       // read end of the child's merged stdout/stderr
  std::string partial;   // incomplete output line
  int restarts = 0;
  bool running = false;
  bool stopping = false;
  bool finished = false;  // ended and will not be restarted
};

void Emit(FILE* out, const std::string& prefix, const std::string& line) {
  std::fprintf(out, "[%s] %s\n", prefix.c_str(), line.c_str());
  std::fflush(out);
}

bool Spawn(Child* child, const LauncherOptions& options, std::string* error) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    *error = std::string("pipe: ") + strerror(errno);
    return false;
  }
  const std::string command = ResolveCommand(child->spec->command, options.bin_dir);
  std::vector<std::string> argv_store{command};
  argv_store.insert(argv_store.end(), child->spec->args.begin(), child->spec->args.end());
  std::vector<char*> argv;
  for (auto& a : argv_store) argv.push_back(a.data());
  argv.push_back(nullptr);
  // Report exec failures through a close-on-exec pipe: it reads EOF when exec succeeds.
  int exec_fds[2];
  if (pipe2(exec_fds, O_CLOEXEC) != 0) {
    *error = std::string("pipe: ") + strerror(errno);
    return false;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    *error = std::string("fork: ") + strerror(errno);
    return false;
  }
  if (pid == 0) {
    setpgid(0, 0);
    sigset_t none;
    sigemptyset(&none);
    pthread_sigmask(SIG_SETMASK, &none, nullptr);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    for (const auto& [k, v] : options.env) setenv(k.c_str(), v.c_str(), 1);
    for (const auto& [k, v] : child->spec->env) setenv(k.c_str(), v.c_str(), 1);
    execvp(argv[0], argv.data());
    const int err = errno;
    ssize_t ignored = write(exec_fds[1], &err, sizeof(err));
    (void)ignored;
    _exit(127);
  }
  close(fds[1]);
  close(exec_fds[1]);
  int exec_errno = 0;
  const ssize_t got = read(exec_fds[0], &exec_errno, sizeof(exec_errno));
  close(exec_fds[0]);
  if (got == static_cast<ssize_t>(sizeof(exec_errno))) {
    waitpid(pid, nullptr, 0);
    close(fds[0]);
    *error = "cannot run '" + command + "': " + strerror(exec_errno);
    return false;
  }
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  child->pid = pid;
  child->out_fd = fds[0];
  child->running = true;
  child->stopping = false;
  return true;
}

void Drain(Child* child, FILE* out, bool flush_partial) {
  if (child->out_fd < 0) return;
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(child->out_fd, buffer, sizeof(buffer));
    if (n <= 0) {
      if (n == 0) {  // EOF: the child closed its output
        close(child->out_fd);
        child->out_fd = -1;
        flush_partial = true;
      }
      break;
    }
    child->partial.append(buffer, static_cast<size_t>(n));
    size_t start = 0;
    for (size_t nl; (nl = child->partial.find('\n', start)) != std::string::npos; start = nl + 1) {
      Emit(out, child->spec->name, child->partial.substr(start, nl - start));
    }
    child->partial.erase(0, start);
  }
  if (flush_partial && !child->partial.empty()) {
    Emit(out, child->spec->name, child->partial);
    child->partial.clear();
  }
}

}  // namespace

std::string ProcessExit::Describe() const {
  std::string text = "'" + name + "' (pid " + std::to_string(pid) + ") ";
  if (signal != 0) {
    text += "was killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
  } else {
    text += "exited with code " + std::to_string(exit_code);
  }
  return text;
}

std::string ExecutableDir() {
  std::error_code ec;
  auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::string ResolveCommand(const std::string& command, const std::string& bin_dir) {
  if (command.find('/') != std::string::npos) return command;
  const std::string dir = bin_dir.empty() ? ExecutableDir() : bin_dir;
  const std::string candidate = dir + "/" + command;
  if (!dir.empty() && access(candidate.c_str(), X_OK) == 0) return candidate;
  return command;
}

LaunchSummary RunLaunch(const LaunchSpec& spec, const LauncherOptions& options,
                        const pivot::mesh::StopToken& stop) {
  LaunchSummary summary;
  FILE* out = options.out;
  std::vector<Child> children(spec.processes.size());
  for (size_t i = 0; i < children.size(); ++i) children[i].spec = &spec.processes[i];

  bool stopping = false;
  auto begin_stop = [&](const std::string& reason, int code) {
    if (stopping) return;
    stopping = true;
    summary.reason = reason;
    summary.exit_code = code;
    Emit(out, "launch", "stopping: " + reason);
  };

  // Start in order, honouring start delays, unless a stop comes first.
  for (auto& child : children) {
    if (child.spec->start_delay_s > 0 &&
        stop.WaitFor(std::chrono::duration_cast<std::chrono::nanoseconds>(
            std::chrono::duration<double>(child.spec->start_delay_s)))) {
      begin_stop("stop requested", 0);
      break;
    }
    std::string error;
    if (!Spawn(&child, options, &error)) {
      begin_stop("could not start '" + child.spec->name + "': " + error, 1);
      child.finished = true;
      break;
    }
    Emit(out, "launch", "started '" + child.spec->name + "' (pid " + std::to_string(child.pid) + ")");
  }

  Clock::time_point kill_at{};
  for (;;) {
    // Wait for output or 50 ms, whichever first.
    std::vector<pollfd> fds;
    for (auto& c : children) {
      if (c.out_fd >= 0) fds.push_back({c.out_fd, POLLIN, 0});
    }
    poll(fds.data(), fds.size(), 50);
    for (auto& c : children) Drain(&c, out, false);

    if (!stopping && stop.stop_requested()) begin_stop("stop requested", 0);

    // Reap.
    for (auto& c : children) {
      if (!c.running) continue;
      int status = 0;
      const pid_t r = waitpid(c.pid, &status, WNOHANG);
      if (r != c.pid) continue;
      Drain(&c, out, true);
      c.running = false;
      ProcessExit exit;
      exit.name = c.spec->name;
      exit.pid = c.pid;
      if (WIFSIGNALED(status)) exit.signal = WTERMSIG(status);
      if (WIFEXITED(status)) exit.exit_code = WEXITSTATUS(status);
      exit.expected = c.stopping;
      summary.exits.push_back(exit);
      const bool failed = exit.signal != 0 || exit.exit_code != 0;
      if (c.stopping || stopping) {
        Emit(out, "launch", exit.Describe());
        c.finished = true;
        continue;
      }
      Emit(out, "launch", exit.Describe());
      const bool may_restart =
          (c.spec->restart == RestartPolicy::kAlways ||
           (c.spec->restart == RestartPolicy::kOnFailure && failed)) &&
          c.restarts < c.spec->max_restarts;
      if (may_restart) {
        ++c.restarts;
        std::string error;
        if (Spawn(&c, options, &error)) {
          Emit(out, "launch", "restarted '" + c.spec->name + "' (pid " + std::to_string(c.pid) +
                                  ", restart " + std::to_string(c.restarts) + " of " +
                                  std::to_string(c.spec->max_restarts) + ")");
          continue;
        }
        Emit(out, "launch", "restart of '" + c.spec->name + "' failed: " + error);
      }
      c.finished = true;
      if (c.spec->required && (failed || c.spec->restart != RestartPolicy::kNever)) {
        begin_stop("required process " + exit.Describe(), 1);
      } else if (c.spec->required && !failed) {
        // A required process that finishes cleanly ends the launch (e.g. a scenario runner).
        begin_stop("required process '" + c.spec->name + "' finished", 0);
      }
    }

    if (stopping) {
      const auto now = Clock::now();
      if (kill_at == Clock::time_point{}) {
        kill_at = now + options.grace;
        for (auto& c : children) {
          if (c.running) {
            c.stopping = true;
            kill(-c.pid, SIGTERM);
          }
        }
      } else if (now >= kill_at) {
        for (auto& c : children) {
          if (c.running) {
            Emit(out, "launch", "'" + c.spec->name + "' did not stop within the grace period; SIGKILL");
            kill(-c.pid, SIGKILL);
          }
        }
        kill_at = now + std::chrono::hours(1);
      }
    }

    bool any_running = false;
    for (const auto& c : children) any_running = any_running || c.running;
    if (!any_running) {
      if (!stopping) summary.reason = "every process ended";
      break;
    }
  }
  for (auto& c : children) {
    if (c.out_fd >= 0) close(c.out_fd);
  }
  if (summary.exit_code == 0) {
    for (const auto& e : summary.exits) {
      if (!e.expected && (e.signal != 0 || e.exit_code != 0)) summary.exit_code = 1;
    }
  }
  return summary;
}

}  // namespace pivot::launch
