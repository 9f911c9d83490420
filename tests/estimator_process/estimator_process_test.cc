// pivot_estimator as a process: a synthetic pivot run on DDS in, pivot/estimator/object out.
// Domains 50-55 (tests/README.md).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <fstream>
#include <map>
#include <mutex>
#include <set>

#include <pivot_idl/estimatorPubSubTypes.h>

#include "pivot/mesh/health_monitor.h"
#include "pivot/mesh/node.h"
#include "pivot/mesh/profiles.h"
#include "pivot/testing/subprocess.h"
#include "synthetic_run.h"

namespace {

using namespace std::chrono_literals;
using pivot::estimator::ObjectEstimate;
using pivot::pivot_estimator::synthetic::RunConfig;
using pivot::pivot_estimator::synthetic::RunSynthesizer;
using pivot::testing::Subprocess;
using pivot::testing::WaitUntil;

const pivot::robot_model::Model& Robot() {
  static const pivot::robot_model::Model m = pivot::robot_model::LoadModel(pivot::robot_model::DefaultUrdfPath());
  return m;
}

// Collects every ObjectEstimate of the domain.
class EstimateListener {
 public:
  explicit EstimateListener(int domain) : node_(OptionsFor(domain, this)) {
    reader_ = &node_.CreateReader<pivot::estimator::ObjectEstimatePubSubType>(
        "pivot/estimator/object", pivot::mesh::profile::kStream,
        [this](const ObjectEstimate& e, const pivot::mesh::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          all_.push_back(e);
        },
        MatchEvents());
  }
  pivot::mesh::Node& node() { return node_; }
  // Topics of every endpoint seen in discovery (this process's and the others').
  std::set<std::string> Topics() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return topics_;
  }
  // The estimator's writer matched: from now on no estimate is missed (volatile reader).
  bool WaitMatched() const { return reader_->WaitForWriters(1, std::chrono::seconds(30)); }
  // Writers this reader has matched since it was created, counting each new match once. A
  // killed writer stays matched until its participant's lease runs out, so the matched count
  // alone cannot tell that a restarted estimator's writer has been matched too.
  bool WaitForMatches(int n) const {
    return WaitUntil([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return matches_ >= n;
    }, std::chrono::seconds(30));
  }
  std::vector<ObjectEstimate> All() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return all_;
  }
  bool Reached(std::uint64_t step) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return !all_.empty() && all_.back().step() >= step;
  }

 private:
  static pivot::mesh::Node::Options OptionsFor(int domain, EstimateListener* self) {
    auto o = pivot::mesh::Node::Options::For("estimator_process_test", domain);
    o.on_discovery = [self](const pivot::mesh::DiscoveredEndpoint& e) {
      std::lock_guard<std::mutex> lock(self->mutex_);
      self->topics_.insert(e.topic);
    };
    return o;
  }
  pivot::mesh::ReaderEvents MatchEvents() {
    pivot::mesh::ReaderEvents ev;
    ev.on_matched = [this](int matched) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (matched > matched_now_) ++matches_;
      matched_now_ = matched;
    };
    return ev;
  }
  // Declared before the node: its DDS threads call back into them until it is destroyed.
  mutable std::mutex mutex_;
  std::vector<ObjectEstimate> all_;
  std::set<std::string> topics_;
  int matched_now_ = 0, matches_ = 0;
  pivot::mesh::Node node_;
  pivot::mesh::ReaderBase* reader_ = nullptr;
};

int ExitCode(Subprocess& p, std::chrono::milliseconds timeout) {
  const auto status = p.Wait(timeout);
  if (!status) return -1000;
  return WIFEXITED(*status) ? WEXITSTATUS(*status) : -WTERMSIG(*status);
}

std::vector<std::string> Estimator(int domain, const std::string& name) {
  return {"pivot_estimator", "--domain", std::to_string(domain), "--name", name};
}

