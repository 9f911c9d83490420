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

// Runs temp_dir_probe on `filter` and collects the one test and one suite directory it printed.
class TempDir : public ::testing::Test {
 protected:
  void RunProbe(const std::string& filter, bool passes,
                std::vector<std::pair<std::string, std::string>> env = {}) {
    const RunResult r = RunCommand({"temp_dir_probe", "--gtest_filter=" + filter}, std::move(env), std::chrono::seconds(60));
    output_ = r.output;
    ASSERT_EQ(r.exit_code == 0, passes) << "exit code " << r.exit_code << "\n" << output_;
    const auto tests = Paths(output_, "test_dir");
    const auto suites = Paths(output_, "suite_dir");
    ASSERT_EQ(tests.size(), 1u) << output_;
    ASSERT_EQ(suites.size(), 1u) << output_;
    test_dir_ = tests[0];
    suite_dir_ = suites[0];
  }
  // What the probe kept on purpose goes here.
  void TearDown() override {
    for (const std::string& d : {test_dir_, suite_dir_})
      if (!d.empty()) std::filesystem::remove_all(d);
  }
  std::string output_, test_dir_, suite_dir_;
};

TEST_F(TempDir, PassingTestsLeaveNothingBehind) {
  ASSERT_NO_FATAL_FAILURE(RunProbe("Probe.Passes:Probe.SeesTheSuiteDirectory", true));
  EXPECT_FALSE(std::filesystem::exists(test_dir_)) << output_;
  EXPECT_FALSE(std::filesystem::exists(suite_dir_)) << output_;
}

TEST_F(TempDir, AFailingTestKeepsAndNamesItsDirectory) {
  ASSERT_NO_FATAL_FAILURE(RunProbe("Probe.Fails", false));
  EXPECT_TRUE(std::filesystem::is_directory(test_dir_)) << output_;
  EXPECT_NE(output_.find("KEPT   ] " + test_dir_), std::string::npos) << output_;
  // The suite failed too (one of its tests did), so its directory stays as well.
  EXPECT_TRUE(std::filesystem::is_directory(suite_dir_)) << output_;
}

TEST_F(TempDir, KeepTestDirsKeepsEvenPassingOnes) {
  ASSERT_NO_FATAL_FAILURE(RunProbe("Probe.Passes", true, {{"PIVOT_KEEP_TEST_DIRS", "1"}}));
  EXPECT_TRUE(std::filesystem::is_directory(test_dir_)) << output_;
}

}  // namespace
