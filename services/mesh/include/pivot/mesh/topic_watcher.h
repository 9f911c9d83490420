#pragma once
// Keeps the topics of a domain as discovery reports them: name → type and endpoint counts.
// Tools that handle any type (echo, record) use it to learn a topic's type before reading it.
// Feed it from Node::Options::on_discovery.

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "pivot/mesh/node.h"

namespace pivot::mesh {

struct TopicInfo {
  std::string name;
  std::string type_name;
  bool keyed = false;
  size_t writers = 0;
  size_t readers = 0;
};

class TopicWatcher {
 public:
  /// Pass to Node::Options::on_discovery (keep the watcher alive as long as the Node).
  void OnDiscovery(const DiscoveredEndpoint& endpoint);

  std::vector<TopicInfo> Topics() const;
  /// Waits until a writer of `topic` is known, up to `timeout`.
  std::optional<TopicInfo> WaitForWriter(const std::string& topic,
                                         std::chrono::milliseconds timeout) const;
  /// Number of discovery events seen so far (lets pollers notice changes cheaply).
  uint64_t generation() const;

 private:
  struct Entry {
    std::string type_name;
    bool keyed = false;
    std::set<std::string> writers, readers;
  };
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::map<std::string, Entry> topics_;
  uint64_t generation_ = 0;
};

}  // namespace pivot::mesh
