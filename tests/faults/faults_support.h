#pragma once
// What the fault tests share: the test's DDS presence on the mesh (operator endpoints, an e-stop
// writer, read-only views of controller status, robot state, joint commands, estimates and
// simulator truth) and the mesh's processes by name. Ground truth is read HERE, by the test, to
// check that the robot did not fall; the services never read it.
#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <pivot_idl/control.h>
#include <pivot_idl/estimator.h>
#include <pivot_idl/operator_api.h>

#include "pivot/mesh/node.h"
#include "pivot/testing/subprocess.h"

namespace pivot::faults_test {

// Every fault test runs on this one domain, one test at a time (CTest RESOURCE_LOCK): tests/README
// gives 70-72 and 74-79 to the console and Cyclone tests, 73 is the free one of the 70s.
constexpr int kDomain = 73;

struct StateSample {
  std::uint64_t step = 0;
  double stamp = 0.0;
  std::array<double, 30> q{};
  bool holding = false;
  std::uint64_t rejects = 0;
};

class Watcher {
 public:
  struct Options {
    bool goal_endpoints = true;  // goal/cancel writers and the goal_state reader
    bool robot = true;           // robot state, commands, truth
  };
  Watcher(int domain, const std::string& name, Options options);
  explicit Watcher(int domain, const std::string& name = "faults_test") : Watcher(domain, name, Options()) {}

  // Status flowing, truth seen, the gateway's API endpoints matched (when asked for).
  bool Ready(bool need_gateway = true) const;
  // The gateway's goal, cancel and goal_state endpoints matched ours.
  bool GatewayMatched() const;

  void Send(const std::string& id, double x, double y, double yaw, double tol = 0.0, double yaw_tol = 0.0);
  void SendGoal(const pivot::api::MoveBoxGoal& goal);
  void Cancel(const std::string& id);
  void EStop(bool engaged, const std::string& reason, const std::string& source = "faults_test");

  std::vector<pivot::api::GoalState> StatesOf(const std::string& id) const;
  std::optional<pivot::api::GoalState> Find(const std::string& id, pivot::api::GoalStatus status,
                                            std::size_t from = 0) const;
  bool WaitFor(const std::string& id, pivot::api::GoalStatus status, std::chrono::milliseconds timeout,
               std::size_t from = 0) const;
  // The gateway took the goal: any state of `id` but REJECTED. goal_state is keep-last 1 per
  // goal (DESIGN §3), so an ACCEPTED that the EXECUTING right after it supersedes before it
  // reaches this reader (its writer matched us late, or a lost packet's repair came late) is
  // never delivered; the later state says the same.
  bool WaitAccepted(const std::string& id, std::chrono::milliseconds timeout) const;
  // The id's terminal state, if it has one.
  std::optional<pivot::api::GoalState> Terminal(const std::string& id) const;
  int TerminalCount(const std::string& id) const;

  pivot::control::ControlStatus Status() const;
  long StatusCount() const;
  // The first controller status of a hold kind (ControlStatus.hold), when it arrived and how
  // many statuses came before it.
  struct HoldSeen {
    pivot::control::ControlStatus status;
    std::chrono::steady_clock::time_point wall;
    long index = 0;
  };
  std::optional<HoldSeen> FirstHold(pivot::control::ControlHold kind) const;
  // Statuses that said a hold of this kind so far.
  long HoldCount(pivot::control::ControlHold kind) const;
  // Forget the first holds seen (FirstHold then answers from here on; counts stay).
  void ResetHolds();
  // Robot state samples in arrival order (re-sent states included once per step).
  std::vector<StateSample> States() const;
  std::optional<StateSample> LatestState() const;
  double LatestStamp() const;
  // Joint command of `step`, if seen.
  std::optional<std::array<double, 30>> CommandOf(std::uint64_t step) const;
  bool Fell() const;
  double TruthBaseZ() const;
  // Publishes an object estimate (pivot/estimator/object) as the estimator would.
  void PublishEstimate(const pivot::estimator::ObjectEstimate& e);
  // The first controller status that said it runs on the estimate's mass, if any.
  std::optional<pivot::control::ControlStatus> FirstEstimateMassUse() const;
  // Estimates (pivot/estimator/object): count and the distinct writers they came from.
  long EstimateCount() const;
  std::set<std::string> EstimateWriters() const;
  std::string LatestEstimateWriter() const;

  // Longest wall-clock gap between two robot states received (re-sent waiting states count) [s];
  // ResetGap starts a new measurement.
  double MaxStateGap() const;
  // Gaps between two new robot states (re-sent states not counted) longer than 10, 15, 20 and
  // 50 ms since the last ResetGap.
  std::array<long, 4> StateGapsOver() const;
  void ResetGap();
  bool WaitSim(double dt, std::chrono::milliseconds timeout) const;
  bool WaitPhase(pivot::control::ControlPhase phase, std::chrono::milliseconds timeout) const;

