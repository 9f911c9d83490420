#include "faults_support.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

#include <pivot_idl/controlPubSubTypes.h>
#include <pivot_idl/estimator.h>
#include <pivot_idl/estimatorPubSubTypes.h>
#include <pivot_idl/operator_apiPubSubTypes.h>
#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>
#include <pivot_idl/safety.h>
#include <pivot_idl/safetyPubSubTypes.h>

#include "pivot/mesh/profiles.h"
#include "pivot/mesh/thread_priority.h"
#include "pivot/operator_gateway/idl_adapters.h"

namespace pivot::faults_test {

namespace api = pivot::api;
namespace ctl = pivot::control;
using pivot::testing::WaitUntil;
namespace prof = pivot::mesh::profile;

// At most this many robot states are kept (200 s of sim time).
constexpr std::size_t kMaxStates = 40000;

Watcher::Watcher(int domain, const std::string& name, Options options)
    : options_(options), node_(pivot::mesh::Node::Options::For(name, domain)) {
  pivot::operator_gateway::LoadOperatorProfiles();
  if (options_.goal_endpoints) {
    goal_writer_ = &node_.CreateWriter<api::MoveBoxGoalPubSubType>("pivot/api/goal", pivot::operator_gateway::kGoalProfile);
    cancel_writer_ =
        &node_.CreateWriter<api::CancelGoalPubSubType>("pivot/api/cancel", pivot::operator_gateway::kGoalProfile);
    state_reader_ = &node_.CreateReader<api::GoalStatePubSubType>(
        "pivot/api/goal_state", pivot::operator_gateway::kGoalStateProfile,
        [this](const api::GoalState& s, const pivot::mesh::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          states_.push_back(s);
        });
  }
  estop_writer_ = &node_.CreateWriter<pivot::safety::EStopPubSubType>("pivot/safety/estop", prof::kLatched);
  node_.CreateReader<ctl::ControlStatusPubSubType>(
      "pivot/control/status", prof::kStream, [this](const ctl::ControlStatus& s, const pivot::mesh::SampleMeta&) {
        const auto now = std::chrono::steady_clock::now();
        std::lock_guard<std::mutex> lock(mutex_);
        status_ = s;
        if (s.estimate_mass_used() && !first_mass_use_) first_mass_use_ = s;
        if (s.hold() != ctl::HOLD_NONE) {
          ++hold_count_[static_cast<int>(s.hold())];
          first_hold_.emplace(static_cast<int>(s.hold()), HoldSeen{s, now, status_count_});
        }
        ++status_count_;
      });
  estimate_writer_ =
      &node_.CreateWriter<pivot::estimator::ObjectEstimatePubSubType>("pivot/estimator/object", prof::kStream);
  node_.CreateReader<pivot::estimator::ObjectEstimatePubSubType>(
      "pivot/estimator/object", prof::kStream,
      [this](const pivot::estimator::ObjectEstimate&, const pivot::mesh::SampleMeta& meta) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++estimates_;
        latest_estimate_writer_ = std::string(meta.publisher_guid);
        estimate_writers_.insert(latest_estimate_writer_);
      });
  if (!options_.robot) return;
  node_.CreateReader<pivot::robot::RobotStatePubSubType>(
      "pivot/robot/state", prof::kStream, [this](const pivot::robot::RobotState& s, const pivot::mesh::SampleMeta&) {
        StateSample x;
        x.step = s.step();
        x.stamp = s.stamp();
        for (int i = 0; i < 30; ++i) x.q[static_cast<std::size_t>(i)] = s.q()[i];
        x.holding = s.holding();
        x.rejects = s.command_rejects();
        const auto now = std::chrono::steady_clock::now();
        std::lock_guard<std::mutex> lock(mutex_);
        if (last_state_wall_ != std::chrono::steady_clock::time_point{})
          max_state_gap_ = std::max(max_state_gap_, std::chrono::duration<double>(now - last_state_wall_).count());
        last_state_wall_ = now;
        if (!robot_.empty() && robot_.back().step == x.step) return;  // a re-sent waiting state
        if (last_new_state_wall_ != std::chrono::steady_clock::time_point{}) {
          const double gap = std::chrono::duration<double>(now - last_new_state_wall_).count();
          const double over[4] = {0.010, 0.015, 0.020, 0.050};
          for (int i = 0; i < 4; ++i) gaps_over_[static_cast<std::size_t>(i)] += gap > over[i];
        }
        last_new_state_wall_ = now;
        if (robot_.size() < kMaxStates) robot_.push_back(x);
      });
  node_.CreateReader<pivot::robot::JointCommandPubSubType>(
      "pivot/robot/command", prof::kStream,
      [this](const pivot::robot::JointCommand& c, const pivot::mesh::SampleMeta&) {
        std::array<double, 30> q{};
        for (int i = 0; i < 30; ++i) q[static_cast<std::size_t>(i)] = c.q()[i];
        std::lock_guard<std::mutex> lock(mutex_);
        if (commands_.size() < kMaxStates) commands_[c.step()] = q;
      });
  node_.CreateReader<pivot::robot::GroundTruthPubSubType>(
      "pivot/sim/ground_truth", prof::kStream,
      [this](const pivot::robot::GroundTruth& t, const pivot::mesh::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex_);
        have_truth_ = true;
        fell_ = fell_ || t.fell();
        truth_base_z_ = t.base().position().z();
      });
}