std::vector<std::string> Publisher(int domain, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv = {"estimator_synth_publisher", "--domain", std::to_string(domain)};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

// The estimator's readers matched the publisher's writers (its own log says so).
bool Subscribed(const Subprocess& est) {
  const std::string out = est.Output();
  // The estimator's writer must have matched both readers of the estimates as well (this test's
  // listener and the publisher, which paces itself on them): a reader seeing the writer is not
  // enough (once, in CI, the first 7 estimates went to nobody).
  const bool heard = out.find("pivot/estimator/object: 2 reader(s) matched") != std::string::npos;
  return heard && out.find("pivot/robot/state: 1 writer(s) matched") != std::string::npos &&
         out.find("pivot/control/status: 1 writer(s) matched") != std::string::npos &&
         out.find("pivot/control/plan (latched): 1 writer(s) matched") != std::string::npos;
}

// The publisher holds step 0 until the estimator is subscribed, so no sample is published
// before both ends of both topics have matched (the publisher itself waits for its side).
std::vector<std::string> Gated(const std::string& gate_file, std::vector<std::string> extra = {}) {
  extra.insert(extra.end(), {"--gate-step", "0", "--gate-file", gate_file});
  return extra;
}
void OpenGate(const Subprocess& est, const std::string& gate_file) {
  ASSERT_TRUE(WaitUntil([&] { return Subscribed(est); }, 30s)) << est.Output();
  std::ofstream(gate_file) << "go\n";
}

// Last step of the default run (the synthesizer's own timing, no IK needed).
struct RunSteps {
  std::uint64_t pivot_start, pivot_end, last;
  std::vector<std::uint64_t> cycle_end;
};
RunSteps StepsOf(const RunConfig& c) {
  RunSynthesizer s(Robot(), c);
  RunSteps r{s.pivot_start_step(), s.pivot_end_step(), c.first_step + static_cast<std::uint64_t>(s.num_samples() - 1), {}};
  for (int k = 0; k < c.cycles; ++k) r.cycle_end.push_back(s.cycle_end_step(k));
  return r;
}

void ExpectPaperBounds(const ObjectEstimate& e, const RunConfig& c) {
  EXPECT_TRUE(e.valid()) << e.message().to_string();
  EXPECT_TRUE(e.mass_observable()) << e.message().to_string();
  EXPECT_TRUE(e.com_observable()) << e.message().to_string();
  EXPECT_NEAR(e.mass(), c.mass, 0.03 * c.mass);
  EXPECT_LT(std::hypot(e.com()[0] - c.com.x(), e.com()[1] - c.com.y()), 0.01)
      << "CoM (" << e.com()[0] << ", " << e.com()[1] << ")";
  // Grasp offsets: contact point minus the nominal grasp point, within 5 mm of the truth.
  const auto model = pivot::pivot_estimator::ModelForPlan(c.plan);
  const pivot::estimator::GraspOffset* g[2] = {&e.grasp_right(), &e.grasp_left()};
  for (int h = 0; h < 2; ++h) {
    const Eigen::Vector3d truth = c.grasp[h].contact_point - model.NominalContactPoint(static_cast<pivot::estimation::Hand>(h));
    const Eigen::Vector3d est(g[h]->position()[0], g[h]->position()[1], g[h]->position()[2]);
    EXPECT_TRUE(g[h]->observable()) << h;
    EXPECT_LT((est - truth).norm(), 0.005) << "hand " << h << ": " << est.transpose() << " vs " << truth.transpose();
  }
  std::printf("step %llu: mass %.4f +- %.4f kg, CoM (%.4f, %.4f, %.4f), rms %.2f, window %d, rejected %llu: %s\n",
              static_cast<unsigned long long>(e.step()), e.mass(), e.mass_std(), e.com()[0], e.com()[1], e.com()[2],
              e.residual_rms(), static_cast<int>(e.window_samples()),
              static_cast<unsigned long long>(e.samples_rejected()), e.message().to_string().c_str());
}

TEST(EstimatorProcess, IdentifiesTheBoxOfALivePivotRun) {
  const int domain = 50;
  const std::string dir = pivot::testing::MakeTempDir("pivot_estimator_live");
  const RunConfig config;
  const RunSteps steps = StepsOf(config);
  EstimateListener listener(domain);
  Subprocess est(Estimator(domain, "est50"), {}, dir + "/estimator.log");
  ASSERT_TRUE(listener.WaitMatched()) << est.Output();
  Subprocess pub(Publisher(domain, Gated(dir + "/gate0")), {}, dir + "/publisher.log");
  OpenGate(est, dir + "/gate0");
  ASSERT_EQ(ExitCode(pub, 50s), 0) << pub.Output() << est.Output();
  ASSERT_TRUE(WaitUntil([&] { return listener.Reached(steps.last - 19); }, 20s)) << est.Output();

  const auto all = listener.All();
  // Estimates at 10 Hz of sim time: one per 20 steps, none missing, from the first step.
  ASSERT_GT(all.size(), 100u);
  EXPECT_EQ(all.front().step(), 0u);
  for (std::size_t i = 1; i < all.size(); ++i) {
    EXPECT_EQ(all[i].step() - all[i - 1].step(), 20u) << i;
    EXPECT_NEAR(all[i].stamp(), all[i].step() * 0.005, 1e-9);
  }
  // Before the first pivot: inertia flagged unobservable, with a message saying so.
  int before = 0;
  for (const auto& e : all) {
    if (e.step() >= steps.pivot_start) break;
    ++before;
    EXPECT_FALSE(e.mass_observable()) << e.step();
    EXPECT_FALSE(e.com_observable()) << e.step();
    EXPECT_NE(e.message().to_string().find("not observable"), std::string::npos) << e.message().to_string();
  }
  EXPECT_GE(before, 14);
  ExpectPaperBounds(all.back(), config);
  EXPECT_EQ(all.back().samples_rejected(), 0u);

  // The counters are on the heartbeat (what `pivot status` prints).
  pivot::mesh::HealthMonitor monitor(listener.node());
  auto counter = [&](const std::string& name) -> std::uint64_t {
    for (const auto& [key, p] : monitor.Processes()) {
      if (p.last.name().to_string() != "est50") continue;
      for (const auto& c : p.last.counters()) {
        if (c.name().to_string() == name) return c.value();
      }
    }
    return 0;
  };
  EXPECT_TRUE(WaitUntil([&] { return counter("samples") > 2000 && counter("updates") > 100; }, 20s))
      << "samples " << counter("samples") << ", updates " << counter("updates");
  EXPECT_EQ(counter("rejected"), 0u);
  // It works from sensors and kinematics only: no endpoint on the simulator's truth.
  const auto topics = listener.Topics();
  EXPECT_TRUE(topics.count("pivot/robot/state") && topics.count("pivot/estimator/object"));
  EXPECT_EQ(topics.count("pivot/sim/ground_truth"), 0u);
  est.Signal(SIGINT);
  EXPECT_EQ(ExitCode(est, 20s), 0) << est.Output();
}

TEST(EstimatorProcess, NanAndSpikeSamplesAreRejectedWithoutCorruptingTheEstimate) {
  const int domain = 51;
  const std::string dir = pivot::testing::MakeTempDir("pivot_estimator_bad");
  const RunConfig config;
  const RunSteps steps = StepsOf(config);
  const std::uint64_t mid = (steps.pivot_start + steps.pivot_end) / 2;
  EstimateListener listener(domain);
  Subprocess est(Estimator(domain, "est51"), {}, dir + "/estimator.log");
  ASSERT_TRUE(listener.WaitMatched()) << est.Output();
  Subprocess pub(Publisher(domain, Gated(dir + "/gate0", {"--nan-step", std::to_string(steps.pivot_start + 100),
                                                          "--spike-step", std::to_string(mid), std::to_string(mid + 333)})),
                 {}, dir + "/publisher.log");
  OpenGate(est, dir + "/gate0");
  ASSERT_EQ(ExitCode(pub, 50s), 0) << pub.Output() << est.Output();
  ASSERT_TRUE(WaitUntil([&] { return listener.Reached(steps.last - 19); }, 20s)) << est.Output();
  const auto all = listener.All();
  EXPECT_EQ(all.back().samples_rejected(), 3u);
  for (const auto& e : all) {
    EXPECT_TRUE(std::isfinite(e.mass()) && std::isfinite(e.com()[0]) && std::isfinite(e.com()[1])) << e.step();
  }
  ExpectPaperBounds(all.back(), config);
  EXPECT_NE(est.Output().find("rejected"), std::string::npos);
  est.Signal(SIGINT);
  EXPECT_EQ(ExitCode(est, 20s), 0) << est.Output();
}

// The same estimates, field by field. The covariance may differ in the last bits between
// processes (Ceres orders blocks by address), so the standard deviations are compared to 1e-9.
void ExpectSameEstimates(const std::vector<ObjectEstimate>& a, const std::vector<ObjectEstimate>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(a[i].step(), b[i].step());
    EXPECT_EQ(a[i].stamp(), b[i].stamp());
    EXPECT_EQ(a[i].mass(), b[i].mass());
    EXPECT_EQ(a[i].com(), b[i].com());
    EXPECT_EQ(a[i].grasp_right().position(), b[i].grasp_right().position());
    EXPECT_EQ(a[i].grasp_left().rotation(), b[i].grasp_left().rotation());
    EXPECT_EQ(a[i].mass_observable(), b[i].mass_observable());
    EXPECT_EQ(a[i].com_observable(), b[i].com_observable());
    EXPECT_EQ(a[i].residual_rms(), b[i].residual_rms());
    EXPECT_EQ(a[i].window_samples(), b[i].window_samples());
    EXPECT_EQ(a[i].samples_rejected(), b[i].samples_rejected());
    EXPECT_EQ(a[i].message().to_string(), b[i].message().to_string());
    EXPECT_NEAR(a[i].mass_std(), b[i].mass_std(), 1e-9 * a[i].mass_std());
  }
}


