#include "mesh_fixture.h"

#include <atomic>
#include <fstream>
#include <sstream>

#include "pivot/testing/subprocess.h"

namespace pivot::cyclone_test {

pivot::launch::LaunchSpec MeshSpec(const MeshOptions& options) {
  using pivot::launch::ProcessSpec;
  pivot::launch::LaunchSpec spec;
  spec.name = "cyclone-interop";
  auto add = [&](const std::string& name, std::vector<std::string> args, bool required) {
    ProcessSpec p;
    p.name = name;
    p.command = name;
    p.args = std::move(args);
    p.args.insert(p.args.end(), {"--domain", std::to_string(options.domain), "--name", name});
    p.required = required;
    spec.processes.push_back(std::move(p));
  };
  // Lockstep: the robot steps only when the controller answers, so the mesh runs in sim
  // time as fast as the machine allows and a slow test host changes nothing but wall time.
  add("hrp2_gateway", {"--mode", "lockstep", "--seed", "1"}, true);
  add("pivot_control", {}, true);
  if (options.estimator) add("pivot_estimator", {}, true);
  if (options.operator_gateway) add("operator_gateway", {}, true);
  return spec;
}

MeshRun::MeshRun(pivot::launch::LaunchSpec spec, std::string log_path)
    : log_path_(std::move(log_path)), ended_(std::make_shared<std::atomic<bool>>(false)) {
  log_ = std::fopen(log_path_.c_str(), "w");
  pivot::launch::LauncherOptions lo;
  lo.bin_dir = pivot::testing::BinDir();
  lo.out = log_ ? log_ : stderr;
  lo.grace = std::chrono::milliseconds(5000);
  thread_ = std::thread([this, spec = std::move(spec), lo, ended = ended_] {
    summary_ = pivot::launch::RunLaunch(spec, lo, stop_);
    ended->store(true);
  });
}

MeshRun::~MeshRun() {
  Stop();
  if (log_) std::fclose(log_);
}

void MeshRun::Stop() {
  stop_.RequestStop();
  if (thread_.joinable()) thread_.join();
}

bool MeshRun::running() const { return !ended_->load(); }

std::string MeshRun::Log() const {
  if (log_) std::fflush(log_);
  return pivot::testing::ReadFile(log_path_);
}

int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++n;
  }
  return n;
}

}  // namespace pivot::cyclone_test
