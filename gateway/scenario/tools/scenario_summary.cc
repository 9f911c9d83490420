// scenario_summary: scores an existing recording against a scenario file, without running
// anything (re-check a run after editing its `expect:` bounds, or inspect a recording).
//   scenario_summary SCENARIO.yaml RUN.mcap [--wall-time S] [--out summary.json] [--json]
// Exit status: 0 when every expectation held, 1 when one failed, 2 on bad input.
#include <iostream>

#include <CLI/CLI.hpp>

#include "pivot/scenario/expectations.h"
#include "pivot/scenario/summary.h"

int main(int argc, char** argv) {
  CLI::App app("Score a recorded scene against its scenario file (pivot_scenario)");
  std::string scenario, recording, out;
  pivot::scenario::RunInfo run;
  bool print_json = false;
  app.add_option("scenario", scenario, "scenario file (.yaml)")->required();
  app.add_option("recording", recording, "MCAP recording of the run")->required();
  app.add_option("--wall-time", run.wall_time_s, "wall-clock duration of the run [s] (for rtf)");
  app.add_option("--out", out, "write the summary JSON here");
  app.add_flag("--json", print_json, "print the summary JSON instead of the report");
  CLI11_PARSE(app, argc, argv);
  try {
    const auto spec = pivot::scenario::LoadScenario(scenario);
    auto summary = pivot::scenario::ComputeSummary(spec, recording, run);
    const bool ok =
        pivot::scenario::FinishSummary(&summary, pivot::scenario::CheckExpectations(spec, summary));
    if (!out.empty()) pivot::scenario::WriteSummary(summary, out);
    std::cout << (print_json ? summary.dump(2) + "\n" : pivot::scenario::SummaryReport(summary));
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "scenario_summary: " << e.what() << "\n";
    return 2;
  }
}
