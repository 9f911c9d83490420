// operator_console across processes (domains 70-74) with clients this project did not write:
// @foxglove/ws-protocol in node (foxglove_client.mjs) and the console page in Debian's chromium
// driven by playwright-core (page_client.mjs). The mesh is hrp2_gateway (lockstep) with
// pivot_control, the scene of tests/operator_gateway; with operator_gateway in the build the goals
// go to it and must be ACCEPTED, else a Fast DDS reader here checks what arrived.
//
// node, npm and chromium are provided by deploy/install_deps.sh, so their absence is a failure,
// not a skip. npm packages are installed here from package-lock.json (npm ci) on first run.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <mutex>
#include <regex>

#include <nlohmann/json.hpp>

#include <pivot_idl/operator_apiPubSubTypes.h>
#include <pivot_idl/safetyPubSubTypes.h>

#include "pivot/mesh/node.h"
#include "pivot/mesh/profiles.h"
#include "pivot/testing/subprocess.h"

namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using pivot::testing::RunCommand;
using pivot::testing::Subprocess;
using pivot::testing::WaitUntil;
namespace api = pivot::api;

#ifdef PIVOT_HAVE_OPERATOR_GATEWAY
constexpr bool kHaveGateway = true;
#else
constexpr bool kHaveGateway = false;
#endif

std::string ScriptDir() { return pivot::testing::SourceDir() + "/tests/console"; }

bool Executable(const std::string& path) { return access(path.c_str(), X_OK) == 0; }

// node_modules next to package.json, installed once (several build trees may run this at once,
// hence the lock).
void InstallNpmPackages() {
  const std::string dir = ScriptDir();
  const auto r = RunCommand(
      {"bash", "-c",
       "cd '" + dir + "' && exec 9>.npm-install.lock && flock 9 && "
       "{ [ -d node_modules/@foxglove/ws-protocol ] && [ -d node_modules/playwright-core ] && "
       "[ -d node_modules/ws ] && [ -d node_modules/@foxglove/omgidl-serialization ] || "
       "npm ci --no-audit --no-fund --loglevel=error; }"},
      {}, 5min);
  ASSERT_EQ(r.exit_code, 0) << "npm ci in " << dir << " failed:\n" << r.output;
}

// The last line of a script's output that is a JSON object.
json SummaryOf(const std::string& output) {
  size_t end = output.size();
  while (end > 0) {
    const size_t start = output.rfind('\n', end - 1);
    const std::string line = output.substr(start == std::string::npos ? 0 : start + 1,
                                           end - (start == std::string::npos ? 0 : start + 1));
    if (!line.empty() && line.front() == '{') {
      json j = json::parse(line, nullptr, false);
      if (!j.is_discarded()) return j;
    }
    if (start == std::string::npos) break;
    end = start;
  }
  return json();
}

// hrp2_gateway + pivot_control (+ operator_gateway) + operator_console on `domain`.
class Mesh {
 public:
  explicit Mesh(int domain) : domain_(std::to_string(domain)), dir_(pivot::testing::MakeTempDir("console_" + domain_)) {
    Start({"hrp2_gateway", "--domain", domain_, "--mode", "lockstep", "--seed", "1", "--force-noise", "0.5",
           "--box-size", "0.2", "0.35", "1.2", "--box-mass", "3", "--box-pose", "0.38", "0", "0",
           "--box-friction", "0.5"});
    Start({"pivot_control", "--domain", domain_});
    if (kHaveGateway) {
      Start({"operator_gateway", "--domain", domain_, "--box-size", "0.2", "0.35", "1.2", "--box-pose", "0.38",
             "0", "0", "--box-mass", "3"});
    }
    Start({"operator_console", "--domain", domain_, "--port", "0"});
    console_ = procs_.back().get();
  }
  // The console's http:// address, from the line it prints when it listens.
  std::string WaitForUrl() {
    std::string url;
    WaitUntil([&] {
      std::smatch m;
      const std::string out = console_->Output();
      if (std::regex_search(out, m, std::regex(R"(operator console: (http://[0-9.]+:[0-9]+/))"))) url = m[1];
      return !url.empty() || !console_->running();
    }, 30s);
    return url;
  }
  bool ConsoleRunning() const { return console_->running(); }
  std::string ConsoleLog() const { return console_->Output(); }
  std::string Logs() const {
    std::string all;
    for (const auto& p : procs_) {
      const std::string o = p->Output();
      all += "----\n" + o.substr(o.size() > 4000 ? o.size() - 4000 : 0);
    }
    return all + "\n(logs in " + dir_ + ")";
  }
  const std::string& dir() const { return dir_; }

