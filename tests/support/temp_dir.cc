// Temporary directories of the cross-process tests, and who cleans them up.
//
// A scene test leaves a recording of ~90 MB; left behind by every run, a few CI runs fill /tmp.
// What a failed test left is the evidence to read, so the rule is: a directory goes when the
// test (or suite, or program) that made it has passed, and stays, named on stdout, when it failed.
#include <stdlib.h>

#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pivot/testing/subprocess.h"

namespace pivot::testing {
namespace {

// Keyed by the scope that made the directories: "suite.test", "suite." or "" (the program).
class TempDirJanitor : public ::testing::EmptyTestEventListener {
 public:
  void Add(const std::string& scope, const std::string& dir) {
    const std::lock_guard<std::mutex> lock(mutex_);
    dirs_[scope].push_back(dir);
  }

  void OnTestEnd(const ::testing::TestInfo& t) override {
    Settle(std::string(t.test_suite_name()) + "." + t.name(), !t.result()->Failed());
  }
  void OnTestSuiteEnd(const ::testing::TestSuite& s) override {
    Settle(std::string(s.name()) + ".", !s.Failed());
  }
  void OnTestProgramEnd(const ::testing::UnitTest& u) override { Settle("", !u.Failed()); }

 private:
  void Settle(const std::string& scope, bool passed) {
    std::vector<std::string> dirs;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      const auto it = dirs_.find(scope);
      if (it == dirs_.end()) return;
      dirs.swap(it->second);
      dirs_.erase(it);
    }
    const bool keep = !passed || std::getenv("PIVOT_KEEP_TEST_DIRS") != nullptr;
    for (const std::string& d : dirs) {
      if (keep) {
        std::cout << "[   KEPT   ] " << d << (passed ? "" : " (what the failed test left)") << "\n";
        continue;
      }
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
      if (ec) std::cout << "[ NOT GONE ] " << d << ": " << ec.message() << "\n";
    }
  }

  std::mutex mutex_;
  std::map<std::string, std::vector<std::string>> dirs_;
};

// Appended on first use: a test program that makes no directory has no janitor. gtest owns it.
TempDirJanitor& Janitor() {
  static TempDirJanitor* janitor = [] {
    auto* j = new TempDirJanitor;
    ::testing::UnitTest::GetInstance()->listeners().Append(j);
    return j;
  }();
  return *janitor;
}

std::string CurrentScope() {
  const ::testing::UnitTest* u = ::testing::UnitTest::GetInstance();
  if (const ::testing::TestInfo* t = u->current_test_info())
    return std::string(t->test_suite_name()) + "." + t->name();
  if (const ::testing::TestSuite* s = u->current_test_suite()) return std::string(s->name()) + ".";
  return "";
}

std::string MakeFreshDir(const std::string& prefix) {
  std::string pattern = "/tmp/" + prefix + "_XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
  return pattern;
}

}  // namespace

std::string MakeTempDir(const std::string& prefix) {
  std::string dir = MakeFreshDir(prefix);
  Janitor().Add(CurrentScope(), dir);
  return dir;
}

ScopedTempDir::ScopedTempDir(const std::string& prefix) : path_(MakeFreshDir(prefix)) {}

ScopedTempDir::~ScopedTempDir() {
  if (keep_ || std::getenv("PIVOT_KEEP_TEST_DIRS") != nullptr) {
    std::cerr << "kept " << path_ << "\n";
    return;
  }
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
  if (ec) std::cerr << "could not remove " << path_ << ": " << ec.message() << "\n";
}

}  // namespace pivot::testing
