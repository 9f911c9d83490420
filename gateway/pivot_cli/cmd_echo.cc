// pivot echo TOPIC: print every message of a topic as one JSON line, for any project type.
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdio>
#include <mutex>

#include "commands.h"
#include "pivot/mesh/profiles.h"
#include "pivot/mesh/topic_watcher.h"
#include "pivot/bag/raw_types.h"

namespace pivot::cli {

void AddEchoCommand(CLI::App& app, CliContext& context) {
  auto* cmd = app.add_subcommand("echo", "print the messages of a topic as JSON lines");
  struct Flags {
    std::string topic;
    std::string type;
    int count = 0;
    double discovery_s = 10.0;
  };
  auto flags = std::make_shared<Flags>();
  cmd->add_option("topic", flags->topic, "topic name, e.g. pivot/robot/state")->required();
  cmd->add_option("--type", flags->type, "type name if no writer is up yet (default: from discovery)");
  cmd->add_option("--count", flags->count, "exit after this many messages (default: run until Ctrl-C)");
  cmd->add_option("--discovery-timeout", flags->discovery_s,
                  "seconds to wait for a writer of the topic (default 10)");
  cmd->callback([&context, flags] {
    context.run = [&context, flags]() -> int {
      // Before the node: its DDS threads call the callbacks below until it is destroyed.
      pivot::mesh::TopicWatcher watcher;
      std::mutex mutex;
      std::atomic<int> printed{0};
      auto node = context.MakeNode("pivot-echo", [&watcher](const pivot::mesh::DiscoveredEndpoint& e) {
        watcher.OnDiscovery(e);
      });
      std::string type_name = flags->type;
      if (type_name.empty()) {
        const auto info = watcher.WaitForWriter(
            flags->topic, std::chrono::milliseconds(static_cast<int>(flags->discovery_s * 1000)));
        if (!info) {
          spdlog::error("no writer of '{}' appeared within {} s (pass --type to wait anyway)",
                        flags->topic, flags->discovery_s);
          return 1;
        }
        type_name = info->type_name;
      }
      const auto* type = pivot::bag::ProjectTypes().Find(type_name);
      if (type == nullptr) {
        spdlog::error("topic '{}' has type '{}', which is not a project IDL type", flags->topic,
                      type_name);
        return 1;
      }
      node->CreateRawReader(
          flags->topic, pivot::bag::RawTypeFor(*type), pivot::mesh::profile::kRecord,
          [&](const pivot::mesh::RawSample& sample, const pivot::mesh::SampleMeta&) {
            std::string line;
            try {
              line = pivot::idl_codec::DecodeOrdered(*type, sample.bytes.data(), sample.bytes.size()).dump();
            } catch (const std::exception& e) {
              line = nlohmann::json{{"_decode_error", e.what()}}.dump();
            }
            std::lock_guard<std::mutex> lock(mutex);
            if (flags->count > 0 && printed >= flags->count) return;
            std::printf("%s\n", line.c_str());
            std::fflush(stdout);
            if (++printed == flags->count) context.stop().RequestStop();
          });
      while (!context.stop().WaitFor(std::chrono::milliseconds(200))) {
      }
      return 0;
    };
  });
}

}  // namespace pivot::cli
