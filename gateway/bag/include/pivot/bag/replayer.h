#pragma once
// Republishes an MCAP recording on a domain with the original timing (scaled by a rate
// factor), optionally filtered by topic, from a start offset, looping. Each topic is written
// raw (the recorded CDR bytes unchanged) with the QoS profile the project uses for it, so live
// services match the replay as they would the original writers; this is how a recording can
// stand in for the robot gateway.

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "pivot/mesh/node.h"
#include "pivot/mesh/service.h"

namespace pivot::bag {

struct ReplayOptions {
  std::string input;
  double rate = 1.0;                  ///< 2.0 = twice as fast; must be > 0
  std::vector<std::string> topics;    ///< glob patterns; empty = every recorded topic
  double start_s = 0.0;               ///< skip this much of the recording's beginning
  bool loop = false;                  ///< start again at the end until stopped
  /// Before starting, wait up to this long until every replayed topic has at least
  /// `min_readers` matched readers (0: do not wait).
  std::chrono::milliseconds discovery_timeout{10000};
  int min_readers = 1;
  /// Run the publishing thread SCHED_FIFO (needs CAP_SYS_NICE, e.g. root) so that timing
  /// holds to well under a millisecond on a busy machine; falls back with a warning.
  bool realtime_priority = true;
  bool IsValid(std::string* why) const;
};

struct ReplaySummary {
  uint64_t published = 0;
  uint64_t loops = 0;
  double lateness_p50_us = 0;   ///< write time minus scheduled time
  double lateness_p99_us = 0;
  double lateness_max_us = 0;
  std::vector<std::string> topics;
  std::vector<std::string> unmatched_topics;  ///< no reader matched before the start
};

/// The XML profile (profiles.h) the project uses for writers of `topic`.
std::string WriterProfileForTopic(const std::string& topic);

/// Replays until the end (or until `stop` with loop). Throws pivot::mcap::Error for a bad
/// file and MeshError for bad options or a recording without a single replayable topic.
/// `progress(t_s, total_s)` is called about once a second.
ReplaySummary Replay(pivot::mesh::Node& node, const ReplayOptions& options,
                     const pivot::mesh::StopToken& stop,
                     const std::function<void(double, double)>& progress = nullptr);

}  // namespace pivot::bag
