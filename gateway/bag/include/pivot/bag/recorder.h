#pragma once
// Records DDS traffic to MCAP (DESIGN §8). Topics are found through discovery; each matching
// topic of a project type gets a raw reader (reliable, deep history) whose DDS callback only
// copies the CDR bytes into a queue; a writer thread apart from the DDS threads drains the
// queue into pivot_mcap. Nothing is dropped silently: queue overflows and samples missing
// from a writer's recorded stream are counted and reported.
//
// What counts as lost. Fast DDS 2.9 reports through SAMPLE_LOST, for a VOLATILE reader that
// joins a running writer, every sample that writer published before the match (its docs:
// "for VOLATILE late-joiner DataReaders, all previous samples to the matching are considered
// lost"; the count arrives with the first HEARTBEAT of each writer, which may come after
// samples of other writers on the same topic were already recorded). Those samples were
// never part of the recording, so the recorder tracks the RTPS sequence number of each
// writer's samples: `lost` = holes in a writer's sequence after its first recorded sample,
// plus any DDS-reported loss that cannot be a sample published before a writer's first
// recorded one; the rest of the DDS-reported count is `late_join`.

#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "pivot/mcap/writer.h"
#include "pivot/mesh/node.h"
#include "pivot/mesh/thread_priority.h"
#include "pivot/mesh/topic_watcher.h"

namespace pivot::bag {

struct RecorderOptions {
  /// Output file. With splitting, parts are named <stem>_0001.mcap, <stem>_0002.mcap, ...
  std::string output;
  /// Glob patterns (fnmatch) of topics to record; empty = every topic of a project type.
  std::vector<std::string> topics;
  /// Glob patterns of topics never to record.
  std::vector<std::string> exclude;
  /// Start a new file when the current one exceeds this many bytes (0 = never).
  uint64_t split_bytes = 0;
  /// Start a new file after this many seconds of recording (0 = never).
  double split_duration_s = 0;
  /// Stop recording after this many seconds (0 = until stopped).
  double max_duration_s = 0;
  /// Messages the queue may hold before new ones are dropped (and counted).
  size_t queue_capacity = 200000;
  /// MCAP chunk size; a killed recorder loses at most one chunk.
  uint64_t chunk_size = 1 << 20;
  /// Recorded as MCAP metadata "pivot".
  int domain = 0;

  bool IsValid(std::string* why) const;
};

struct RecorderCounters {
  std::atomic<uint64_t> received{0};  ///< samples handed over by DDS
  std::atomic<uint64_t> written{0};   ///< messages in the MCAP file(s)
  std::atomic<uint64_t> dropped{0};   ///< queue overflow: received but not written
  /// Samples a writer published after its first recorded sample that never arrived:
  /// sequence holes, and DDS-reported losses no late join explains. Never decreases once
  /// every matched writer has delivered a sample; may settle while a writer has not yet.
  std::atomic<uint64_t> lost{0};
  /// DDS-reported losses of samples published before the writer's first recorded one
  /// (a volatile reader joining a running writer); not part of the recording, not lost.
  std::atomic<uint64_t> late_join{0};
};

class Recorder {
 public:
  /// `node` must be created with `watcher` as its discovery callback; both outlive this.
  Recorder(pivot::mesh::Node& node, pivot::mesh::TopicWatcher& watcher, RecorderOptions options);
  ~Recorder();  // Stop()s

  /// Subscribes to newly discovered matching topics (call periodically, e.g. every 100 ms).
  void Poll();
  /// Drains the queue, closes the file (summary written). Idempotent.
  void Stop();

  const RecorderCounters& counters() const { return counters_; }
  /// Topics being recorded.
  std::vector<std::string> RecordedTopics() const;
  /// Writers the reader of `topic` has matched (0 if it is not recorded): a volatile event
  /// written before its writer matched the recorder's reader is never recorded. Call it from
  /// the thread that calls Poll(), before Stop().
  int MatchedWriters(const std::string& topic) const;
  /// Files written so far.
  std::vector<std::string> Files() const;
  /// True once max_duration_s has passed.
  bool Expired() const;

 private:
  struct Pending {
    uint16_t topic_index;
    uint64_t log_time;
    uint64_t publish_time;
    std::vector<uint8_t> bytes;
  };
  struct TopicState {
    std::string name;
    std::string type_name;
    std::string schema_text;
    uint16_t channel = 0;  // in the current file
  };
  class TopicListener;  // DDS listener of one topic's reader (recorder.cc)
  bool Matches(const std::string& topic) const;
  void Enqueue(uint16_t topic_index, int64_t source_timestamp_ns, const std::vector<uint8_t>& bytes);
  void WriterLoop();
  void OpenFile();  // writer thread only
  void WriteOne(Pending& p);

  pivot::mesh::Node& node_;
  pivot::mesh::TopicWatcher& watcher_;
  RecorderOptions options_;
  RecorderCounters counters_;
  std::chrono::steady_clock::time_point start_;

  mutable std::mutex topics_mutex_;
  std::vector<TopicState> topics_;
  std::set<std::string> subscribed_;
  std::set<std::string> warned_;
  // Owned for the whole process (see TopicListener): a DDS callback may still be in flight
  // when the recorder goes away, and then finds the listener detached instead of freed.
  std::vector<std::pair<pivot::mesh::RawReader*, TopicListener*>> listeners_;

  // Shared by the DDS receive threads (real-time under `pivot record`) and the writer thread,
  // hence priority inheritance. No condition variable: its own internal mutex would be a
  // second lock without it, so the writer thread polls (kWriterPoll) instead of being woken.
  pivot::mesh::PriorityInheritanceMutex queue_mutex_;
  std::deque<Pending> queue_;
  bool stopping_ = false;

  std::unique_ptr<pivot::mcap::Writer> writer_;
  std::vector<std::string> files_;
  std::map<uint16_t, uint16_t> channel_in_file_;  // topic index → channel id (current file)
  std::chrono::steady_clock::time_point file_start_;
  std::thread thread_;
  bool stopped_ = false;
};

}  // namespace pivot::bag
