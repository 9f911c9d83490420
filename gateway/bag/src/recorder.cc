#include "pivot/bag/recorder.h"

#include <spdlog/spdlog.h>

#include <fastdds/dds/core/status/BaseStatus.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>

#include "pivot/bag/raw_types.h"
#include "pivot/mesh/profiles.h"

namespace pivot::bag {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

// Topic slots are reserved up front so DDS callbacks can index them while new topics are
// being added by Poll() without the vector ever reallocating under them.
constexpr size_t kMaxTopics = 1024;
// How often the writer thread looks for queued samples when it found none: the log time is
// stamped on arrival, so this only delays the file write (a mesh sends ~1 sample per ms).
constexpr auto kWriterPoll = std::chrono::milliseconds(2);

std::string PartName(const std::string& output, size_t part) {
  if (part == 0) return output;
  const auto dot = output.rfind(".mcap");
  const std::string stem = dot == std::string::npos ? output : output.substr(0, dot);
  char suffix[32];
  std::snprintf(suffix, sizeof(suffix), "_%04zu.mcap", part + 1);
  return stem + suffix;
}

}  // namespace

// Replaces the mesh RawReader's listener on a recorder reader: it takes samples itself so
// that it sees each one's writer GUID and RTPS sequence number, which the mesh callback does
// not pass on and which the loss accounting (recorder.h) needs.
//
// Lifetime: DDS may run a callback that fetched this listener just before it was detached,
// so listeners are never freed (a few hundred bytes per recorded topic); Detach() makes
// any later callback a no-op under `gate_`.
class Recorder::TopicListener : public dds::DataReaderListener {
 public:
  TopicListener(Recorder* recorder, uint16_t index, std::string topic)
      : recorder_(recorder), index_(index), topic_(std::move(topic)) {}

  void Detach() {
    std::lock_guard<std::mutex> lock(gate_);
    recorder_ = nullptr;
  }

  /// Writers matched before this listener was attached.
  void SeedMatched(dds::DataReader* reader) {
    std::lock_guard<std::mutex> lock(gate_);
    AddMatchedLocked(reader);
    UpdateLocked();
  }

  void on_data_available(dds::DataReader* reader) override {
    std::lock_guard<std::mutex> lock(gate_);
    if (recorder_ == nullptr) return;
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      Track(info);
      if (!info.valid_data) continue;
      const int64_t source_ns = static_cast<int64_t>(info.source_timestamp.seconds()) * 1000000000LL +
                                info.source_timestamp.nanosec();
      recorder_->Enqueue(index_, source_ns, sample_.bytes);
    }
    UpdateLocked();
  }

  void on_sample_lost(dds::DataReader* reader, const dds::SampleLostStatus& status) override {
    std::lock_guard<std::mutex> lock(gate_);
    if (recorder_ == nullptr || status.total_count_change <= 0) return;
    // The report comes from a matched writer whose match callback may not have run yet.
    AddMatchedLocked(reader);
    dds_reported_ += static_cast<uint64_t>(status.total_count_change);
    UpdateLocked();
    if (++report_events_ <= 5 || report_events_ % 1000 == 0) {
      spdlog::info("{}: DDS reports {} sample(s) lost (total {}; lost {}, late join {})", topic_,
                   status.total_count_change, dds_reported_, charged_lost_, charged_late_join_);
    }
  }

  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& status) override {
    std::lock_guard<std::mutex> lock(gate_);
    if (status.current_count_change > 0) {
      writers_.emplace(rtps::iHandle2GUID(status.last_publication_handle), WriterState{});
      UpdateLocked();
    }
  }

 private:
  struct WriterState {
    bool has_data = false;
    uint64_t first = 0, last = 0;  // RTPS sequence numbers of received samples
  };

  void AddMatchedLocked(dds::DataReader* reader) {
    std::vector<dds::InstanceHandle_t> handles;
    if (reader->get_matched_publications(handles) != ReturnCode_t::RETCODE_OK) return;
    for (const auto& h : handles) writers_.emplace(rtps::iHandle2GUID(h), WriterState{});
  }

  // Dispose/unregister samples carry sequence numbers too, so they are tracked like data.
  void Track(const dds::SampleInfo& info) {
    const auto& id = info.sample_identity;
    if (id.sequence_number() == rtps::SequenceNumber_t::unknown() ||
        id.writer_guid() == rtps::c_Guid_Unknown) {
      return;
    }
    const uint64_t seq = id.sequence_number().to64long();
    WriterState& w = writers_[id.writer_guid()];
    if (!w.has_data) {
      w.has_data = true;
      w.first = w.last = seq;
      return;
    }
    if (seq > w.last + 1) {
      gaps_ += seq - w.last - 1;
      // Rate-limited: an overloaded recorder must not slow itself further by logging.
      if (++gap_events_ <= 5 || gap_events_ % 1000 == 0) {
        spdlog::warn("{}: {} sample(s) of one writer missing from the recording (sequence {} after {}; "
                     "{} missing so far)", topic_, seq - w.last - 1, seq, w.last, gaps_);
      }
    }
    if (seq > w.last) w.last = seq;
  }

  // lost = holes + DDS-reported losses that no writer's pre-recording samples can explain.
  // While a matched writer has not delivered anything, how many of its samples preceded the
  // match is unknown, so DDS-reported losses stay unattributed (late_join) until it does.
  void UpdateLocked() {
    uint64_t before_first = 0;
    bool all_known = !writers_.empty();
    for (const auto& [guid, w] : writers_) {
      if (!w.has_data) {
        all_known = false;
        continue;
      }
      before_first += w.first - 1;
    }
    uint64_t lost = gaps_;
    if (all_known && dds_reported_ > before_first + gaps_) lost += dds_reported_ - before_first - gaps_;
    const uint64_t late_join = dds_reported_ > lost ? dds_reported_ - lost : 0;
    if (recorder_ != nullptr) {
      auto& c = recorder_->counters_;
      c.lost.fetch_add(lost - charged_lost_);  // unsigned wrap-around subtracts
      c.late_join.fetch_add(late_join - charged_late_join_);
    }
    charged_lost_ = lost;
    charged_late_join_ = late_join;
  }

  std::mutex gate_;
  Recorder* recorder_;
  const uint16_t index_;
  const std::string topic_;
  pivot::mesh::RawSample sample_;
  std::map<rtps::GUID_t, WriterState> writers_;
  uint64_t gaps_ = 0;
  uint64_t gap_events_ = 0, report_events_ = 0;
  uint64_t dds_reported_ = 0;
  uint64_t charged_lost_ = 0, charged_late_join_ = 0;
};