TEST(EstimatorProcess, TwoRunsOfTheSameStreamGiveTheSameEstimates) {
  const int domain = 52;
  const std::string dir = pivot::testing::MakeTempDir("pivot_estimator_determinism");
  const RunSteps steps = StepsOf(RunConfig());
  std::vector<std::vector<ObjectEstimate>> runs;
  for (int r = 0; r < 2; ++r) {
    EstimateListener listener(domain);
    Subprocess est(Estimator(domain, "est52"), {}, dir + "/estimator" + std::to_string(r) + ".log");
    ASSERT_TRUE(listener.WaitMatched()) << est.Output();
    const std::string gate = dir + "/gate" + std::to_string(r);
    Subprocess pub(Publisher(domain, Gated(gate, {"--seed", "4"})), {}, dir + "/publisher" + std::to_string(r) + ".log");
    OpenGate(est, gate);
    ASSERT_EQ(ExitCode(pub, 50s), 0) << pub.Output() << est.Output();
    ASSERT_TRUE(WaitUntil([&] { return listener.Reached(steps.last - 19); }, 20s)) << est.Output();
    est.Signal(SIGINT);
    EXPECT_EQ(ExitCode(est, 20s), 0) << est.Output();
    runs.push_back(listener.All());
  }
  const auto& a = runs[0];
  ExpectSameEstimates(a, runs[1]);
  ExpectPaperBounds(a.back(), RunConfig());
}