 private:
  void Start(std::vector<std::string> argv) {
    const std::string log = dir_ + "/" + argv[0] + ".log";
    procs_.push_back(std::make_unique<Subprocess>(std::move(argv), std::vector<std::pair<std::string, std::string>>{}, log));
  }
  std::string domain_;
  std::string dir_;
  std::vector<std::unique_ptr<Subprocess>> procs_;
  Subprocess* console_ = nullptr;
};

// What reaches the mesh from the console: goals and cancels, seen by a Fast DDS reader; and,
// without the operator gateway, a GoalState written here so clients have one to decode.
class Operator {
 public:
  explicit Operator(int domain) : node_(pivot::mesh::Node::Options::For("console_test_operator", domain)) {
    goal_reader_ = &node_.CreateReader<api::MoveBoxGoalPubSubType>(
        "pivot/api/goal", pivot::mesh::profile::kEvent, [this](const api::MoveBoxGoal& g, const pivot::mesh::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          goals_.push_back(g);
        });
    cancel_reader_ = &node_.CreateReader<api::CancelGoalPubSubType>(
        "pivot/api/cancel", pivot::mesh::profile::kEvent, [this](const api::CancelGoal& c, const pivot::mesh::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          cancels_.push_back(c.goal_id().to_string());
        });
    estop_reader_ = &node_.CreateReader<pivot::safety::EStopPubSubType>(
        "pivot/safety/estop", pivot::mesh::profile::kEvent, [this](const pivot::safety::EStop& e, const pivot::mesh::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          estops_.emplace_back(e.source().to_string(), e.engaged());
        });
    if (!kHaveGateway) {
      auto& w = node_.CreateWriter<api::GoalStatePubSubType>("pivot/api/goal_state", pivot::mesh::profile::kLatched);
      api::GoalState s;
      s.goal_id("earlier-goal");
      s.status(api::GOAL_SUCCEEDED);
      s.box().x(0.88);
      s.box().y(0.01);
      s.box().yaw(-0.02);
      s.steps_done(3);
      s.steps_planned(3);
      w.Write(s);
    }
  }
  // Both readers matched the console's writers (so nothing it publishes is missed).
  bool Matched() const {
    return goal_reader_->MatchedWriters() >= 1 && cancel_reader_->MatchedWriters() >= 1 &&
           estop_reader_->MatchedWriters() >= 1;
  }
  // (source, engaged) of every e-stop sample seen.
  std::vector<std::pair<std::string, bool>> EStops() {
    std::lock_guard<std::mutex> lock(mutex_);
    return estops_;
  }
  std::optional<api::MoveBoxGoal> Goal(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& g : goals_) {
      if (g.goal_id().to_string() == id) return g;
    }
    return std::nullopt;
  }
  bool Cancelled(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::find(cancels_.begin(), cancels_.end(), id) != cancels_.end();
  }

 private:
  std::mutex mutex_;
  std::vector<api::MoveBoxGoal> goals_;
  std::vector<std::string> cancels_;
  std::vector<std::pair<std::string, bool>> estops_;
  pivot::mesh::Node node_;
  pivot::mesh::ReaderBase* goal_reader_ = nullptr;
  pivot::mesh::ReaderBase* cancel_reader_ = nullptr;
  pivot::mesh::ReaderBase* estop_reader_ = nullptr;
};