bool RecorderOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (output.empty()) return fail("output file is empty");
  if (split_duration_s < 0 || max_duration_s < 0) return fail("durations must be >= 0");
  if (queue_capacity == 0) return fail("queue_capacity must be > 0");
  if (chunk_size < 1024) return fail("chunk_size must be at least 1024 bytes");
  return true;
}

Recorder::Recorder(pivot::mesh::Node& node, pivot::mesh::TopicWatcher& watcher,
                   RecorderOptions options)
    : node_(node), watcher_(watcher), options_(std::move(options)),
      start_(std::chrono::steady_clock::now()) {
  std::string why;
  if (!options_.IsValid(&why)) throw pivot::mesh::MeshError("recorder: " + why);
  topics_.reserve(kMaxTopics);
  OpenFile();
  thread_ = std::thread([this] { WriterLoop(); });
}

Recorder::~Recorder() { Stop(); }

bool Recorder::Matches(const std::string& topic) const {
  return !MatchesAny(options_.exclude, topic, false) && MatchesAny(options_.topics, topic, true);
}

void Recorder::Poll() {
  for (const auto& info : watcher_.Topics()) {
    if (info.writers == 0 || subscribed_.count(info.name) != 0 || !Matches(info.name)) continue;
    const auto* type = ProjectTypes().Find(info.type_name);
    if (type == nullptr) {
      if (warned_.insert(info.name).second) {
        spdlog::warn("not recording '{}': type '{}' is not a project IDL type", info.name,
                     info.type_name);
      }
      continue;
    }
    uint16_t index = 0;
    {
      std::lock_guard<std::mutex> lock(topics_mutex_);
      if (topics_.size() >= kMaxTopics) {
        if (warned_.insert(info.name).second) spdlog::warn("too many topics; not recording '{}'", info.name);
        continue;
      }
      TopicState state;
      state.name = info.name;
      state.type_name = info.type_name;
      state.schema_text = pivot::idl_codec::OmgIdlSchema(*type);
      topics_.push_back(std::move(state));
      index = static_cast<uint16_t>(topics_.size() - 1);
    }
    subscribed_.insert(info.name);
    // Samples that arrive before the listener below takes over go through the mesh
    // callback; they are recorded the same way, only without sequence tracking.
    auto& reader = node_.CreateRawReader(
        info.name, RawTypeFor(*type), pivot::mesh::profile::kRecord,
        [this, index](const pivot::mesh::RawSample& sample, const pivot::mesh::SampleMeta& meta) {
          Enqueue(index, meta.source_timestamp_ns, sample.bytes);
        });
    auto* listener = new TopicListener(this, index, info.name);
    reader.dds()->set_listener(listener, dds::StatusMask::all());
    listener->SeedMatched(reader.dds());
    listeners_.emplace_back(&reader, listener);
    spdlog::info("recording {} [{}]", info.name, info.type_name);
  }
}

