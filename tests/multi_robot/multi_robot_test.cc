// Two simulated robots on one DDS domain at once (issue 8, "Several robots"): robot `alpha`
// runs goal-half-metre (0.5 m ahead) and robot `beta` goal-tenth-metre (0.1 m ahead), each a
// whole `pivot --robot NAME scenario` mesh (its own hrp2_gateway with its own box, in lockstep,
// pivot_control, pivot_estimator, operator_gateway, recorder and `pivot move`) on domain 56.
// Both goals must succeed on the simulator's truth, and nothing may cross between the robots:
// each recording holds one robot's robot-state stream (one lockstep clock, never running
// backwards) and only its own goals, and a participant of the unnamed robot (the default
// partition, where a DESIGN §3 client lives) hears no robot topic at all while both run.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/testing/scene_run.h"
#include "pivot/idl_codec/idl_codec.h"
#include "pivot/mcap/reader.h"
#include "pivot/mesh/node.h"
#include "pivot/mesh/profiles.h"

namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using pivot::testing::SceneRun;

constexpr int kDomain = 56;

struct Robot {
  std::string name, scene;
  SceneRun run;
};

// Robot-state samples a participant of `robot` ("" = the unnamed robot) hears.
class StateCounter {
 public:
  explicit StateCounter(const std::string& robot) {
    auto o = pivot::mesh::Node::Options::For("multi_robot_test_" + (robot.empty() ? std::string("unnamed") : robot),
                                             kDomain);
    o.robot = robot;
    node_ = std::make_unique<pivot::mesh::Node>(o);
    node_->CreateReader<pivot::robot::RobotStatePubSubType>(
        "pivot/robot/state", pivot::mesh::profile::kStream,
        [this](const pivot::robot::RobotState&, const pivot::mesh::SampleMeta&) { count_.fetch_add(1); });
  }
  uint64_t count() const { return count_.load(); }

 private:
  std::atomic<uint64_t> count_{0};
  std::unique_ptr<pivot::mesh::Node> node_;
};

struct Recording {
  uint64_t states = 0, backwards = 0;
  std::set<std::string> goal_ids;
};

Recording ReadRecording(const std::string& path) {
  const auto& types = pivot::idl_codec::ProjectTypes();
  const auto& state_type = types.Get("pivot::robot::RobotState");
  const auto& goal_state_type = types.Get("pivot::api::GoalState");
  Recording r;
  double last_stamp = -1.0;
  pivot::mcap::Reader reader(path);
  auto cursor = reader.Messages();
  pivot::mcap::MessageView m;
  while (cursor.Next(&m)) {
    if (m.channel->topic == "pivot/robot/state") {
      const double stamp = pivot::idl_codec::Decode(state_type, m.data, m.size)["stamp"].get<double>();
      // A lockstep robot re-sends the state it waits on, so equal stamps are fine; two robots
      // in one stream would interleave two clocks.
      if (stamp < last_stamp) ++r.backwards;
      last_stamp = std::max(last_stamp, stamp);
      ++r.states;
    } else if (m.channel->topic == "pivot/api/goal_state") {
      r.goal_ids.insert(pivot::idl_codec::Decode(goal_state_type, m.data, m.size)["goal_id"].get<std::string>());
    }
  }
  return r;
}

