#include "deployment_support.h"

#include <nlohmann/json.hpp>

#include <signal.h>

#include <chrono>
#include <stdexcept>

namespace pivot::deployment_test {

using pivot::testing::RunCommand;
using pivot::testing::Subprocess;
using namespace std::chrono_literals;

std::string NetnsUnavailable() {
  if (geteuid() != 0) return "network namespaces need root";
  if (RunCommand({"ip", "netns", "list"}, {}, 10s).exit_code != 0) return "`ip netns` does not work here";
  if (RunCommand({"sh", "-c", "command -v fastdds"}, {}, 10s).exit_code != 0)
    return "no `fastdds` tool (package fastdds-tools)";
  return "";
}

NetnsHosts::NetnsHosts(std::string prefix) : prefix_(std::move(prefix)) {
  const auto r = RunCommand({"sh", TestsDir() + "/netns.sh", "up", prefix_}, {}, 30s);
  if (r.exit_code != 0) {
    RunCommand({"sh", TestsDir() + "/netns.sh", "down", prefix_}, {}, 30s);
    throw std::runtime_error("netns.sh up " + prefix_ + " failed: " + r.output);
  }
}

NetnsHosts::~NetnsHosts() { RunCommand({"sh", TestsDir() + "/netns.sh", "down", prefix_}, {}, 30s); }

long long NetnsHosts::RxBytes(const std::string& host) const {
  const auto r = RunCommand({"ip", "-n", Ns(host), "-s", "-j", "link", "show", "eth0"}, {}, 10s);
  if (r.exit_code != 0) return -1;
  try {
    const auto j = nlohmann::json::parse(r.output);
    return j.at(0).at("stats64").at("rx").at("bytes").get<long long>();
  } catch (const std::exception&) {
    return -1;
  }
}

pivot::testing::RunResult RunDiscoveringClient(const std::string& ns,
                                               const std::function<std::vector<std::string>(int)>& argv_for,
                                               const Env& env, std::chrono::seconds timeout,
                                               const std::string& undiscovered, int attempts, std::string* misses) {
  pivot::testing::RunResult r;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    r = RunCommand(InNs(ns, argv_for(attempt)), env, timeout);
    if (r.output.find(undiscovered) == std::string::npos) break;
    if (misses != nullptr) {
      *misses += "attempt " + std::to_string(attempt) + " never discovered its peer:\n" + r.output.substr(0, 800) +
                 "\nTCP sockets" + (ns.empty() ? std::string() : " in " + ns) + ":\n" +
                 RunCommand(InNs(ns, {"ss", "-tan"}), {}, 10s).output;
    }
  }
  return r;
}

std::vector<std::string> InNs(const std::string& ns, std::vector<std::string> argv) {
  if (ns.empty()) return argv;
  if (argv[0].find('/') == std::string::npos) {
    const std::string candidate = pivot::testing::BinDir() + "/" + argv[0];
    if (access(candidate.c_str(), X_OK) == 0) argv[0] = candidate;
  }
  std::vector<std::string> out = {"ip", "netns", "exec", ns};
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

Subprocess& Processes::Start(const std::string& log, const std::string& ns, std::vector<std::string> argv,
                             const Env& env) {
  Started started{log, InNs(ns, std::move(argv)), env, 0, nullptr};
  started.process = std::make_unique<Subprocess>(started.argv, env, dir_ + "/" + log + ".log");
  procs_.push_back(std::move(started));
  return *procs_.back().process;
}

Subprocess& Processes::Restart(const std::string& log) {
  for (auto& p : procs_) {
    if (p.log != log) continue;
    if (p.process->running()) {
      p.process->Signal(SIGINT, true);
      p.process->Wait(10s);  // what is still running then, the destructor kills
    }
    ++p.restarts;
    p.process = std::make_unique<Subprocess>(p.argv, p.env, dir_ + "/" + log + "." + std::to_string(p.restarts) + ".log");
    return *p.process;
  }
  throw std::invalid_argument("Processes::Restart: no process was started as '" + log + "'");
}

void Processes::StartRobot(const std::string& ns, int domain, const Env& sim_env, const Env& control_env,
                           const Env& estimator_env) {
  const std::string d = std::to_string(domain);
  Start("hrp2_gateway", ns,
        {"hrp2_gateway", "--domain", d, "--mode", "lockstep", "--seed", "1", "--force-noise", "0.5", "--box-size",
         "0.2", "0.35", "1.2", "--box-mass", "3", "--box-pose", "0.38", "0", "0", "--box-friction", "0.5"},
        sim_env);
  Start("pivot_control", ns, {"pivot_control", "--domain", d}, control_env);
  if (access((pivot::testing::BinDir() + "/pivot_estimator").c_str(), X_OK) == 0)
    Start("pivot_estimator", ns, {"pivot_estimator", "--domain", d}, estimator_env);
}

Subprocess& Processes::StartGateway(const std::string& ns, int domain, const Env& env) {
  return Start("operator_gateway", ns,
               {"operator_gateway", "--domain", std::to_string(domain), "--box-size", "0.2", "0.35", "1.2",
                "--box-pose", "0.38", "0", "0", "--box-mass", "3"},
               env);
}

std::string Processes::Log(const std::string& log) const {
  for (const auto& p : procs_)
    if (p.log == log) return p.process->Output();
  return "";
}

std::string Processes::Logs() const {
  std::string all;
  for (const auto& p : procs_) {
    const std::string out = p.process->Output();
    all += "---- " + p.log + (p.process->running() ? "" : " (ended)") + "\n" +
           out.substr(out.size() > 4000 ? out.size() - 4000 : 0);
  }
  return all + "\n(logs in " + dir_ + ")";
}

bool Processes::AllRunning() {
  bool all = true;
  for (auto& p : procs_) {
    if (p.process->running()) p.process->Wait(std::chrono::milliseconds(0));  // polls waitpid
    all = all && p.process->running();
  }
  return all;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

}  // namespace pivot::deployment_test