void Recorder::Enqueue(uint16_t topic_index, int64_t source_timestamp_ns,
                       const std::vector<uint8_t>& bytes) {
  const auto log_time = static_cast<uint64_t>(pivot::mesh::WallClockNs());
  {
    std::lock_guard<pivot::mesh::PriorityInheritanceMutex> lock(queue_mutex_);
    if (stopping_) return;  // after the end of the recording window
    ++counters_.received;
    if (queue_.size() >= options_.queue_capacity) {
      ++counters_.dropped;
      return;
    }
    queue_.push_back(Pending{topic_index, log_time, static_cast<uint64_t>(source_timestamp_ns), bytes});
  }
}

void Recorder::OpenFile() {
  pivot::mcap::WriterOptions mcap_options;
  mcap_options.profile = "";
  mcap_options.library = "pivot mesh recorder";
  mcap_options.chunk_size = options_.chunk_size;
  const std::string path = PartName(options_.output, Files().size());
  writer_ = std::make_unique<pivot::mcap::Writer>(path, mcap_options);
  {
    std::lock_guard<std::mutex> lock(topics_mutex_);
    files_.push_back(path);
  }
  channel_in_file_.clear();
  file_start_ = std::chrono::steady_clock::now();
  pivot::mcap::Metadata metadata;
  metadata.name = "pivot";
  metadata.metadata = {{"version", "0.1.0"},
                       {"domain", std::to_string(options_.domain)},
                       {"robot", node_.options().robot},
                       {"part", std::to_string(Files().size())},
                       {"start_time_ns", std::to_string(pivot::mesh::WallClockNs())}};
  writer_->WriteMetadata(metadata);
}

void Recorder::WriteOne(Pending& p) {
  auto it = channel_in_file_.find(p.topic_index);
  if (it == channel_in_file_.end()) {
    const TopicState& topic = topics_[p.topic_index];
    const uint16_t schema = writer_->AddSchema(topic.type_name, "omgidl", topic.schema_text);
    const uint16_t channel = writer_->AddChannel(schema, topic.name, "cdr");
    it = channel_in_file_.emplace(p.topic_index, channel).first;
  }
  writer_->Write(it->second, p.log_time, p.publish_time, p.bytes.data(), p.bytes.size());
  ++counters_.written;
  const bool too_big = options_.split_bytes > 0 && writer_->bytes_written() >= options_.split_bytes;
  const bool too_long =
      options_.split_duration_s > 0 &&
      std::chrono::steady_clock::now() - file_start_ >=
          std::chrono::duration<double>(options_.split_duration_s);
  if (too_big || too_long) {
    writer_->Close();
    OpenFile();
  }
}

void Recorder::WriterLoop() {
  std::deque<Pending> batch;
  for (;;) {
    bool stop = false;
    {
      std::lock_guard<pivot::mesh::PriorityInheritanceMutex> lock(queue_mutex_);
      stop = stopping_;
      batch.swap(queue_);
    }
    for (auto& p : batch) WriteOne(p);
    // stopping_ is set after the last sample is queued: a batch taken with it set is the last.
    if (stop) break;
    if (batch.empty()) std::this_thread::sleep_for(kWriterPoll);
    batch.clear();
  }
  writer_->Close();
}

void Recorder::Stop() {
  if (stopped_) return;
  stopped_ = true;
  {
    std::lock_guard<pivot::mesh::PriorityInheritanceMutex> lock(queue_mutex_);
    stopping_ = true;
  }
  for (auto& [reader, listener] : listeners_) {
    reader->dds()->set_listener(nullptr);
    listener->Detach();
  }
  if (thread_.joinable()) thread_.join();
}

std::vector<std::string> Recorder::RecordedTopics() const {
  std::lock_guard<std::mutex> lock(topics_mutex_);
  std::vector<std::string> out;
  for (const auto& t : topics_) out.push_back(t.name);
  return out;
}

int Recorder::MatchedWriters(const std::string& topic) const {
  std::lock_guard<std::mutex> lock(topics_mutex_);
  // listeners_[i] is the reader of topics_[i] (Poll adds both together).
  for (std::size_t i = 0; i < topics_.size() && i < listeners_.size(); ++i)
    if (topics_[i].name == topic) return listeners_[i].first->MatchedWriters();
  return 0;
}

std::vector<std::string> Recorder::Files() const {
  std::lock_guard<std::mutex> lock(topics_mutex_);
  return files_;
}

bool Recorder::Expired() const {
  return options_.max_duration_s > 0 &&
         std::chrono::steady_clock::now() - start_ >=
             std::chrono::duration<double>(options_.max_duration_s);
}

}  // namespace pivot::bag