bool Watcher::Ready(bool need_gateway) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (status_count_ <= 20) return false;
  if (options_.robot && !have_truth_) return false;
  if (need_gateway && options_.goal_endpoints) {
    return goal_writer_->MatchedReaders() > 0 && cancel_writer_->MatchedReaders() > 0 &&
           state_reader_->MatchedWriters() > 0;
  }
  return true;
}

bool Watcher::GatewayMatched() const {
  return options_.goal_endpoints && goal_writer_->MatchedReaders() > 0 && cancel_writer_->MatchedReaders() > 0 &&
         state_reader_->MatchedWriters() > 0;
}

void Watcher::Send(const std::string& id, double x, double y, double yaw, double tol, double yaw_tol) {
  api::MoveBoxGoal g;
  g.goal_id(id);
  g.target().x(x);
  g.target().y(y);
  g.target().yaw(yaw);
  g.position_tolerance(tol);
  g.yaw_tolerance(yaw_tol);
  SendGoal(g);
}

void Watcher::SendGoal(const api::MoveBoxGoal& goal) {
  static_cast<pivot::mesh::Writer<api::MoveBoxGoalPubSubType>*>(goal_writer_)->Write(goal);
}

void Watcher::Cancel(const std::string& id) {
  api::CancelGoal c;
  c.goal_id(id);
  static_cast<pivot::mesh::Writer<api::CancelGoalPubSubType>*>(cancel_writer_)->Write(c);
}

void Watcher::EStop(bool engaged, const std::string& reason, const std::string& source) {
  pivot::safety::EStop e;
  e.source(source);
  e.engaged(engaged);
  e.reason(reason);
  static_cast<pivot::mesh::Writer<pivot::safety::EStopPubSubType>*>(estop_writer_)->Write(e);
}

std::vector<api::GoalState> Watcher::StatesOf(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<api::GoalState> out;
  for (const auto& s : states_)
    if (s.goal_id().to_string() == id) out.push_back(s);
  return out;
}

std::optional<api::GoalState> Watcher::Find(const std::string& id, api::GoalStatus status, std::size_t from) const {
  const auto all = StatesOf(id);
  for (std::size_t i = from; i < all.size(); ++i)
    if (all[i].status() == status) return all[i];
  return std::nullopt;
}

bool Watcher::WaitFor(const std::string& id, api::GoalStatus status, std::chrono::milliseconds timeout,
                      std::size_t from) const {
  return WaitUntil([&] { return Find(id, status, from).has_value(); }, timeout);
}

bool Watcher::WaitAccepted(const std::string& id, std::chrono::milliseconds timeout) const {
  return WaitUntil([&] {
    for (const auto& s : StatesOf(id))
      if (s.status() != api::GOAL_REJECTED) return true;
    return false;
  }, timeout);
}

namespace {
bool IsTerminal(api::GoalStatus s) {
  return s == api::GOAL_SUCCEEDED || s == api::GOAL_ABORTED || s == api::GOAL_CANCELED;
}
}  // namespace

