// MakeTempDir's clean-up rule, on a real gtest program (temp_dir_probe): a passing test's
// directory is gone when the program ends, a failing one's stays and is named.
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pivot/testing/subprocess.h"

namespace {

using pivot::testing::RunCommand;
using pivot::testing::RunResult;

// Every "key=PATH" line of the probe's output.
std::vector<std::string> Paths(const std::string& output, const std::string& key) {
  std::vector<std::string> paths;
  const std::regex line(key + "=(\\S+)");
  for (std::sregex_iterator it(output.begin(), output.end(), line), end; it != end; ++it)
    paths.push_back((*it)[1]);
  return paths;
}

RunResult Probe(const std::string& filter, std::vector<std::pair<std::string, std::string>> env = {}) {
  return RunCommand({"temp_dir_probe", "--gtest_filter=" + filter}, std::move(env), std::chrono::seconds(60));
}

TEST(TempDir, PassingTestsLeaveNothingBehind) {
  const RunResult r = Probe("Probe.Passes:Probe.SeesTheSuiteDirectory");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto test_dirs = Paths(r.output, "test_dir");
  const auto suite_dirs = Paths(r.output, "suite_dir");
  ASSERT_EQ(test_dirs.size(), 1u) << r.output;
  ASSERT_EQ(suite_dirs.size(), 1u) << r.output;
  EXPECT_FALSE(std::filesystem::exists(test_dirs[0])) << r.output;
  EXPECT_FALSE(std::filesystem::exists(suite_dirs[0])) << r.output;
}

TEST(TempDir, AFailingTestKeepsAndNamesItsDirectory) {
  const RunResult r = Probe("Probe.Fails");
  EXPECT_NE(r.exit_code, 0) << r.output;
  const auto test_dirs = Paths(r.output, "test_dir");
  const auto suite_dirs = Paths(r.output, "suite_dir");
  ASSERT_EQ(test_dirs.size(), 1u) << r.output;
  ASSERT_EQ(suite_dirs.size(), 1u) << r.output;
  EXPECT_TRUE(std::filesystem::is_directory(test_dirs[0])) << r.output;
  EXPECT_NE(r.output.find("KEPT   ] " + test_dirs[0]), std::string::npos) << r.output;
  // The suite failed too (one of its tests did), so its directory stays as well.
  EXPECT_TRUE(std::filesystem::is_directory(suite_dirs[0])) << r.output;
  for (const auto& d : test_dirs) std::filesystem::remove_all(d);
  for (const auto& d : suite_dirs) std::filesystem::remove_all(d);
}

TEST(TempDir, KeepTestDirsKeepsEvenPassingOnes) {
  const RunResult r = Probe("Probe.Passes", {{"PIVOT_KEEP_TEST_DIRS", "1"}});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto test_dirs = Paths(r.output, "test_dir");
  ASSERT_EQ(test_dirs.size(), 1u) << r.output;
  EXPECT_TRUE(std::filesystem::is_directory(test_dirs[0])) << r.output;
  for (const auto& d : test_dirs) std::filesystem::remove_all(d);
  for (const auto& d : Paths(r.output, "suite_dir")) std::filesystem::remove_all(d);
}

}  // namespace
