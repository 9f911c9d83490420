// A gtest program for temp_dir_test: each case makes a directory with MakeTempDir and prints
// its path; Probe.Fails fails on purpose (run only by the test, with --gtest_filter).
#include <filesystem>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "pivot/testing/subprocess.h"

namespace {

class Probe : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    suite_dir_ = new std::string(pivot::testing::MakeTempDir("temp_dir_probe_suite"));
    std::cout << "suite_dir=" << *suite_dir_ << "\n";
  }
  static void TearDownTestSuite() {
    delete suite_dir_;
    suite_dir_ = nullptr;
  }
  static std::string* suite_dir_;
};
std::string* Probe::suite_dir_ = nullptr;

TEST_F(Probe, Passes) {
  std::cout << "test_dir=" << pivot::testing::MakeTempDir("temp_dir_probe_pass") << "\n";
}

// The suite's directory outlives the test that ran first.
TEST_F(Probe, SeesTheSuiteDirectory) { EXPECT_TRUE(std::filesystem::is_directory(*suite_dir_)); }

TEST_F(Probe, Fails) {
  std::cout << "test_dir=" << pivot::testing::MakeTempDir("temp_dir_probe_fail") << "\n";
  ADD_FAILURE() << "failing on purpose";
}

}  // namespace