std::optional<api::GoalState> Watcher::Terminal(const std::string& id) const {
  for (const auto& s : StatesOf(id))
    if (IsTerminal(s.status())) return s;
  return std::nullopt;
}

int Watcher::TerminalCount(const std::string& id) const {
  int n = 0;
  for (const auto& s : StatesOf(id)) n += IsTerminal(s.status());
  return n;
}

ctl::ControlStatus Watcher::Status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

long Watcher::StatusCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_count_;
}

void Watcher::PublishEstimate(const pivot::estimator::ObjectEstimate& e) {
  static_cast<pivot::mesh::Writer<pivot::estimator::ObjectEstimatePubSubType>*>(estimate_writer_)->Write(e);
}

std::optional<ctl::ControlStatus> Watcher::FirstEstimateMassUse() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return first_mass_use_;
}

std::optional<Watcher::HoldSeen> Watcher::FirstHold(ctl::ControlHold kind) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = first_hold_.find(static_cast<int>(kind));
  if (it == first_hold_.end()) return std::nullopt;
  return it->second;
}

long Watcher::HoldCount(ctl::ControlHold kind) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = hold_count_.find(static_cast<int>(kind));
  return it == hold_count_.end() ? 0 : it->second;
}

void Watcher::ResetHolds() {
  std::lock_guard<std::mutex> lock(mutex_);
  first_hold_.clear();
}

std::vector<StateSample> Watcher::States() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return robot_;
}

std::optional<StateSample> Watcher::LatestState() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (robot_.empty()) return std::nullopt;
  return robot_.back();
}

double Watcher::LatestStamp() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!robot_.empty()) return robot_.back().stamp;
  return status_.stamp();
}

std::optional<std::array<double, 30>> Watcher::CommandOf(std::uint64_t step) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = commands_.find(step);
  if (it == commands_.end()) return std::nullopt;
  return it->second;
}

bool Watcher::Fell() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fell_;
}

double Watcher::TruthBaseZ() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return truth_base_z_;
}

long Watcher::EstimateCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return estimates_;
}

std::set<std::string> Watcher::EstimateWriters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return estimate_writers_;
}

std::string Watcher::LatestEstimateWriter() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_estimate_writer_;
}

double Watcher::MaxStateGap() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return max_state_gap_;
}

std::array<long, 4> Watcher::StateGapsOver() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return gaps_over_;
}

void Watcher::ResetGap() {
  std::lock_guard<std::mutex> lock(mutex_);
  max_state_gap_ = 0.0;
  gaps_over_ = {};
}

bool Watcher::WaitSim(double dt, std::chrono::milliseconds timeout) const {
  const double t0 = LatestStamp();
  return WaitUntil([&] { return LatestStamp() >= t0 + dt; }, timeout);
}

bool Watcher::WaitPhase(ctl::ControlPhase phase, std::chrono::milliseconds timeout) const {
  return WaitUntil([&] { return Status().phase() == phase; }, timeout);
}

std::string DefaultProfileOnTransport(const std::string& transport_id, const std::string& descriptors) {
  std::string mesh = pivot::testing::ReadFile(pivot::testing::SourceDir() + "/deploy/profiles/pivot_default.xml");
  const std::string participant = "<participant profile_name=\"pivot.participant\" is_default_profile=\"true\">";
  const auto at = mesh.find(participant);
  const auto rtps = mesh.find("<rtps>", at);
  const auto profiles = mesh.find("<profiles>");
  if (at == std::string::npos || rtps == std::string::npos || profiles == std::string::npos) return {};
  mesh.insert(rtps + 6, "\n        <userTransports><transport_id>" + transport_id +
                            "</transport_id></userTransports>"
                            "\n        <useBuiltinTransports>false</useBuiltinTransports>");
  mesh.insert(profiles + 10, descriptors);
  return mesh;
}

std::string WriteUdpOnlyProfile(const std::string& dir) {
  const std::string xml = DefaultProfileOnTransport(
      "pivot_udp", "\n    <transport_descriptors><transport_descriptor><transport_id>pivot_udp</transport_id>"
                   "<type>UDPv4</type></transport_descriptor></transport_descriptors>");
  if (xml.empty()) return {};
  const std::string path = dir + "/udp_only.xml";
  std::ofstream(path) << xml;
  return path;
}

