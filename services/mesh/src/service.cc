#include "pivot/mesh/service.h"

#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <thread>

#include <pivot_idl/health.h>
#include <pivot_idl/healthPubSubTypes.h>

#include "pivot/mesh/domain.h"
#include "pivot/mesh/profiles.h"

namespace pivot::mesh {

void AddCommonOptions(CLI::App& app, CommonOptions* options) {
  app.add_option("--name", options->name, "process name shown in heartbeats");
  app.add_option("--domain", options->domain, "DDS domain id (else PIVOT_DOMAIN, else 0)")
      ->check(CLI::Range(0, kMaxDomainId));
  app.add_option("--robot", options->robot,
                 "robot name: this robot's topics in the DDS partition of that name (else PIVOT_ROBOT, "
                 "else none: the default partition)");
  app.add_option("--profile", options->profile,
                 "Fast DDS XML profile file (else PIVOT_PROFILE, else deploy/profiles/pivot_default.xml)");
  app.add_option("--log-level", options->log_level, "trace|debug|info|warn|error|critical|off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
}

void SetupLogging(const std::string& name, const std::string& level) {
  const std::string logger_name = name.empty() ? std::string("pivot") : name;
  auto logger = spdlog::get(logger_name);
  if (!logger) logger = spdlog::stderr_color_mt(logger_name);
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] [%n] %v");
  logger->set_level(spdlog::level::from_str(level));
  spdlog::set_default_logger(logger);
}

bool StopToken::WaitFor(std::chrono::nanoseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, timeout, [this] { return stop_requested(); });
}

void StopToken::RequestStop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true, std::memory_order_release);
  }
  cv_.notify_all();
}

std::atomic<uint64_t>& Counters::Get(const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [n, value] : counters_) {
    if (n == name) return *value;
  }
  counters_.emplace_back(name, std::make_unique<std::atomic<uint64_t>>(0));
  return *counters_.back().second;
}

std::vector<std::pair<std::string, uint64_t>> Counters::Values() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::pair<std::string, uint64_t>> out;
  for (const auto& [n, value] : counters_) out.emplace_back(n, value->load());
  return out;
}

std::string HostName() {
  char buffer[256] = {0};
  if (gethostname(buffer, sizeof(buffer) - 1) != 0) return "unknown";
  return buffer;
}

StopToken& ProcessStopToken() {
  static StopToken token;
  return token;
}

void InstallStopSignals() {
  static std::once_flag once;
  std::call_once(once, [] {
    StopToken* token = &ProcessStopToken();
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set, token]() mutable {
      int signal_number = 0;
      while (sigwait(&set, &signal_number) == 0) {
        spdlog::info("received {}, stopping", signal_number == SIGINT ? "SIGINT" : "SIGTERM");
        token->RequestStop();
      }
    }).detach();
  });
}

namespace {

namespace msg = pivot::health;

// Publishes the process's Heartbeat at 4 Hz from its own thread.
class HeartbeatThread {
 public:
  HeartbeatThread(Node& node, const std::string& name, LoopMonitor& loop, Counters& counters)
      : writer_(node.CreateWriter<msg::HeartbeatPubSubType>("pivot/mesh/heartbeat",
                                                            profile::kHeartbeat)),
        loop_(loop),
        counters_(counters),
        start_(std::chrono::steady_clock::now()) {
    beat_.name(name);
    beat_.host(HostName());
    beat_.pid(static_cast<int32_t>(getpid()));
    beat_.robot(node.options().robot);
    beat_.state(msg::STATE_UNCONFIGURED);
    thread_ = std::thread([this] { Loop(); });
  }
  ~HeartbeatThread() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void SetState(msg::LifecycleState state) {
    std::lock_guard<std::mutex> lock(mutex_);
    beat_.state(state);
    PublishLocked();
  }
  void WaitForAcknowledgments(std::chrono::milliseconds timeout) { writer_.WaitForAcknowledgments(timeout); }
  void SetDetail(const std::string& detail) {
    std::lock_guard<std::mutex> lock(mutex_);
    beat_.detail(detail.substr(0, 255));
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!done_) {
      PublishLocked();
      cv_.wait_for(lock, std::chrono::milliseconds(250), [this] { return done_; });
    }
  }
  void PublishLocked() {
    const auto stats = loop_.Snapshot();
    beat_.seq(beat_.seq() + 1);
    beat_.uptime_s(std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
    beat_.loop().cycles(stats.cycles);
    beat_.loop().period_mean_us(stats.period_mean_us);
    beat_.loop().period_p99_us(stats.period_p99_us);
    beat_.loop().work_p99_us(stats.work_p99_us);
    beat_.loop().overruns(stats.overruns);
    beat_.counters().clear();
    for (const auto& [name, value] : counters_.Values()) {
      if (beat_.counters().size() >= 16) break;
      msg::Counter c;
      c.name(name.substr(0, 31));
      c.value(value);
      beat_.counters().push_back(c);
    }
    writer_.Write(beat_);
  }

  Writer<msg::HeartbeatPubSubType>& writer_;
  LoopMonitor& loop_;
  Counters& counters_;
  std::chrono::steady_clock::time_point start_;
  msg::Heartbeat beat_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace

int RunService(Service& service, const CommonOptions& options, const std::string& default_name) {
  const std::string name = options.name.empty() ? default_name : options.name;
  SetupLogging(name, options.log_level);
  InstallStopSignals();
  StopToken& stop = ProcessStopToken();

  std::unique_ptr<Node> node;
  try {
    Node::Options node_options;
    node_options.name = name;
    node_options.domain = ResolveDomain(options.domain);
    node_options.robot = ResolveRobot(options.robot);
    node_options.profile_path = ResolveProfilePath(options.profile);
    node = std::make_unique<Node>(node_options);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }

  LoopMonitor loop;
  Counters counters;
  int exit_code = 0;
  {
    HeartbeatThread heartbeat(*node, name, loop, counters);
    ServiceContext context{*node, stop, loop, counters,
                           [&heartbeat](const std::string& d) { heartbeat.SetDetail(d); }};
    spdlog::info("domain {}{} host {} pid {}", node->options().domain,
                 node->options().robot.empty() ? "" : " robot " + node->options().robot, HostName(), getpid());
    try {
      service.OnConfigure(context);
      heartbeat.SetState(msg::STATE_INACTIVE);
      service.OnActivate(context);
      heartbeat.SetState(msg::STATE_ACTIVE);
      exit_code = service.Run(context);
      heartbeat.SetState(msg::STATE_INACTIVE);
      service.OnDeactivate(context);
      service.OnShutdown(context);
      heartbeat.SetState(msg::STATE_FINALIZED);
      // The goodbye must reach the monitors before the participant goes away.
      heartbeat.WaitForAcknowledgments(std::chrono::milliseconds(1000));
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      heartbeat.SetDetail(e.what());
      heartbeat.SetState(msg::STATE_ERROR);
      heartbeat.WaitForAcknowledgments(std::chrono::milliseconds(1000));
      exit_code = 1;
    }
  }
  node.reset();
  return exit_code;
}

}  // namespace pivot::mesh
