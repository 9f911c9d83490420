// One `pivot scenario` run for the scene tests: the scene from deploy/scenarios/, on a private
// domain, its summary.json parsed (null when the run wrote none).
#pragma once

#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pivot/testing/subprocess.h"

namespace pivot::testing {

struct SceneRun {
  int exit_code = -1;
  std::string output;
  nlohmann::json summary;
  std::string out_dir;  ///< summary.json, run.mcap, processes.log
};

inline SceneRun RunScene(const std::string& scene, int domain, std::chrono::minutes timeout,
                         const std::vector<std::string>& extra_args = {}) {
  const std::string out = MakeTempDir("scenario-" + scene);
  std::vector<std::string> argv = {"pivot", "scenario", SourceDir() + "/deploy/scenarios/" + scene + ".yaml",
                                   "--out", out, "--domain", std::to_string(domain)};
  argv.insert(argv.end(), extra_args.begin(), extra_args.end());
  const auto res = RunCommand(argv, {{"PIVOT_SOURCE_DIR", SourceDir()}}, timeout);
  SceneRun r;
  r.exit_code = res.exit_code;
  r.output = res.output;
  r.out_dir = out;
  std::ifstream in(out + "/summary.json");
  if (in) r.summary = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return r;
}

}  // namespace pivot::testing
