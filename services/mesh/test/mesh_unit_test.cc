#include <gtest/gtest.h>
#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>
#include <pivot_idl/health.h>
#include <pivot_idl/healthPubSubTypes.h>
#include <pivot_idl/safety.h>
#include <pivot_idl/safetyPubSubTypes.h>

#include "pivot/mesh/domain.h"
#include "pivot/mesh/errors.h"
#include "pivot/mesh/loop_stats.h"
#include "pivot/mesh/health_monitor.h"
#include "pivot/mesh/node.h"
#include "pivot/mesh/profiles.h"
#include "pivot/mesh/thread_priority.h"

namespace pivot::mesh {
namespace {

// Private DDS domain of this test executable (see tests/README.md for the allocation).
constexpr int kDomain = 11;

std::string WriteTemp(const std::string& content) {
  char path[] = "/tmp/pivot_profile_XXXXXX.xml";
  int fd = mkstemps(path, 4);
  EXPECT_GE(fd, 0);
  EXPECT_EQ(write(fd, content.data(), content.size()), static_cast<ssize_t>(content.size()));
  close(fd);
  return path;
}

TEST(Domain, FlagBeatsEnvironmentBeatsDefault) {
  unsetenv("PIVOT_DOMAIN");
  EXPECT_EQ(ResolveDomain(std::nullopt), 0);
  setenv("PIVOT_DOMAIN", "17", 1);
  EXPECT_EQ(ResolveDomain(std::nullopt), 17);
  EXPECT_EQ(ResolveDomain(5), 5);
  setenv("PIVOT_DOMAIN", "abc", 1);
  try {
    ResolveDomain(std::nullopt);
    FAIL() << "no error for PIVOT_DOMAIN=abc";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("PIVOT_DOMAIN"), std::string::npos) << e.what();
  }
  setenv("PIVOT_DOMAIN", "400", 1);
  EXPECT_THROW(ResolveDomain(std::nullopt), MeshError);
  unsetenv("PIVOT_DOMAIN");
}

TEST(Robot, FlagBeatsEnvironmentAndBadNamesAreRefusedWithTheirSource) {
  unsetenv("PIVOT_ROBOT");
  EXPECT_EQ(ResolveRobot(""), "");
  setenv("PIVOT_ROBOT", "beta-2", 1);
  EXPECT_EQ(ResolveRobot(""), "beta-2");
  EXPECT_EQ(ResolveRobot("alpha_1"), "alpha_1");
  setenv("PIVOT_ROBOT", "a*", 1);
  try {
    ResolveRobot("");
    FAIL() << "no error for PIVOT_ROBOT=a*";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("PIVOT_ROBOT"), std::string::npos) << e.what();
  }
  unsetenv("PIVOT_ROBOT");
  for (const std::string& bad : std::vector<std::string>{"*", "robot one", "a/b", "r?", std::string(64, 'x')}) {
    EXPECT_THROW(ResolveRobot(bad), MeshError) << bad;
  }
  EXPECT_NO_THROW(ResolveRobot(std::string(kMaxRobotNameLength, 'x')));
}

TEST(Profiles, ProjectDefaultIsValid) {
  const std::string path = ResolveProfilePath("");
  EXPECT_EQ(ValidateProfileFile(path), std::nullopt);
  EXPECT_NO_THROW(LoadProfiles(path));
}

TEST(Profiles, MalformedXmlNamesFileAndLine) {
  const std::string path = WriteTemp("<dds>\n<profiles>\n<participant profile_name=\"x\">\n</dds>\n");
  auto problem = ValidateProfileFile(path);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->file, path);
  EXPECT_GT(problem->line, 0);
  EXPECT_NE(problem->ToString().find(path + ":"), std::string::npos);
  EXPECT_THROW(LoadProfiles(path), MeshError);
  std::remove(path.c_str());
}

