// Several real processes on a private domain exchange project messages; `pivot status`
// sees them; a SIGKILLed one is noticed within 2 s; the launcher reports who died and how.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pivot/testing/subprocess.h"

namespace {

using namespace std::chrono_literals;
using pivot::testing::RunCommand;
using pivot::testing::Subprocess;
using pivot::testing::WaitUntil;

constexpr const char* kDomain = "12";  // private domain of this test (tests/README.md)

std::vector<nlohmann::json> JsonLines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '{') continue;
    auto j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded()) out.push_back(j);
  }
  return out;
}

nlohmann::json StatusNow() {
  const auto r = RunCommand({"pivot", "--domain", kDomain, "status", "--json", "--wait", "1.5"}, {}, 60s);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto start = r.output.find('[');
  if (start == std::string::npos) return nlohmann::json::array();
  return nlohmann::json::parse(r.output.substr(start, r.output.rfind(']') - start + 1));
}

TEST(MeshMultiprocess, StatusSeesProcessesAndNoticesAKill) {
  const std::string dir = pivot::testing::MakeTempDir("pivot_multiprocess");
  const std::string spec = dir + "/mesh.yaml";
  std::ofstream(spec) << "name: probe-mesh\n"
                         "processes:\n"
                         "  - {name: talker-a, command: pivot_probe, args: [--name, talker-a, --role, talker, --rate, '50']}\n"
                         "  - {name: talker-b, command: pivot_probe, args: [--name, talker-b, --role, talker, --rate, '50']}\n"
                         "  - {name: listener, command: pivot_probe, args: [--name, listener, --role, listener]}\n";

  Subprocess watch({"pivot", "--domain", kDomain, "status", "--watch", "--json"}, {},
                   dir + "/watch.log");
  Subprocess launch({"pivot", "--domain", kDomain, "launch", spec}, {}, dir + "/launch.log");

  // All three appear, and the listener receives from both talkers.
  ASSERT_TRUE(WaitUntil(
      [&] {
        int alive = 0;
        for (const auto& e : JsonLines(watch.Output())) alive += e["event"] == "alive";
        return alive >= 3;
      },
      60s))
      << "watch:\n" << watch.Output() << "\nlaunch:\n" << launch.Output();

  int talker_b_pid = 0;
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto status = StatusNow();
        uint64_t received = 0;
        int active = 0;
        for (const auto& p : status) {
          active += p["state"] == "active";
          if (p["name"] == "listener" && p["counters"].contains("received")) {
            received = p["counters"]["received"].get<uint64_t>();
          }
          if (p["name"] == "talker-b") talker_b_pid = p["pid"].get<int>();
        }
        return active == 3 && received > 20 && talker_b_pid > 0;
      },
      60s))
      << "launch:\n" << launch.Output();

  // Any project type prints as JSON lines, decoded from the IDL alone.
  const auto echo = RunCommand({"pivot", "--domain", kDomain, "echo", "pivot/test/probe", "--count", "5"}, {}, 60s);
  EXPECT_EQ(echo.exit_code, 0) << echo.output;
  const auto samples = JsonLines(echo.output);
  ASSERT_EQ(samples.size(), 5u) << echo.output;
  for (const auto& sample : samples) {
    EXPECT_GT(sample["step"].get<uint64_t>(), 0u);
    EXPECT_EQ(sample["q"].size(), 30u);
  }
  const auto topics = RunCommand({"pivot", "--domain", kDomain, "topics", "--json"}, {}, 60s);
  EXPECT_NE(topics.output.find(R"({"readers":1,"topic":"pivot/test/probe","type":"pivot::robot::JointCommand","writers":2})"),
            std::string::npos)
      << topics.output;

  // SIGKILL gives the victim no chance to say goodbye: only silence tells.
  const auto killed_at = std::chrono::steady_clock::now();
  ASSERT_EQ(kill(talker_b_pid, SIGKILL), 0);
  std::chrono::steady_clock::duration noticed_after{};
  ASSERT_TRUE(WaitUntil(
      [&] {
        for (const auto& e : JsonLines(watch.Output())) {
          if (e["event"] == "dead" && e["pid"] == talker_b_pid) {
            noticed_after = std::chrono::steady_clock::now() - killed_at;
            return true;
          }
        }
        return false;
      },
      10s))
      << watch.Output();
  std::printf("death of talker-b noticed by pivot status after %.3f s\n",
              std::chrono::duration<double>(noticed_after).count());
  EXPECT_LT(noticed_after, 2s) << "death noticed only after "
                               << std::chrono::duration<double>(noticed_after).count() << " s";

  // talker-b was required: the launcher stops the rest and says who died and how.
  const auto status = launch.Wait(30s);
  ASSERT_TRUE(status.has_value()) << launch.Output();
  ASSERT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 1);
  const std::string log = launch.Output();
  EXPECT_NE(log.find("'talker-b' (pid " + std::to_string(talker_b_pid) + ") was killed by signal 9"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("[talker-a]"), std::string::npos) << log;  // output prefixed by name
  // The survivors went through a clean shutdown and say so on their way out.
  ASSERT_TRUE(WaitUntil(
      [&] {
        int exited = 0;
        for (const auto& e : JsonLines(watch.Output())) exited += e["event"] == "exited";
        return exited >= 2;
      },
      10s))
      << watch.Output();
  watch.Signal(SIGINT);
  ASSERT_TRUE(watch.Wait(20s).has_value());
}

TEST(MeshMultiprocess, BadLaunchSpecAndProfileAreRefusedWithFileAndLine) {
  const std::string dir = pivot::testing::MakeTempDir("pivot_badinput");
  const std::string spec = dir + "/bad.yaml";
  std::ofstream(spec) << "processes:\n  - name: x\n    command: pivot_probe\n    restart: sometimes\n";
  auto r = RunCommand({"pivot", "--domain", kDomain, "launch", spec}, {}, 30s);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(spec + ":4:14: restart must be"), std::string::npos) << r.output;

  const std::string profile = dir + "/bad.xml";
  std::ofstream(profile) << "<dds>\n  <profiles>\n    <data_writer profile_name=\"w\">\n"
                            "      <qos><reliability><kind>MAYBE</kind></reliability></qos>\n"
                            "    </data_writer>\n  </profiles>\n</dds>\n";
  r = RunCommand({"pivot_probe", "--domain", kDomain, "--profile", profile}, {}, 30s);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(profile + ":4: <kind> of <reliability> is 'MAYBE'"), std::string::npos)
      << r.output;
}

}  // namespace
