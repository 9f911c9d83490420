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
  /// Messages are read ahead by the calling thread; the publishing thread sleeps (absolute
  /// CLOCK_MONOTONIC deadline) until 2 ms before each one, spins to the due time, stamps
  /// the publish time (source timestamp) and writes.
  bool realtime_priority = true;
  bool IsValid(std::string* why) const;
};

struct ReplaySummary {
  uint64_t published = 0;
  uint64_t loops = 0;
  /// Publish time (stamped right before the write) minus scheduled time.
  double lateness_p50_us = 0;
  double lateness_p99_us = 0;
  double lateness_max_us = 0;
  /// Duration of the write calls (Fast DDS: serialization, history, hand-off to transports).
  double write_p99_us = 0;
  double write_max_us = 0;
  uint64_t write_errors = 0;  ///< writes Fast DDS refused
  /// Messages 0.9 ms or more late because the real-time publishing thread, runnable, was not
  /// run across their due time (the kernel or the hypervisor kept the CPU: seen here for up
  /// to ~7 ms on a loaded 2-core VM). Only counted with real-time priority.
  /// `stall_max_us` is the longest stall seen, whether it delayed a message or not.
  uint64_t stalled = 0;
  double stall_max_us = 0;
  /// Messages 0.9 ms or more late, not by a stall, because they fell due while the previous
  /// write call was still inside Fast DDS (one blocked call, or a burst of due messages
  /// written back to back).
  uint64_t behind_write = 0;
  /// Messages waited for with a 300 us spin instead of the usual 2 ms, because the thread's
  /// running share was over 80 % (staying clear of the kernel's RT throttling).
  uint64_t short_spin = 0;
  std::vector<std::string> topics;
  std::vector<std::string> unmatched_topics;  ///< no reader matched before the start
};

/// The XML profile (profiles.h) the project uses for writers of `topic`, whose type is keyed
/// (has @key members) or not.
std::string WriterProfileForTopic(const std::string& topic, bool keyed);

/// Replays until the end (or until `stop` with loop). Throws pivot::mcap::Error for a bad
/// file and MeshError for bad options or a recording without a single replayable topic.
/// `progress(t_s, total_s)` is called about once a second.
ReplaySummary Replay(pivot::mesh::Node& node, const ReplayOptions& options,
                     const pivot::mesh::StopToken& stop,
                     const std::function<void(double, double)>& progress = nullptr);

}  // namespace pivot::bag