TEST(EstimatorProcess, ARestartedEstimatorRecoversFromTheLiveStream) {
  const int domain = 53;
  const std::string dir = pivot::testing::MakeTempDir("pivot_estimator_restart");
  RunConfig config;
  config.cycles = 2;
  const RunSteps steps = StepsOf(config);
  const std::uint64_t gate = steps.cycle_end[0] + 20;  // resting between the cycles
  const std::string gate_file = dir + "/gate";
  EstimateListener listener(domain);
  auto first = std::make_unique<Subprocess>(Estimator(domain, "est53"), std::vector<std::pair<std::string, std::string>>{},
                                            dir + "/estimator1.log");
  ASSERT_TRUE(listener.WaitMatched()) << first->Output();
  Subprocess pub(Publisher(domain, Gated(dir + "/gate0", {"--cycles", "2", "--gate-step", std::to_string(gate),
                                                          "--gate-file", gate_file})),
                 {}, dir + "/publisher.log");
  OpenGate(*first, dir + "/gate0");
  ASSERT_TRUE(WaitUntil([&] { return pub.Output().find("gate: waiting at step " + std::to_string(gate)) != std::string::npos; }, 50s))
      << pub.Output();
  ASSERT_TRUE(WaitUntil([&] { return listener.Reached(gate - 20); }, 20s)) << first->Output();
  const ObjectEstimate before_kill = listener.All().back();
  ExpectPaperBounds(before_kill, config);  // the first cycle was enough for it

  // Kill it hard in the middle of the run and start a new one.
  first->Signal(SIGKILL);
  ASSERT_EQ(ExitCode(*first, 10s), -SIGKILL);
  Subprocess second(Estimator(domain, "est53b"), {}, dir + "/estimator2.log");
  // The writer seeing this listener is not enough: until the listener's reader has matched the
  // new writer too it drops what it is sent, and gets back only the writer's last 16 (its
  // history depth). Once, in CI, that left 16 estimates of the second cycle.
  ASSERT_TRUE(listener.WaitForMatches(2)) << second.Output();
  OpenGate(second, gate_file);
  ASSERT_EQ(ExitCode(pub, 50s), 0) << pub.Output() << second.Output();
  ASSERT_TRUE(WaitUntil([&] { return listener.Reached(steps.last - 19); }, 20s)) << second.Output();

  std::vector<ObjectEstimate> after;
  for (const auto& e : listener.All()) {
    if (e.step() >= gate) after.push_back(e);
  }
  ASSERT_GT(after.size(), 50u);
  // A fresh estimator: it starts from nothing (flagged), learns the plan from the latched topic,
  // and after the second cycle meets the same bounds.
  EXPECT_FALSE(after.front().mass_observable()) << after.front().message().to_string();
  EXPECT_NE(second.Output().find("plan 'synthetic'"), std::string::npos) << second.Output();
  ExpectPaperBounds(after.back(), config);
  second.Signal(SIGINT);
  EXPECT_EQ(ExitCode(second, 20s), 0) << second.Output();
}


