// `pivot`: operator and developer tool of the mesh (habits of `ros2` and `fastdds`).
#include <spdlog/spdlog.h>

#include "commands.h"
#include "pivot/mesh/domain.h"
#include "pivot/mesh/profiles.h"

namespace pivot::cli {

pivot::mesh::StopToken& CliContext::stop() const { return pivot::mesh::ProcessStopToken(); }

std::unique_ptr<pivot::mesh::Node> CliContext::MakeNode(
    const std::string& name,
    std::function<void(const pivot::mesh::DiscoveredEndpoint&)> on_discovery) const {
  pivot::mesh::Node::Options options;
  options.name = name;
  options.domain = pivot::mesh::ResolveDomain(common.domain);
  options.robot = pivot::mesh::ResolveRobot(common.robot);
  options.profile_path = pivot::mesh::ResolveProfilePath(common.profile);
  options.on_discovery = std::move(on_discovery);
  return std::make_unique<pivot::mesh::Node>(options);
}

}  // namespace pivot::cli

int main(int argc, char** argv) {
  pivot::cli::CliContext context;
  // Before any thread exists, so every DDS thread inherits the blocked signals.
  pivot::mesh::InstallStopSignals();

  CLI::App app{"pivot mesh tool: inspect, launch and record the mesh"};
  app.require_subcommand(1);
  app.fallthrough();  // global flags may follow the sub-command too
  pivot::mesh::AddCommonOptions(app, &context.common);
  pivot::cli::AddStatusCommand(app, context);
  pivot::cli::AddTopicsCommand(app, context);
  pivot::cli::AddLaunchCommand(app, context);
  pivot::cli::AddEchoCommand(app, context);
  pivot::cli::AddRecordCommand(app, context);
  pivot::cli::AddReplayCommand(app, context);
  pivot::cli::AddBagCommand(app, context);
  pivot::cli::AddPlotCommands(app, context);
  pivot::cli::AddScenarioCommand(app, context);
  pivot::cli::AddMoveCommand(app, context);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  pivot::mesh::SetupLogging("pivot", context.common.log_level);
  try {
    return context.run ? context.run() : 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