TEST(MultiRobot, TwoRobotsOnOneDomainEachCarryOutTheirOwnGoal) {
  Robot robots[2] = {{"alpha", "goal-half-metre", {}}, {"beta", "goal-tenth-metre", {}}};
  StateCounter unnamed(""), alpha_ear("alpha"), beta_ear("beta");
  std::vector<std::thread> runs;
  for (auto& r : robots) {
    runs.emplace_back([&r] {
      r.run = pivot::testing::RunScene(r.scene, kDomain, std::chrono::minutes(20), {"--no-plots", "--robot", r.name});
    });
  }
  // While both run: `pivot status` groups the processes by robot. A fresh `pivot status` has to
  // discover eight participants of two busy scenes; on the loaded 2-core CI machine its 3 s
  // wait once missed beta's hrp2_gateway. So it asks again (up to 5 times) until it sees every
  // process of both robots; the last answer is checked below.
  json status;
  const bool both_flowing = pivot::testing::WaitUntil(
      [&] { return alpha_ear.count() > 200 && beta_ear.count() > 200; }, 300s);
  // "robot/process" of each expected process a status answer lacks.
  auto missing = [](const json& st) {
    std::map<std::string, std::set<std::string>> by_robot;
    if (st.is_array()) {
      for (const auto& p : st) by_robot[p.value("robot", "?")].insert(p.value("name", "?"));
    }
    std::vector<std::string> lacking;
    for (const char* robot : {"alpha", "beta"}) {
      for (const char* process : {"hrp2_gateway", "pivot_control", "operator_gateway"}) {
        if (!by_robot[robot].count(process)) lacking.push_back(std::string(robot) + "/" + process);
      }
    }
    return lacking;
  };
  int status_calls = 0;
  for (; both_flowing && status_calls < 5 && !missing(status).empty(); ++status_calls) {
    const auto r = pivot::testing::RunCommand(
        {"pivot", "--domain", std::to_string(kDomain), "status", "--json", "--wait", "3"}, {}, 60s);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const auto at = r.output.find('[');
    status = at == std::string::npos ? json() : json::parse(r.output.substr(at), nullptr, false);
  }
  for (auto& t : runs) t.join();
  ASSERT_TRUE(both_flowing) << "alpha heard " << alpha_ear.count() << " states, beta " << beta_ear.count();

  for (const auto& r : robots) {
    SCOPED_TRACE(r.name + " (" + r.scene + ")");
    ASSERT_TRUE(r.run.summary.is_object()) << r.run.output;
    EXPECT_EQ(r.run.exit_code, 0) << r.run.output;
    const json& s = r.run.summary;
    EXPECT_EQ(s.value("robot", ""), r.name);
    EXPECT_EQ(s.value("fell", true), false);
    ASSERT_TRUE(s.contains("goals") && s["goals"].size() == 1) << s.dump();
    const json& goal = s["goals"][0];
    EXPECT_EQ(goal.value("status", ""), "SUCCEEDED") << goal;
    EXPECT_LE(goal.value("error_m", 1.0), 0.02) << goal;
    EXPECT_LE(goal.value("error_yaw_rad", 1.0), 0.05) << goal;
    std::printf("robot %s, %s: %s, error %.4f m / %.4f rad, sim %.1f s, wall %.1f s\n", r.name.c_str(),
                r.scene.c_str(), goal.value("status", "?").c_str(), goal.value("error_m", -1.0),
                goal.value("error_yaw_rad", -1.0), s.value("sim_time_s", -1.0), s.value("wall_time_s", -1.0));

    const Recording rec = ReadRecording(r.run.out_dir + "/run.mcap");
    EXPECT_GT(rec.states, 1000u);
    EXPECT_EQ(rec.backwards, 0u) << "another robot's states in " << r.name << "'s recording";
    EXPECT_EQ(rec.goal_ids, (std::set<std::string>{r.scene + "-goal-1"}));
    std::printf("robot %s: recording holds %lu states on one clock, goals %s\n", r.name.c_str(),
                static_cast<unsigned long>(rec.states), json(rec.goal_ids).dump().c_str());
  }
  // The unnamed robot's default partition heard nothing of either.
  EXPECT_EQ(unnamed.count(), 0u);
  std::printf("states heard: alpha %lu, beta %lu, unnamed %lu\n", static_cast<unsigned long>(alpha_ear.count()),
              static_cast<unsigned long>(beta_ear.count()), static_cast<unsigned long>(unnamed.count()));

  ASSERT_TRUE(status.is_array()) << status;
  std::printf("pivot status: %d call(s) of 3 s until every process of both robots showed\n", status_calls);
  for (const auto& lacking : missing(status)) ADD_FAILURE() << "pivot status lacks " << lacking << " in " << status;
}

}  // namespace