class ConsoleProcess : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_EQ(RunCommand({"node", "--version"}, {}, 30s).exit_code, 0)
        << "node is missing (Debian: nodejs; deploy/install_deps.sh installs it)";
  }
  void SetUp() override { InstallNpmPackages(); }

  pivot::testing::RunResult Node(std::vector<std::string> args, std::chrono::milliseconds timeout = 90s) {
    args.insert(args.begin(), "node");
    return RunCommand(args, {{"NODE_PATH", ScriptDir() + "/node_modules"}}, timeout);
  }
};

// @foxglove/ws-protocol lists the channels, decodes robot state and goal state from the
// advertised omgidl schemas, and publishes a CDR goal that arrives as a MoveBoxGoal (and, with
// the operator gateway, is accepted).
TEST_F(ConsoleProcess, FoxgloveClientListsDecodesAndPublishesAGoal) {
  const int domain = 70;
  Operator op(domain);
  Mesh mesh(domain);
  const std::string url = mesh.WaitForUrl();
  ASSERT_FALSE(url.empty()) << mesh.Logs();
  ASSERT_TRUE(WaitUntil([&] { return op.Matched(); }, 30s)) << mesh.Logs();
  std::vector<std::string> args = {ScriptDir() + "/foxglove_client.mjs", "publish", "ws" + url.substr(4), "fox-1",
                                   "0.88", "0", "0"};
  if (kHaveGateway) args.insert(args.end(), {"GOAL_ACCEPTED", "GOAL_EXECUTING"});
  const auto r = Node(args);
  ASSERT_EQ(r.exit_code, 0) << r.output << mesh.Logs();
  const json s = SummaryOf(r.output);
  ASSERT_TRUE(s.is_object()) << r.output;
  EXPECT_EQ(s["serverInfo"]["capabilities"], json::array({"clientPublish"}));
  bool state_channel = false;
  for (const auto& c : s["channels"]) {
    EXPECT_EQ(c["encoding"], "cdr") << c;
    EXPECT_EQ(c["schemaEncoding"], "omgidl") << c;
    if (c["topic"] == "pivot/robot/state") {
      state_channel = true;
      EXPECT_EQ(c["schemaName"], "pivot::robot::RobotState");
    }
  }
  EXPECT_TRUE(state_channel);
  // Robot state decoded: 30 joints, consecutive lockstep steps in order, sim time 5 ms apart.
  const json& rs = s["robotState"];
  ASSERT_EQ(rs.size(), 5u);
  for (size_t i = 0; i < rs.size(); ++i) {
    EXPECT_EQ(rs[i]["qLen"], 30);
    if (i > 0) {
      EXPECT_GT(std::stoull(rs[i]["step"].get<std::string>()), std::stoull(rs[i - 1]["step"].get<std::string>()));
      EXPECT_GT(rs[i]["stamp"].get<double>(), rs[i - 1]["stamp"].get<double>());
    }
  }
  // Goal state decoded from its schema.
  const json& gs = s["firstGoalState"];
  ASSERT_TRUE(gs.is_object());
  EXPECT_TRUE(gs["status"].is_number() || gs["status"].is_string()) << gs;
  if (!kHaveGateway) {
    EXPECT_EQ(gs["goal_id"], "earlier-goal");
    EXPECT_NEAR(gs["box"]["x"].get<double>(), 0.88, 1e-12);
    EXPECT_EQ(gs["steps_planned"], 3);
  }
  // The published goal arrived as a typed sample, field for field.
  ASSERT_TRUE(WaitUntil([&] { return op.Goal("fox-1").has_value(); }, 10s)) << r.output << mesh.ConsoleLog();
  const auto g = *op.Goal("fox-1");
  EXPECT_DOUBLE_EQ(g.target().x(), 0.88);
  EXPECT_DOUBLE_EQ(g.target().y(), 0.0);
  EXPECT_DOUBLE_EQ(g.target().yaw(), 0.0);
  if (kHaveGateway) {
    // The operator gateway took the Foxglove goal like any DDS goal.
    ASSERT_TRUE(s["goalState"].is_object()) << r.output;
    EXPECT_EQ(s["goalState"]["goal_id"], "fox-1");
    EXPECT_TRUE(s["goalState"]["status"] == "GOAL_ACCEPTED" || s["goalState"]["status"] == "GOAL_EXECUTING")
        << s["goalState"];
  }
  EXPECT_TRUE(mesh.ConsoleRunning()) << mesh.Logs();
}