TEST(Profiles, UnknownElementAndBadKindAreReportedWithTheirLine) {
  const std::string unknown = WriteTemp(
      "<dds>\n  <profiles>\n    <data_writer profile_name=\"w\">\n      <qos>\n"
      "        <reliabilty><kind>RELIABLE</kind></reliabilty>\n      </qos>\n"
      "    </data_writer>\n  </profiles>\n</dds>\n");
  auto problem = ValidateProfileFile(unknown);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->line, 5);
  EXPECT_NE(problem->message.find("reliabilty"), std::string::npos) << problem->message;

  const std::string bad_kind = WriteTemp(
      "<dds>\n  <profiles>\n    <data_reader profile_name=\"r\">\n      <qos>\n"
      "        <durability>\n          <kind>SOMETIMES</kind>\n        </durability>\n"
      "      </qos>\n    </data_reader>\n  </profiles>\n</dds>\n");
  problem = ValidateProfileFile(bad_kind);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->line, 6);
  EXPECT_NE(problem->message.find("TRANSIENT_LOCAL"), std::string::npos) << problem->message;

  const std::string bad_depth = WriteTemp(
      "<dds><profiles><data_reader profile_name=\"r\"><topic>\n<historyQos><kind>KEEP_LAST</kind>"
      "<depth>-3</depth></historyQos></topic></data_reader></profiles></dds>\n");
  problem = ValidateProfileFile(bad_depth);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->line, 2);
  for (const auto& p : {unknown, bad_kind, bad_depth}) std::remove(p.c_str());
}

TEST(Profiles, MissingFileIsAnError) {
  EXPECT_THROW(ResolveProfilePath("/nonexistent/profile.xml"), MeshError);
  ASSERT_TRUE(ValidateProfileFile("/nonexistent/profile.xml").has_value());
}

TEST(LoopStats, PercentileByNearestRank) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  EXPECT_DOUBLE_EQ(Percentile(v, 50), 50);
  EXPECT_DOUBLE_EQ(Percentile(v, 99), 99);
  EXPECT_DOUBLE_EQ(Percentile(v, 100), 100);
  EXPECT_DOUBLE_EQ(Percentile({}, 99), 0);
}

TEST(LoopStats, CountsCyclesAndOverruns) {
  LoopMonitor monitor(std::chrono::microseconds(100));
  for (int i = 0; i < 5; ++i) {
    monitor.BeginCycle();
    if (i == 2) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    monitor.EndCycle();
  }
  const auto s = monitor.Snapshot();
  EXPECT_EQ(s.cycles, 5u);
  EXPECT_EQ(s.overruns, 1u);
  EXPECT_GE(s.work_p99_us, 2000.0);
}

Node::Options TestNodeOptions(const std::string& name) { return Node::Options::For(name, kDomain); }

int PolicyOf(pthread_t thread) {
  int policy = -1;
  sched_param param{};
  pthread_getschedparam(thread, &policy, &param);
  return policy;
}

TEST(ScopedRealtimePriority, ThreadsStartedInsideInheritItAndTheCallerGetsItsOwnBack) {
  const int before = PolicyOf(pthread_self());
  {
    pivot::mesh::ScopedRealtimePriority priority(pivot::mesh::kRecordReceivePriority);
    if (!priority.active()) GTEST_SKIP() << "no CAP_SYS_NICE here: " << priority.error();
    EXPECT_EQ(PolicyOf(pthread_self()), SCHED_FIFO);
    int child_policy = -1;
    std::thread child([&] { child_policy = PolicyOf(pthread_self()); });
    child.join();
    EXPECT_EQ(child_policy, SCHED_FIFO) << "a thread started in the scope did not inherit SCHED_FIFO";
  }
  EXPECT_EQ(PolicyOf(pthread_self()), before);
  int later_policy = -1;
  std::thread later([&] { later_policy = PolicyOf(pthread_self()); });
  later.join();
  EXPECT_EQ(later_policy, before);
}

TEST(ScopedRealtimePriority, OutOfRangePriorityChangesNothingAndSaysWhy) {
  const int before = PolicyOf(pthread_self());
  pivot::mesh::ScopedRealtimePriority priority(500);
  EXPECT_FALSE(priority.active());
  EXPECT_NE(priority.error().find("out of range"), std::string::npos) << priority.error();
  EXPECT_EQ(PolicyOf(pthread_self()), before);
}

TEST(ScopedRealtimePriority, NotEnabledChangesNothingAndIsNoError) {
  const int before = PolicyOf(pthread_self());
  pivot::mesh::ScopedRealtimePriority priority(pivot::mesh::kRecordReceivePriority, /*enabled=*/false);
  EXPECT_FALSE(priority.active());
  EXPECT_TRUE(priority.error().empty()) << priority.error();
  EXPECT_EQ(PolicyOf(pthread_self()), before);
}

