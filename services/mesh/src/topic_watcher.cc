#include "pivot/mesh/topic_watcher.h"

namespace pivot::mesh {

void TopicWatcher::OnDiscovery(const DiscoveredEndpoint& e) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& entry = topics_[e.topic];
    entry.type_name = e.type_name;
    entry.keyed = e.keyed;
    auto& set = e.is_writer ? entry.writers : entry.readers;
    if (e.alive) {
      set.insert(e.guid);
    } else {
      set.erase(e.guid);
    }
    ++generation_;
  }
  cv_.notify_all();
}

std::vector<TopicInfo> TopicWatcher::Topics() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<TopicInfo> out;
  for (const auto& [name, e] : topics_) {
    out.push_back({name, e.type_name, e.keyed, e.writers.size(), e.readers.size()});
  }
  return out;
}

std::optional<TopicInfo> TopicWatcher::WaitForWriter(const std::string& topic,
                                                     std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  const bool found = cv_.wait_for(lock, timeout, [&] {
    auto it = topics_.find(topic);
    return it != topics_.end() && !it->second.writers.empty();
  });
  if (!found) return std::nullopt;
  const auto& e = topics_.at(topic);
  return TopicInfo{topic, e.type_name, e.keyed, e.writers.size(), e.readers.size()};
}

uint64_t TopicWatcher::generation() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return generation_;
}

}  // namespace pivot::mesh
