#include "pivot/bag/recorder.h"

#include <spdlog/spdlog.h>

#include "pivot/bag/raw_types.h"
#include "pivot/mesh/profiles.h"

namespace pivot::bag {
namespace {

// Topic slots are reserved up front so DDS callbacks can index them while new topics are
// being added by Poll() without the vector ever reallocating under them.
constexpr size_t kMaxTopics = 1024;

std::string PartName(const std::string& output, size_t part) {
  if (part == 0) return output;
  const auto dot = output.rfind(".mcap");
  const std::string stem = dot == std::string::npos ? output : output.substr(0, dot);
  char suffix[32];
  std::snprintf(suffix, sizeof(suffix), "_%04zu.mcap", part + 1);
  return stem + suffix;
}

}  // namespace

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
    // The recording of a topic starts with its first received sample: gaps DDS reports
    // before that are samples written before the reader matched, not losses.
    auto started = std::make_shared<std::atomic<bool>>(false);
    pivot::mesh::ReaderEvents events;
    events.on_sample_lost = [this, started](int n) {
      if (started->load()) counters_.lost += static_cast<uint64_t>(n);
    };
    node_.CreateRawReader(
        info.name, RawTypeFor(*type), pivot::mesh::profile::kRecord,
        [this, index, started](const pivot::mesh::RawSample& sample, const pivot::mesh::SampleMeta& meta) {
          started->store(true);
          const auto log_time = static_cast<uint64_t>(pivot::mesh::WallClockNs());
          {
            std::lock_guard<std::mutex> lock(queue_mutex_);
            if (stopping_) return;  // after the end of the recording window
            ++counters_.received;
            if (queue_.size() >= options_.queue_capacity) {
              ++counters_.dropped;
              return;
            }
            queue_.push_back(Pending{index, log_time,
                                     static_cast<uint64_t>(meta.source_timestamp_ns), sample.bytes});
          }
          queue_cv_.notify_one();
        },
        events);
    spdlog::info("recording {} [{}]", info.name, info.type_name);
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
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_cv_.wait(lock, [this] { return !queue_.empty() || stopping_; });
      if (queue_.empty() && stopping_) break;
      batch.swap(queue_);
    }
    for (auto& p : batch) WriteOne(p);
    batch.clear();
  }
  writer_->Close();
}

void Recorder::Stop() {
  if (stopped_) return;
  stopped_ = true;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    stopping_ = true;
  }
  queue_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::vector<std::string> Recorder::RecordedTopics() const {
  std::lock_guard<std::mutex> lock(topics_mutex_);
  std::vector<std::string> out;
  for (const auto& t : topics_) out.push_back(t.name);
  return out;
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