TEST(PriorityInheritanceMutex, ExcludesOtherThreadsLikeAMutex) {
  pivot::mesh::PriorityInheritanceMutex mutex;
  bool other_got_it = true;
  {
    std::lock_guard<pivot::mesh::PriorityInheritanceMutex> lock(mutex);
    std::thread other([&] { other_got_it = mutex.try_lock(); });
    other.join();
  }
  EXPECT_FALSE(other_got_it) << "try_lock succeeded while another thread held the mutex";
  std::thread again([&] {
    other_got_it = mutex.try_lock();
    if (other_got_it) mutex.unlock();
  });
  again.join();
  EXPECT_TRUE(other_got_it) << "the mutex stayed locked after its lock_guard ended";
}

TEST(Node, TypedAndRawReadersSeeTheSameSamples) {
  Node a(TestNodeOptions("writer"));
  Node b(TestNodeOptions("reader"));
  Node raw_node(TestNodeOptions("raw_reader"));
  std::mutex mutex;
  std::vector<pivot::robot::JointCommand> typed;
  std::vector<RawSample> raw;
  b.CreateReader<pivot::robot::JointCommandPubSubType>(
      "pivot/test/command", profile::kStream,
      [&](const pivot::robot::JointCommand& c, const SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex);
        typed.push_back(c);
      });
  RawTypeInfo info;
  info.type_name = "pivot::robot::JointCommand";
  raw_node.CreateRawReader("pivot/test/command", info, profile::kRecord,
                    [&](const RawSample& s, const SampleMeta&) {
                      std::lock_guard<std::mutex> lock(mutex);
                      raw.push_back(s);
                    });
  auto& writer = a.CreateWriter<pivot::robot::JointCommandPubSubType>("pivot/test/command",
                                                                     profile::kStream);
  ASSERT_TRUE(writer.WaitForReaders(2, std::chrono::seconds(20)));
  for (uint64_t k = 0; k < 10; ++k) {
    pivot::robot::JointCommand c;
    c.step(k);
    c.stamp(0.005 * static_cast<double>(k));
    c.q()[3] = 0.1 * static_cast<double>(k);
    ASSERT_TRUE(writer.Write(c));
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (typed.size() == 10 && raw.size() == 10) break;
    }
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "samples did not arrive";
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::lock_guard<std::mutex> lock(mutex);
  for (uint64_t k = 0; k < 10; ++k) {
    EXPECT_EQ(typed[k].step(), k);
    EXPECT_DOUBLE_EQ(typed[k].q()[3], 0.1 * static_cast<double>(k));
    // Raw bytes: 4-byte encapsulation header (CDR little endian) then the step field.
    ASSERT_GE(raw[k].bytes.size(), 12u);
    EXPECT_EQ(raw[k].bytes[1], 0x01);
    uint64_t step = 0;
    std::memcpy(&step, raw[k].bytes.data() + 4, 8);
    EXPECT_EQ(step, k);
  }
}

// The recorder's profile takes every instance of a keyed topic: with Fast DDS's default
// resource limits (10 instances) a recording of goal-lateral kept only the first 10 of its 16
// plans and plan results, silently.
TEST(Node, RecordReaderKeepsEveryInstanceOfAKeyedTopic) {
  Node a(TestNodeOptions("writer"));
  Node raw_node(TestNodeOptions("raw_reader"));
  std::mutex mutex;
  std::vector<RawSample> raw;
  RawTypeInfo info;
  info.type_name = "pivot::safety::EStop";
  info.keyed = true;
  raw_node.CreateRawReader("pivot/test/keyed", info, profile::kRecord,
                           [&](const RawSample& s, const SampleMeta&) {
                             std::lock_guard<std::mutex> lock(mutex);
                             raw.push_back(s);
                           });
  auto& writer = a.CreateWriter<pivot::safety::EStopPubSubType>("pivot/test/keyed", profile::kEvent);
  ASSERT_TRUE(writer.WaitForReaders(1, std::chrono::seconds(20)));
  constexpr size_t kInstances = 40;
  for (size_t k = 0; k < kInstances; ++k) {
    pivot::safety::EStop e;
    e.source("source-" + std::to_string(k));
    e.engaged(k % 2 == 0);
    ASSERT_TRUE(writer.Write(e));
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (raw.size() >= kInstances) break;
    }
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(raw.size(), kInstances) << "the record reader lost instances of a keyed topic";
}

