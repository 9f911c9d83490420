#include <gtest/gtest.h>

#include <cstdio>
#include <thread>

#include "pivot/launch/launch_spec.h"
#include "pivot/launch/launcher.h"
#include "pivot/mesh/errors.h"

namespace pivot::launch {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseLaunchSpec(yaml, "spec.yaml");
  } catch (const pivot::mesh::MeshError& e) {
    return e.what();
  }
  return "";
}

TEST(LaunchSpec, ParsesEveryField) {
  const auto spec = ParseLaunchSpec(R"(name: demo
processes:
  - name: robot
    command: hrp2_gateway
    args: [--mode, lockstep]
    restart: on-failure
    max_restarts: 2
    env: {A: "1"}
    start_delay: 0.25
  - name: tool
    command: /bin/true
    required: false
)", "spec.yaml");
  ASSERT_EQ(spec.processes.size(), 2u);
  EXPECT_EQ(spec.name, "demo");
  EXPECT_EQ(spec.processes[0].args, (std::vector<std::string>{"--mode", "lockstep"}));
  EXPECT_EQ(spec.processes[0].restart, RestartPolicy::kOnFailure);
  EXPECT_EQ(spec.processes[0].max_restarts, 2);
  EXPECT_EQ(spec.processes[0].env.at("A"), "1");
  EXPECT_DOUBLE_EQ(spec.processes[0].start_delay_s, 0.25);
  EXPECT_FALSE(spec.processes[1].required);
}

TEST(LaunchSpec, ErrorsNameFileLineAndProblem) {
  EXPECT_EQ(ErrorOf("processes:\n  - name: a\n    comand: x\n").rfind("spec.yaml:3:5: unknown key 'comand'", 0), 0u)
      << ErrorOf("processes:\n  - name: a\n    comand: x\n");
  EXPECT_NE(ErrorOf("processes:\n  - name: a\n    command: x\n  - name: a\n    command: y\n")
                .find("spec.yaml:4:11: duplicate process name 'a'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("processes:\n  - name: a\n    command: x\n    restart: sometimes\n")
                .find("spec.yaml:4:14: restart must be"),
            std::string::npos);
  EXPECT_NE(ErrorOf("processes: [\n").find("spec.yaml:"), std::string::npos);
  EXPECT_NE(ErrorOf("processes:\n  - name: a\n").find("has no 'command'"), std::string::npos);
  EXPECT_NE(ErrorOf("processes: []\n").find("non-empty"), std::string::npos);
  EXPECT_NE(ErrorOf("processes:\n  - name: a\n    command: x\n    max_restarts: many\n")
                .find("spec.yaml:4:19: max_restarts has the wrong type"),
            std::string::npos);
}

TEST(LaunchSpec, MissingFileIsAnError) {
  EXPECT_THROW(LoadLaunchSpec("/nonexistent/launch.yaml"), pivot::mesh::MeshError);
}

struct Captured {
  char* buffer = nullptr;
  size_t size = 0;
  FILE* file = open_memstream(&buffer, &size);
  std::string Text() {
    std::fflush(file);
    return std::string(buffer, size);
  }
  ~Captured() {
    std::fclose(file);
    free(buffer);
  }
};

TEST(Launcher, RequiredProcessDeathStopsTheRestAndSaysWhy) {
  const auto spec = ParseLaunchSpec(R"(processes:
  - name: sleeper
    command: sleep
    args: ["30"]
  - name: failer
    command: sh
    args: [-c, "echo about to fail; exit 3"]
)", "spec.yaml");
  Captured out;
  LauncherOptions options;
  options.out = out.file;
  pivot::mesh::StopToken stop;
  const auto t0 = std::chrono::steady_clock::now();
  const auto summary = RunLaunch(spec, options, stop);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  EXPECT_EQ(summary.exit_code, 1);
  EXPECT_NE(summary.reason.find("'failer'"), std::string::npos) << summary.reason;
  EXPECT_NE(summary.reason.find("exited with code 3"), std::string::npos) << summary.reason;
  const std::string text = out.Text();
  EXPECT_NE(text.find("[failer] about to fail"), std::string::npos) << text;
  EXPECT_NE(text.find("'sleeper'"), std::string::npos) << text;  // stopped and reported
}

TEST(Launcher, RestartsOnFailureUpToTheLimit) {
  const auto spec = ParseLaunchSpec(R"(processes:
  - name: flaky
    command: sh
    args: [-c, "exit 2"]
    restart: on-failure
    max_restarts: 2
)", "spec.yaml");
  Captured out;
  LauncherOptions options;
  options.out = out.file;
  pivot::mesh::StopToken stop;
  const auto summary = RunLaunch(spec, options, stop);
  EXPECT_EQ(summary.exits.size(), 3u);  // first run + 2 restarts
  EXPECT_EQ(summary.exit_code, 1);
  EXPECT_NE(out.Text().find("restart 2 of 2"), std::string::npos);
}

TEST(Launcher, StopRequestTerminatesChildren) {
  const auto spec = ParseLaunchSpec("processes:\n  - name: s\n    command: sleep\n    args: [\"60\"]\n",
                                    "spec.yaml");
  Captured out;
  LauncherOptions options;
  options.out = out.file;
  pivot::mesh::StopToken stop;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop.RequestStop();
  });
  const auto summary = RunLaunch(spec, options, stop);
  stopper.join();
  EXPECT_EQ(summary.exit_code, 0);
  ASSERT_EQ(summary.exits.size(), 1u);
  EXPECT_EQ(summary.exits[0].signal, SIGTERM);
  EXPECT_TRUE(summary.exits[0].expected);
}

TEST(Launcher, UnknownCommandIsReported) {
  const auto spec = ParseLaunchSpec("processes:\n  - name: ghost\n    command: no-such-program-xyz\n",
                                    "spec.yaml");
  Captured out;
  LauncherOptions options;
  options.out = out.file;
  pivot::mesh::StopToken stop;
  const auto summary = RunLaunch(spec, options, stop);
  EXPECT_EQ(summary.exit_code, 1);
  EXPECT_NE(summary.reason.find("cannot run 'no-such-program-xyz'"), std::string::npos)
      << summary.reason;
}

}  // namespace
}  // namespace pivot::launch
