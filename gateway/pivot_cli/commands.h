#pragma once
// The `pivot` command line tool: one file per sub-command, each registering itself on the
// CLI11 app. Global flags (--domain, --profile, --log-level) live in CliContext.

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>

#include "pivot/mesh/node.h"
#include "pivot/mesh/service.h"

namespace pivot::cli {

struct CliContext {
  pivot::mesh::CommonOptions common;
  /// Set by the chosen sub-command; main() runs it after parsing.
  std::function<int()> run;
  /// Creates the tool's DDS node on the resolved domain and profile.
  std::unique_ptr<pivot::mesh::Node> MakeNode(
      const std::string& name,
      std::function<void(const pivot::mesh::DiscoveredEndpoint&)> on_discovery = nullptr) const;
  /// The stop token SIGINT/SIGTERM trigger.
  pivot::mesh::StopToken& stop() const;
};

void AddStatusCommand(CLI::App& app, CliContext& context);
void AddTopicsCommand(CLI::App& app, CliContext& context);
void AddLaunchCommand(CLI::App& app, CliContext& context);
void AddEchoCommand(CLI::App& app, CliContext& context);
void AddRecordCommand(CLI::App& app, CliContext& context);
void AddReplayCommand(CLI::App& app, CliContext& context);
void AddBagCommand(CLI::App& app, CliContext& context);
void AddPlotCommands(CLI::App& app, CliContext& context);
void AddScenarioCommand(CLI::App& app, CliContext& context);
void AddMoveCommand(CLI::App& app, CliContext& context);

}  // namespace pivot::cli