// Malformed JSON, unknown op and channel, an oversized message, an unadvertised client channel,
// a forbidden topic and a corrupt CDR goal: each answered with an error status, and the same
// connection then still streams.
TEST_F(ConsoleProcess, BadInputThroughTheSocketIsAnsweredAndTheServerKeepsRunning) {
  const int domain = 71;
  Mesh mesh(domain);
  const std::string url = mesh.WaitForUrl();
  ASSERT_FALSE(url.empty()) << mesh.Logs();
  const auto r = Node({ScriptDir() + "/foxglove_client.mjs", "bad-input", "ws" + url.substr(4)});
  ASSERT_EQ(r.exit_code, 0) << r.output << mesh.Logs();
  const json s = SummaryOf(r.output);
  ASSERT_TRUE(s.is_object()) << r.output;
  const std::map<std::string, std::string> expect = {
      {"malformed JSON", "malformed JSON"},
      {"unknown op", "unsupported operation"},
      {"unknown channel", "unknown channel id 987654"},
      {"oversized message", "exceeds the limit"},
      {"unadvertised client channel", "unknown client channel id 4242"},
      {"publish on a forbidden topic", "not allowed"},
      {"bad CDR goal", "not a well-formed pivot::api::MoveBoxGoal"}};
  ASSERT_EQ(s["cases"].size(), expect.size()) << s;
  for (const auto& c : s["cases"]) {
    const std::string name = c["name"];
    ASSERT_TRUE(expect.count(name)) << name;
    EXPECT_NE(c["status"].get<std::string>().find(expect.at(name)), std::string::npos) << name << ": " << c["status"];
  }
  EXPECT_GE(s["samplesAfter"].get<int>(), 3);
  EXPECT_TRUE(mesh.ConsoleRunning()) << mesh.Logs();
  // And a fresh client is served as before.
  const auto again = Node({ScriptDir() + "/foxglove_client.mjs", "bad-input", "ws" + url.substr(4)});
  EXPECT_EQ(again.exit_code, 0) << again.output;
}

