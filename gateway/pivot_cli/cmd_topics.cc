// pivot topics: the topics seen in discovery, with their types and endpoint counts.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <map>
#include <mutex>
#include <set>

#include "commands.h"

namespace pivot::cli {

void AddTopicsCommand(CLI::App& app, CliContext& context) {
  auto* cmd = app.add_subcommand("topics", "list the topics seen on the domain");
  auto wait_s = std::make_shared<double>(1.5);
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--wait", *wait_s, "seconds to listen to discovery (default 1.5)");
  cmd->add_flag("--json", *json, "print JSON");
  cmd->callback([&context, wait_s, json] {
    context.run = [&context, wait_s, json]() -> int {
      struct Topic {
        std::string type;
        std::set<std::string> writers, readers;
      };
      std::mutex mutex;
      std::map<std::string, Topic> topics;
      auto node = context.MakeNode("pivot-topics", [&](const pivot::mesh::DiscoveredEndpoint& e) {
        std::lock_guard<std::mutex> lock(mutex);
        auto& t = topics[e.topic];
        t.type = e.type_name;
        auto& set = e.is_writer ? t.writers : t.readers;
        if (e.alive) {
          set.insert(e.guid);
        } else {
          set.erase(e.guid);
        }
      });
      context.stop().WaitFor(std::chrono::milliseconds(static_cast<int>(*wait_s * 1000)));
      std::lock_guard<std::mutex> lock(mutex);
      if (*json) {
        nlohmann::json all = nlohmann::json::array();
        for (const auto& [name, t] : topics) {
          all.push_back({{"topic", name}, {"type", t.type}, {"writers", t.writers.size()},
                         {"readers", t.readers.size()}});
        }
        std::printf("%s\n", all.dump().c_str());
        return 0;
      }
      std::printf("%-36s %-36s %7s %7s\n", "TOPIC", "TYPE", "WRITERS", "READERS");
      for (const auto& [name, t] : topics) {
        std::printf("%-36s %-36s %7zu %7zu\n", name.c_str(), t.type.c_str(), t.writers.size(),
                    t.readers.size());
      }
      if (topics.empty()) std::printf("(no topics seen on this domain)\n");
      return 0;
    };
  });
}

}  // namespace pivot::cli