// Every process of a mesh heartbeats as its own instance (name, host, pid): a heartbeat reader
// hears more than Fast DDS's default of 10 of them.
TEST(Node, HeartbeatReaderHearsMoreThanTenProcesses) {
  constexpr int kProcesses = 14;
  Node reader_node(TestNodeOptions("monitor"));
  std::mutex mutex;
  std::set<int> pids;
  reader_node.CreateReader<pivot::health::HeartbeatPubSubType>(
      "pivot/test/heartbeat", profile::kHeartbeat,
      [&](const pivot::health::Heartbeat& h, const SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex);
        pids.insert(h.pid());
      });
  std::vector<std::unique_ptr<Node>> nodes;
  for (int k = 0; k < kProcesses; ++k) {
    nodes.push_back(std::make_unique<Node>(TestNodeOptions("service" + std::to_string(k))));
    auto& w = nodes.back()->CreateWriter<pivot::health::HeartbeatPubSubType>("pivot/test/heartbeat",
                                                                            profile::kHeartbeat);
    pivot::health::Heartbeat h;
    h.name("service" + std::to_string(k));
    h.host("test");
    h.pid(1000 + k);
    ASSERT_TRUE(w.Write(h));  // transient local: a reader matched later still gets it
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (pids.size() >= static_cast<size_t>(kProcesses)) break;
    }
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(pids.size(), static_cast<size_t>(kProcesses)) << "heartbeats of some processes were not heard";
}