TEST(EstimatorProcess, AReplayOfTheRecordedStateAndStatusGivesTheSameEstimates) {
  const std::string dir = pivot::testing::MakeTempDir("pivot_estimator_replay");
  const std::string file = dir + "/run.mcap";
  // 400 idle steps (no plan) first: a replay reader that matches a moment after the replayed
  // writer misses only those.
  RunConfig config;
  config.first_step = 400;
  const RunSteps steps = StepsOf(config);
  const std::vector<std::string> topics = {"pivot/robot/state", "pivot/control/status", "pivot/control/plan"};
  std::vector<ObjectEstimate> live, replayed;
  {
    // Domain 54: a live run, its inputs recorded.
    const int domain = 54;
    EstimateListener listener(domain);
    Subprocess est(Estimator(domain, "est54"), {}, dir + "/estimator_live.log");
    ASSERT_TRUE(listener.WaitMatched()) << est.Output();
    Subprocess recorder({"pivot", "--domain", std::to_string(domain), "record", "-o", file, "--topics", topics[0],
                         topics[1], topics[2]},
                        {}, dir + "/recorder.log");
    Subprocess pub(Publisher(domain, Gated(dir + "/gate0", {"--wait-readers", "2", "--lead-in", "400"})), {}, dir + "/publisher.log");
    ASSERT_TRUE(WaitUntil(
        [&] {
          const std::string out = recorder.Output();
          for (const auto& t : topics) {
            if (out.find("recording " + t) == std::string::npos) return false;
          }
          return true;
        },
        60s))
        << recorder.Output();
    OpenGate(est, dir + "/gate0");
    ASSERT_EQ(ExitCode(pub, 50s), 0) << pub.Output() << est.Output();
    ASSERT_TRUE(WaitUntil([&] { return listener.Reached(steps.last - 19); }, 20s)) << est.Output();
    recorder.Signal(SIGINT);
    ASSERT_EQ(ExitCode(recorder, 20s), 0) << recorder.Output();  // 0: nothing dropped or lost
    est.Signal(SIGINT);
    EXPECT_EQ(ExitCode(est, 20s), 0) << est.Output();
    live = listener.All();
  }
  {
    // Domain 55: the recording replayed into a fresh estimator.
    const int domain = 55;
    EstimateListener listener(domain);
    Subprocess est(Estimator(domain, "est55"), {}, dir + "/estimator_replay.log");
    ASSERT_TRUE(listener.WaitMatched()) << est.Output();
    const auto replay = pivot::testing::RunCommand(
        {"pivot", "--domain", std::to_string(domain), "replay", file, "--rate", "0.5", "--min-readers", "1", "--wait", "30"},
        {}, 60s);
    ASSERT_EQ(replay.exit_code, 0) << replay.output;
    ASSERT_TRUE(WaitUntil([&] { return listener.Reached(steps.last - 19); }, 20s)) << est.Output();
    est.Signal(SIGINT);
    EXPECT_EQ(ExitCode(est, 20s), 0) << est.Output();
    replayed = listener.All();
  }
  ASSERT_FALSE(live.empty());
  EXPECT_EQ(live.front().step(), 400u);
  ExpectSameEstimates(live, replayed);
  ExpectPaperBounds(replayed.back(), config);
}

}  // namespace
