// pivot topics: the topics seen in discovery, with their types and endpoint counts.
#include <nlohmann/json.hpp>

#include <cstdio>

#include "commands.h"
#include "pivot/mesh/topic_watcher.h"

namespace pivot::cli {

void AddTopicsCommand(CLI::App& app, CliContext& context) {
  auto* cmd = app.add_subcommand("topics", "list the topics seen on the domain");
  auto wait_s = std::make_shared<double>(1.5);
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--wait", *wait_s, "seconds to listen to discovery (default 1.5)");
  cmd->add_flag("--json", *json, "print JSON");
  cmd->callback([&context, wait_s, json] {
    context.run = [&context, wait_s, json]() -> int {
      pivot::mesh::TopicWatcher watcher;
      auto node = context.MakeNode("pivot-topics", [&watcher](const pivot::mesh::DiscoveredEndpoint& e) {
        watcher.OnDiscovery(e);
      });
      context.stop().WaitFor(std::chrono::milliseconds(static_cast<int>(*wait_s * 1000)));
      const auto topics = watcher.Topics();
      if (*json) {
        nlohmann::json all = nlohmann::json::array();
        for (const auto& t : topics) {
          all.push_back({{"topic", t.name}, {"type", t.type_name}, {"writers", t.writers},
                         {"readers", t.readers}});
        }
        std::printf("%s\n", all.dump().c_str());
        return 0;
      }
      std::printf("%-36s %-36s %7s %7s\n", "TOPIC", "TYPE", "WRITERS", "READERS");
      for (const auto& t : topics) {
        std::printf("%-36s %-36s %7zu %7zu\n", t.name.c_str(), t.type_name.c_str(), t.writers,
                    t.readers);
      }
      if (topics.empty()) std::printf("(no topics seen on this domain)\n");
      return 0;
    };
  });
}

}  // namespace pivot::cli