  pivot::mesh::Node& node() { return node_; }

 private:
  mutable std::mutex mutex_;
  std::vector<pivot::api::GoalState> states_;
  pivot::control::ControlStatus status_;
  long status_count_ = 0;
  std::map<int, HoldSeen> first_hold_;
  std::map<int, long> hold_count_;
  std::vector<StateSample> robot_;
  std::map<std::uint64_t, std::array<double, 30>> commands_;
  bool have_truth_ = false, fell_ = false;
  std::chrono::steady_clock::time_point last_state_wall_{};
  double max_state_gap_ = 0.0;
  std::chrono::steady_clock::time_point last_new_state_wall_{};
  std::array<long, 4> gaps_over_{};
  double truth_base_z_ = 0.0;
  long estimates_ = 0;
  std::optional<pivot::control::ControlStatus> first_mass_use_;
  pivot::mesh::WriterBase* estimate_writer_ = nullptr;
  std::set<std::string> estimate_writers_;
  std::string latest_estimate_writer_;
  Options options_;
  pivot::mesh::Node node_;
  pivot::mesh::WriterBase* goal_writer_ = nullptr;
  pivot::mesh::WriterBase* cancel_writer_ = nullptr;
  pivot::mesh::WriterBase* estop_writer_ = nullptr;
  pivot::mesh::ReaderBase* state_reader_ = nullptr;
};

// The mesh's default profile file (deploy/profiles/pivot_default.xml) with the participant on
// `transport_id` only (no builtin transports: no shared memory); `descriptors` is inserted after
// <profiles> (may be empty). Returns "" if the file has no pivot.participant <rtps>.
std::string DefaultProfileOnTransport(const std::string& transport_id, const std::string& descriptors);

// Writes `dir`/udp_only.xml, the default profile on one UDPv4 transport; returns its path ("" as
// DefaultProfileOnTransport).
std::string WriteUdpOnlyProfile(const std::string& dir);

// The mesh's processes by name; logs in one fresh folder. Destruction SIGKILLs what still runs.
// Every process runs on the UDP-only profile (PIVOT_PROFILE, unless `env` or a --profile flag
// names another): each case SIGKILLs processes, and over Fast DDS's shared-memory transport a
// process started after a SIGKILL on the same domain can match every writer and still get no
// data (known Fast DDS SHM issue, e.g. eProsima/Fast-DDS#5053, #2811). It hit the restarted
// estimator in one CI run and, once, a fresh lockstep robot in the garbage case (never stepped).
class Mesh {
 public:
  explicit Mesh(const std::string& tag);
  // Starts argv[0] under `name` (default: argv[0]).
  pivot::testing::Subprocess& Start(std::vector<std::string> argv, const std::string& name = "",
                                    std::vector<std::pair<std::string, std::string>> env = {});
  // The scene of tests/operator_gateway: hrp2_gateway (lockstep, the paper's box at 0.38 m),
  // pivot_control, optionally pivot_estimator, operator_gateway. `mode` "realtime": the robot
  // gateway runs on the wall clock and the controller is told so (--robot-mode).
  // In realtime, hrp2_gateway and pivot_control run at SCHED_FIFO priority 10 (`chrt`) when
  // this process may set it and PIVOT_FAULTS_RT_PRIORITY is not 0: a realtime robot's I/O and
  // control loop would, and on this 2-core machine shared with compilers the normal scheduler
  // left 15 ms holes in the state stream (README.md). realtime_priority() says which was used.
  void StartScene(int domain, bool estimator, const std::string& mode = "lockstep");
  bool realtime_priority() const { return realtime_priority_; }
  pivot::testing::Subprocess& Get(const std::string& name);
  bool Running(const std::string& name);
  std::string Logs() const;
  std::string LogOf(const std::string& name) const;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::string udp_profile_;
  bool realtime_priority_ = false;
  std::vector<std::string> order_;
  std::map<std::string, std::unique_ptr<pivot::testing::Subprocess>> procs_;
};

// Largest |q_i(k+1) - q_i(k)| over consecutive steps of `states` with step >= from_step (pairs
// with a missing step between them are skipped). Sets *joint to the joint index.
double MaxStepChange(const std::vector<StateSample>& states, std::uint64_t from_step, std::uint64_t to_step,
                     int* joint = nullptr);

double Seconds(std::chrono::steady_clock::time_point since);

}  // namespace pivot::faults_test