// The page in chromium: loads, shows the live box pose, sends the goal typed into its form, and
// Cancel cancels it, E-stop engages and releases. With the operator gateway: the goal is accepted and runs, the screenshot
// is of it in progress, and Cancel ends it CANCELED.
TEST_F(ConsoleProcess, PageInChromiumShowsTheBoxSendsAGoalAndCancels) {
  ASSERT_TRUE(Executable("/usr/bin/chromium") || getenv("PIVOT_CHROMIUM"))
      << "chromium is missing (Debian: chromium; deploy/install_deps.sh installs it)";
  const int domain = 72;
  Operator op(domain);
  Mesh mesh(domain);
  const std::string url = mesh.WaitForUrl();
  ASSERT_FALSE(url.empty()) << mesh.Logs();
  ASSERT_TRUE(WaitUntil([&] { return op.Matched(); }, 30s)) << mesh.Logs();
  const std::string shot = mesh.dir() + "/console_page.png";
  std::vector<std::string> args = {ScriptDir() + "/page_client.mjs", url, shot, "0.88", "0", "0"};
  if (kHaveGateway) args.push_back("--expect-gateway");
  const auto r = Node(args, 150s);
  ASSERT_EQ(r.exit_code, 0) << r.output << mesh.Logs();
  const json s = SummaryOf(r.output);
  ASSERT_TRUE(s.is_object()) << r.output;
  // The box as the simulator placed it (--box-pose 0.38 0 0), shown on the page.
  std::smatch m;
  const std::string pose = s["boxPose"];
  ASSERT_TRUE(std::regex_search(pose, m, std::regex(R"(x=(-?[0-9.]+) m\s+y=(-?[0-9.]+) m)"))) << pose;
  EXPECT_NEAR(std::stod(m[1]), 0.38, 0.02) << pose;
  EXPECT_NEAR(std::stod(m[2]), 0.0, 0.02) << pose;
  EXPECT_NE(s["simTime"][0], s["simTime"][1]);
  const std::string id = s["goalId"];
  ASSERT_TRUE(WaitUntil([&] { return op.Goal(id).has_value(); }, 10s)) << r.output << mesh.ConsoleLog();
  const auto g = *op.Goal(id);
  EXPECT_DOUBLE_EQ(g.target().x(), 0.88);
  EXPECT_DOUBLE_EQ(g.target().y(), 0.0);
  EXPECT_TRUE(WaitUntil([&] { return op.Cancelled(id); }, 10s)) << r.output;
  // The E-stop button engaged, then released, as source "operator_console".
  auto from_console = [&] {
    std::vector<bool> engaged;
    for (const auto& [source, on] : op.EStops()) {
      if (source == "operator_console") engaged.push_back(on);
    }
    return engaged;
  };
  ASSERT_TRUE(WaitUntil([&] { return from_console().size() >= 2; }, 10s)) << r.output;
  EXPECT_EQ(from_console(), (std::vector<bool>{true, false}));
  if (kHaveGateway) {
    EXPECT_TRUE(s["goalStatus"] == "ACCEPTED" || s["goalStatus"] == "EXECUTING") << r.output;
    EXPECT_EQ(s["finalStatus"], "CANCELED") << r.output;
  }
  struct stat st {};
  EXPECT_EQ(stat(shot.c_str(), &st), 0);
  EXPECT_GT(st.st_size, 10000);
  // A copy for docs/figures/console/ when asked (PIVOT_UPDATE_FIGURES=1).
  if (const char* update = getenv("PIVOT_UPDATE_FIGURES"); update && std::string(update) == "1") {
    const std::string dest = pivot::testing::SourceDir() + "/docs/figures/console/console_page.png";
    std::ifstream in(shot, std::ios::binary);
    std::ofstream out(dest, std::ios::binary);
    out << in.rdbuf();
  }
  EXPECT_TRUE(mesh.ConsoleRunning()) << mesh.Logs();
}

// A goal typed into the page completes: 0.2 m ahead, two pivot cycles, run by the operator
// gateway and the controller on the simulator. The page shows SUCCEEDED.
TEST_F(ConsoleProcess, PageGoalEnteredInChromiumCompletes) {
  if (!kHaveGateway) GTEST_SKIP() << "operator_gateway is not in this build";
  ASSERT_TRUE(Executable("/usr/bin/chromium") || getenv("PIVOT_CHROMIUM"))
      << "chromium is missing (Debian: chromium; deploy/install_deps.sh installs it)";
  const int domain = 89;
  Mesh mesh(domain);
  const std::string url = mesh.WaitForUrl();
  ASSERT_FALSE(url.empty()) << mesh.Logs();
  const auto r = Node({ScriptDir() + "/page_client.mjs", url, mesh.dir() + "/goal_done.png", "0.58", "0", "0",
                       "--expect-gateway", "--until-done"},
                      600s);
  ASSERT_EQ(r.exit_code, 0) << r.output << mesh.Logs();
  const json s = SummaryOf(r.output);
  ASSERT_TRUE(s.is_object()) << r.output;
  EXPECT_NE(s["finalStatus"].get<std::string>().find("SUCCEEDED"), std::string::npos) << r.output << mesh.Logs();
  EXPECT_TRUE(mesh.ConsoleRunning()) << mesh.Logs();
}

}  // namespace