// The heartbeat reader stays with its Node until the Node goes, so heartbeats still arrive after
// a monitor declared after its Node (as in `pivot status`) is destroyed; they must not reach the
// destroyed monitor (before, they wrote into its freed map).
TEST(HealthMonitor, MayBeDestroyedBeforeItsNode) {
  Node monitor_node(TestNodeOptions("monitor"));
  Node service(TestNodeOptions("service"));
  auto& w = service.CreateWriter<pivot::health::HeartbeatPubSubType>("pivot/mesh/heartbeat",
                                                                    profile::kHeartbeat);
  pivot::health::Heartbeat h;
  h.name("service");
  h.host("test");
  h.pid(4242);
  auto monitor = std::make_unique<HealthMonitor>(monitor_node);
  const auto heard = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (monitor->Processes().empty() && std::chrono::steady_clock::now() < heard) {
    ASSERT_TRUE(w.Write(h));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(monitor->Processes().size(), 1u) << "the monitor never heard the service";
  monitor.reset();
  // Heartbeats of new processes (new instances: the map grows) into the reader of the
  // destroyed monitor, while the freed memory is reused.
  for (int k = 0; k < 200; ++k) {
    h.pid(5000 + k);
    ASSERT_TRUE(w.Write(h));
    std::vector<std::unique_ptr<std::string>> churn;
    for (int j = 0; j < 50; ++j) churn.push_back(std::make_unique<std::string>(64, 'x'));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  h.pid(4242);
  HealthMonitor again(monitor_node);  // and a new one on the same Node still works
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!again.Processes().count("service@test:4242") && std::chrono::steady_clock::now() < deadline) {
    ASSERT_TRUE(w.Write(h));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(again.Processes().count("service@test:4242"), 1u);
}

// Several robots on one domain (DESIGN §9): a named robot's topics live in its own partition,
// the unnamed robot's in the default one; pivot/mesh/* topics are shared by all.
TEST(Node, RobotsHearOnlyTheirOwnTopicsButEveryHeartbeatTopic) {
  auto named = [](const std::string& name, const std::string& robot) {
    auto o = TestNodeOptions(name);
    o.robot = robot;
    return o;
  };
  Node alpha(named("alpha_writer", "alpha"));
  Node beta(named("beta_writer", "beta"));
  Node alpha_ear(named("alpha_reader", "alpha"));
  Node beta_ear(named("beta_reader", "beta"));
  Node unnamed_ear(TestNodeOptions("unnamed_reader"));
  struct Heard {
    std::mutex mutex;
    std::vector<uint64_t> steps, mesh_steps;
  };
  Heard heard[3];  // alpha, beta, unnamed
  Node* ears[3] = {&alpha_ear, &beta_ear, &unnamed_ear};
  for (int i = 0; i < 3; ++i) {
    ears[i]->CreateReader<pivot::robot::JointCommandPubSubType>(
        "pivot/test/robot_command", profile::kStream, [&heard, i](const pivot::robot::JointCommand& c, const SampleMeta&) {
          std::lock_guard<std::mutex> lock(heard[i].mutex);
          heard[i].steps.push_back(c.step());
        });
    ears[i]->CreateReader<pivot::robot::JointCommandPubSubType>(
        "pivot/mesh/test_shared", profile::kStream, [&heard, i](const pivot::robot::JointCommand& c, const SampleMeta&) {
          std::lock_guard<std::mutex> lock(heard[i].mutex);
          heard[i].mesh_steps.push_back(c.step());
        });
  }
  auto& alpha_cmd = alpha.CreateWriter<pivot::robot::JointCommandPubSubType>("pivot/test/robot_command", profile::kStream);
  auto& beta_cmd = beta.CreateWriter<pivot::robot::JointCommandPubSubType>("pivot/test/robot_command", profile::kStream);
  auto& alpha_mesh = alpha.CreateWriter<pivot::robot::JointCommandPubSubType>("pivot/mesh/test_shared", profile::kStream);
  // Each robot's command writer matches its own robot's reader only; the shared topic's
  // writer matches all three.
  ASSERT_TRUE(alpha_mesh.WaitForReaders(3, std::chrono::seconds(20)));
  ASSERT_TRUE(alpha_cmd.WaitForReaders(1, std::chrono::seconds(20)));
  ASSERT_TRUE(beta_cmd.WaitForReaders(1, std::chrono::seconds(20)));
  pivot::robot::JointCommand c;
  for (uint64_t k = 1; k <= 5; ++k) {
    c.step(k);
    ASSERT_TRUE(alpha_cmd.Write(c));
    c.step(100 + k);
    ASSERT_TRUE(beta_cmd.Write(c));
    c.step(200 + k);
    ASSERT_TRUE(alpha_mesh.Write(c));
  }
  auto count = [&](int i, bool mesh) {
    std::lock_guard<std::mutex> lock(heard[i].mutex);
    return (mesh ? heard[i].mesh_steps : heard[i].steps).size();
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!(count(0, false) == 5 && count(1, false) == 5 && count(0, true) == 5 && count(1, true) == 5 &&
           count(2, true) == 5)) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "samples did not arrive";
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // Still matched as above once everything was delivered: nothing crossed between robots.
  EXPECT_EQ(alpha_cmd.MatchedReaders(), 1);
  EXPECT_EQ(beta_cmd.MatchedReaders(), 1);
  std::lock_guard<std::mutex> la(heard[0].mutex), lb(heard[1].mutex), lu(heard[2].mutex);
  EXPECT_EQ(heard[0].steps, (std::vector<uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(heard[1].steps, (std::vector<uint64_t>{101, 102, 103, 104, 105}));
  EXPECT_TRUE(heard[2].steps.empty()) << "the unnamed robot heard a named robot's topic";
  EXPECT_EQ(heard[2].mesh_steps, (std::vector<uint64_t>{201, 202, 203, 204, 205}));
}

TEST(Node, RawAndTypedUseOfOneTypeNeedTwoNodes) {
  Node a(TestNodeOptions("both"));
  a.CreateWriter<pivot::robot::JointCommandPubSubType>("pivot/test/z", profile::kStream);
  RawTypeInfo info;
  info.type_name = "pivot::robot::JointCommand";
  EXPECT_THROW(a.CreateRawReader("pivot/test/z", info, profile::kRecord, nullptr), MeshError);
}

TEST(Node, TopicTypeMismatchIsRefused) {
  Node a(TestNodeOptions("mismatch"));
  a.CreateWriter<pivot::robot::JointCommandPubSubType>("pivot/test/x", profile::kStream);
  EXPECT_THROW(a.CreateWriter<pivot::robot::RobotStatePubSubType>("pivot/test/x", profile::kStream),
               MeshError);
}

TEST(Node, UnknownProfileIsRefusedWithItsName) {
  Node a(TestNodeOptions("badprofile"));
  try {
    a.CreateWriter<pivot::robot::JointCommandPubSubType>("pivot/test/y", "no.such.profile");
    FAIL();
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("no.such.profile"), std::string::npos);
  }
}

}  // namespace
}  // namespace pivot::mesh
