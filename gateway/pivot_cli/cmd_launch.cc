// pivot launch SPEC.yaml: start the processes a spec lists and supervise them.
#include <spdlog/spdlog.h>

#include "commands.h"
#include "pivot/launch/launcher.h"
#include "pivot/mesh/domain.h"

namespace pivot::cli {

void AddLaunchCommand(CLI::App& app, CliContext& context) {
  auto* cmd = app.add_subcommand("launch", "start the processes of a launch spec (deploy/launch/*.yaml)");
  auto spec_path = std::make_shared<std::string>();
  auto grace_s = std::make_shared<double>(5.0);
  cmd->add_option("spec", *spec_path, "launch spec YAML file")->required();
  cmd->add_option("--grace", *grace_s, "seconds between SIGTERM and SIGKILL when stopping (default 5)");
  cmd->callback([&context, spec_path, grace_s] {
    context.run = [&context, spec_path, grace_s]() -> int {
      const auto spec = pivot::launch::LoadLaunchSpec(*spec_path);
      pivot::launch::LauncherOptions options;
      // Children inherit the launcher's domain, robot and profile choice.
      options.env.emplace_back("PIVOT_DOMAIN",
                               std::to_string(pivot::mesh::ResolveDomain(context.common.domain)));
      if (const std::string robot = pivot::mesh::ResolveRobot(context.common.robot); !robot.empty()) {
        options.env.emplace_back("PIVOT_ROBOT", robot);
      }
      if (!context.common.profile.empty()) options.env.emplace_back("PIVOT_PROFILE", context.common.profile);
      options.grace = std::chrono::milliseconds(static_cast<int>(*grace_s * 1000));
      const auto summary = pivot::launch::RunLaunch(spec, options, context.stop());
      std::printf("[launch] %s: %s (exit %d)\n", spec.name.empty() ? spec_path->c_str() : spec.name.c_str(),
                  summary.reason.c_str(), summary.exit_code);
      return summary.exit_code;
    };
  });
}

}  // namespace pivot::cli
