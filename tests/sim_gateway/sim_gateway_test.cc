// hrp2_gateway over real DDS with a real commander process: lockstep gives a bit-identical
// state stream for the same seed and inputs; bad commands are refused and counted; in
// realtime mode silence from the controller puts the robot on hold.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "pivot/testing/subprocess.h"

namespace {

using namespace std::chrono_literals;
using pivot::testing::Subprocess;

struct Outcome {
  std::string hash;
  unsigned long steps = 0, rejects = 0;
  int holding = -1;
  double rtf = 0;
  std::string log;
};

Outcome RunScene(const std::string& domain, const std::vector<std::string>& gateway_args,
                 const std::vector<std::string>& commander_args, const std::string& dir) {
  std::vector<std::string> g = {"hrp2_gateway", "--domain", domain};
  g.insert(g.end(), gateway_args.begin(), gateway_args.end());
  std::vector<std::string> c = {"hold_commander", "--domain", domain};
  c.insert(c.end(), commander_args.begin(), commander_args.end());
  Subprocess gateway(g, {}, dir + "/gateway_" + domain + ".log");
  Subprocess commander(c, {}, dir + "/commander_" + domain + ".log");
  Outcome out;
  const auto status = commander.Wait(240s);
  gateway.Signal(SIGINT);
  gateway.Wait(30s);
  out.log = commander.Output() + gateway.Output();
  if (!status || !WIFEXITED(*status) || WEXITSTATUS(*status) != 0) return out;
  std::smatch m;
  const std::string text = commander.Output();
  if (std::regex_search(text, m, std::regex(R"(steps (\d+) sim_time \S+ wall_time \S+ rtf (\S+) hash (\w+) rejects (\d+) holding (\d))"))) {
    out.steps = std::stoul(m[1]);
    out.rtf = std::stod(m[2]);
    out.hash = m[3];
    out.rejects = std::stoul(m[4]);
    out.holding = std::stoi(m[5]);
  }
  return out;
}

TEST(SimGateway, LockstepIsBitIdenticalForTheSameSeedAndRefusesBadCommands) {
  const std::string dir = pivot::testing::MakeTempDir("pivot_sim_gateway");
  const std::vector<std::string> commander = {"--duration", "2", "--bad-at", "50", "120"};
  const auto a = RunScene("20", {"--seed", "7"}, commander, dir);
  const auto b = RunScene("20", {"--seed", "7"}, commander, dir);
  const auto c = RunScene("20", {"--seed", "8"}, commander, dir);
  ASSERT_FALSE(a.hash.empty()) << a.log;
  ASSERT_FALSE(b.hash.empty()) << b.log;
  ASSERT_FALSE(c.hash.empty()) << c.log;
  EXPECT_EQ(a.steps, 401u);  // states 0..400 = 2 s at 200 Hz
  EXPECT_EQ(a.hash, b.hash) << "same seed and inputs must give the same state stream";
  EXPECT_NE(a.hash, c.hash) << "another seed must give other sensor noise";
  EXPECT_EQ(a.rejects, 2u) << "the two NaN commands are refused and counted";
  EXPECT_EQ(a.holding, 0);
  std::printf("lockstep over DDS: %lu steps, RTF %.2f, hash %s (twice), rejects %lu\n", a.steps, a.rtf,
              a.hash.c_str(), a.rejects);
}

TEST(SimGateway, RealtimeDeadmanHoldsWhenCommandsStop) {
  const std::string dir = pivot::testing::MakeTempDir("pivot_sim_deadman");
  const auto r = RunScene("21", {"--mode", "realtime"}, {"--duration", "2", "--silent-after", "1"}, dir);
  ASSERT_GT(r.steps, 0u) << r.log;
  EXPECT_EQ(r.holding, 1) << "no command for more than 50 ms must put the robot on hold\n" << r.log;
}

TEST(SimGateway, RecordedSceneGivesFiguresAndASnapshot) {
  const std::string dir = pivot::testing::MakeTempDir("pivot_sim_plot");
  const std::string file = dir + "/scene.mcap";
  Subprocess recorder({"pivot", "--domain", "22", "record", "-o", file, "--topics", "pivot/robot/*", "pivot/sim/*"},
                      {}, dir + "/recorder.log");
  ASSERT_TRUE(pivot::testing::WaitUntil(
      [&] { return recorder.Output().find("domain 22") != std::string::npos; }, 60s));
  Subprocess gateway({"hrp2_gateway", "--domain", "22", "--duration", "2"}, {}, dir + "/gateway.log");
  ASSERT_TRUE(pivot::testing::WaitUntil([&] {
    const auto out = recorder.Output();
    return out.find("recording pivot/robot/state") != std::string::npos &&
           out.find("recording pivot/sim/ground_truth") != std::string::npos;
  }, 60s)) << recorder.Output();
  Subprocess commander({"hold_commander", "--domain", "22", "--duration", "2"}, {}, dir + "/commander.log");
  ASSERT_TRUE(commander.Wait(240s).has_value());
  ASSERT_TRUE(gateway.Wait(60s).has_value());
  std::this_thread::sleep_for(500ms);
  recorder.Signal(SIGINT);
  ASSERT_TRUE(recorder.Wait(30s).has_value());

  const auto info = pivot::testing::RunCommand({"pivot", "bag", "info", file, "--json"}, {}, 60s);
  ASSERT_EQ(info.exit_code, 0) << info.output;
  // Every state of the 2 s scene (401), plus any the lockstep gateway re-sent while waiting.
  const auto bag = nlohmann::json::parse(info.output);
  for (const auto& t : bag["topics"]) {
    if (t["topic"] == "pivot/robot/state") {
      EXPECT_GE(t["messages"].get<int>(), 401) << info.output;
    }
  }
  const auto plot = pivot::testing::RunCommand({"pivot", "plot", file, "--out", dir + "/plots"}, {}, 120s);
  ASSERT_EQ(plot.exit_code, 0) << plot.output;
  for (const char* png : {"fig9_box_com.png", "fig10_contact_forces.png", "fig11_balance.png"}) {
    EXPECT_NE(plot.output.find(png), std::string::npos) << plot.output;
  }
  const auto snap = pivot::testing::RunCommand(
      {"pivot", "snapshot", file, "--time", "1.0", "--out", dir + "/snapshot.png"}, {}, 120s);
  ASSERT_EQ(snap.exit_code, 0) << snap.output;
  std::printf("figures of a recorded lockstep scene in %s\n", dir.c_str());

}

}  // namespace