Mesh::Mesh(const std::string& tag)
    : dir_(pivot::testing::MakeTempDir("pivot_faults_" + tag)), udp_profile_(WriteUdpOnlyProfile(dir_)) {
  if (udp_profile_.empty())
    throw std::runtime_error("deploy/profiles/pivot_default.xml has no pivot.participant <rtps>");
}

pivot::testing::Subprocess& Mesh::Start(std::vector<std::string> argv, const std::string& name,
                                        std::vector<std::pair<std::string, std::string>> env) {
  const std::string key = name.empty() ? argv[0] : name;
  const std::string log = dir_ + "/" + key + ".log";
  if (std::none_of(env.begin(), env.end(), [](const auto& kv) { return kv.first == "PIVOT_PROFILE"; }))
    env.emplace_back("PIVOT_PROFILE", udp_profile_);
  procs_[key] = std::make_unique<pivot::testing::Subprocess>(std::move(argv), std::move(env), log);
  if (std::find(order_.begin(), order_.end(), key) == order_.end()) order_.push_back(key);
  return *procs_[key];
}

void Mesh::StartScene(int domain, bool estimator, const std::string& mode) {
  const std::string d = std::to_string(domain);
  std::vector<std::string> prefix;
  const char* rt = std::getenv("PIVOT_FAULTS_RT_PRIORITY");
  const std::string fifo = std::to_string(pivot::mesh::kControlLoopPriority);
  realtime_priority_ = mode == "realtime" && !(rt && std::string(rt) == "0") &&
                       std::system(("chrt --fifo " + fifo + " true >/dev/null 2>&1").c_str()) == 0;
  if (realtime_priority_) prefix = {"chrt", "--fifo", fifo};
  auto with = [&](std::vector<std::string> argv) {
    if (!prefix.empty()) argv[0] = pivot::testing::BinDir() + "/" + argv[0];
    argv.insert(argv.begin(), prefix.begin(), prefix.end());
    return argv;
  };
  Start(with({"hrp2_gateway", "--domain", d, "--mode", mode, "--seed", "1", "--force-noise", "0.5", "--box-size",
              "0.2", "0.35", "1.2", "--box-mass", "3", "--box-pose", "0.38", "0", "0", "--box-friction", "0.5"}),
        "hrp2_gateway");
  Start(with({"pivot_control", "--domain", d, "--robot-mode", mode}), "pivot_control");
  if (estimator && access((pivot::testing::BinDir() + "/pivot_estimator").c_str(), X_OK) == 0)
    Start({"pivot_estimator", "--domain", d});
  Start({"operator_gateway", "--domain", d, "--box-size", "0.2", "0.35", "1.2", "--box-pose", "0.38", "0", "0",
         "--box-mass", "3"});
}

pivot::testing::Subprocess& Mesh::Get(const std::string& name) { return *procs_.at(name); }

bool Mesh::Running(const std::string& name) {
  auto& p = Get(name);
  if (!p.running()) return false;
  p.Wait(std::chrono::milliseconds(0));  // reap if it ended
  return p.running();
}

std::string Mesh::LogOf(const std::string& name) const {
  const auto it = procs_.find(name);
  return it == procs_.end() ? std::string() : it->second->Output();
}

std::string Mesh::Logs() const {
  std::string all;
  for (const auto& name : order_) {
    const std::string out = LogOf(name);
    all += "---- " + name + "\n" + out.substr(out.size() > 5000 ? out.size() - 5000 : 0);
  }
  return all + "\n(logs in " + dir_ + ")";
}

double MaxStepChange(const std::vector<StateSample>& states, std::uint64_t from_step, std::uint64_t to_step,
                     int* joint) {
  double worst = 0.0;
  for (std::size_t k = 1; k < states.size(); ++k) {
    const auto& a = states[k - 1];
    const auto& b = states[k];
    if (b.step != a.step + 1 || a.step < from_step || b.step > to_step) continue;
    for (int i = 0; i < 30; ++i) {
      const double d = std::abs(b.q[static_cast<std::size_t>(i)] - a.q[static_cast<std::size_t>(i)]);
      if (d > worst) {
        worst = d;
        if (joint) *joint = i;
      }
    }
  }
  return worst;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace pivot::faults_test
