#include "pivot/bag/replayer.h"

#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>

#include <map>
#include <thread>

#include "pivot/bag/raw_types.h"
#include "pivot/mcap/reader.h"
#include "pivot/mesh/loop_stats.h"
#include "pivot/mesh/profiles.h"

namespace pivot::bag {
namespace {

using Clock = std::chrono::steady_clock;


}  // namespace

bool ReplayOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (input.empty()) return fail("no input file");
  if (!(rate > 0.0) || !std::isfinite(rate)) return fail("rate must be a positive number");
  if (!(start_s >= 0.0)) return fail("start offset must be >= 0");
  if (min_readers < 0) return fail("min_readers must be >= 0");
  return true;
}

std::string WriterProfileForTopic(const std::string& topic) {
  namespace profile = pivot::mesh::profile;
  if (topic == "pivot/mesh/heartbeat") return profile::kHeartbeat;
  if (topic == "pivot/api/goal_state" || topic == "pivot/safety/estop") return profile::kLatched;
  if (topic == "pivot/api/goal" || topic == "pivot/api/cancel") return profile::kEvent;
  return profile::kStream;
}

ReplaySummary Replay(pivot::mesh::Node& node, const ReplayOptions& options,
                     const pivot::mesh::StopToken& stop,
                     const std::function<void(double, double)>& progress) {
  std::string why;
  if (!options.IsValid(&why)) throw pivot::mesh::MeshError("replay: " + why);
  pivot::mcap::Reader reader(options.input);
  ReplaySummary summary;

  // One raw writer per selected channel whose schema is a project type.
  std::map<uint16_t, pivot::mesh::RawWriter*> writers;
  for (const auto& [id, channel] : reader.channels()) {
    if (!MatchesAny(options.topics, channel.topic, true)) continue;
    const auto schema_it = reader.schemas().find(channel.schema_id);
    if (schema_it == reader.schemas().end() || channel.message_encoding != "cdr") {
      spdlog::warn("skipping '{}': not a CDR channel with a schema", channel.topic);
      continue;
    }
    const auto* type = ProjectTypes().Find(schema_it->second.name);
    if (type == nullptr) {
      spdlog::warn("skipping '{}': type '{}' is not a project IDL type", channel.topic,
                   schema_it->second.name);
      continue;
    }
    writers[id] = &node.CreateRawWriter(channel.topic, RawTypeFor(*type),
                                        WriterProfileForTopic(channel.topic));
    summary.topics.push_back(channel.topic);
  }
  if (writers.empty()) {
    throw pivot::mesh::MeshError(options.input + ": no replayable topic (of a project type) selected");
  }

  if (options.min_readers > 0) {
    const auto deadline = Clock::now() + options.discovery_timeout;
    for (const auto& [id, w] : writers) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (!w->WaitForReaders(options.min_readers, std::max(left, std::chrono::milliseconds(0)))) {
        summary.unmatched_topics.push_back(reader.channels().at(id).topic);
      }
    }
    for (const auto& t : summary.unmatched_topics) {
      spdlog::warn("starting although no reader of '{}' matched", t);
    }
  }

  // Wake-up latency decides the timing: ~50 us with real-time priority, several hundred on a
  // busy machine without it, so the last stretch before each message is spent yield-spinning.
  auto spin = std::chrono::microseconds(1500);
  if (options.realtime_priority) {
    sched_param param{};
    param.sched_priority = 20;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0) {
      spin = std::chrono::microseconds(300);
    } else {
      spdlog::warn("no real-time priority for replay (needs CAP_SYS_NICE); timing may jitter");
    }
  }

  const auto& stats = reader.statistics();
  const uint64_t first = stats.message_start_time;
  const uint64_t begin = first + static_cast<uint64_t>(options.start_s * 1e9);
  const double total_s = static_cast<double>(stats.message_end_time - begin) / 1e9;
  std::vector<double> lateness_us;
  pivot::mesh::RawSample sample;
  pivot::mcap::ReadFilter filter;
  filter.start_time = begin;
  do {
    const auto t0 = Clock::now();
    auto last_progress = t0;
    auto cursor = reader.Messages(filter);
    pivot::mcap::MessageView m;
    while (!stop.stop_requested() && cursor.Next(&m)) {
      auto it = writers.find(m.channel->id);
      if (it == writers.end()) continue;
      const auto offset = std::chrono::nanoseconds(
          static_cast<int64_t>(static_cast<double>(m.log_time - begin) / options.rate));
      const auto due = t0 + offset;
      std::this_thread::sleep_until(due - spin);
      while (Clock::now() < due) std::this_thread::yield();
      sample.bytes.assign(m.data, m.data + m.size);
      it->second->Write(sample);
      lateness_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - due).count());
      ++summary.published;
      if (progress && Clock::now() - last_progress > std::chrono::seconds(1)) {
        last_progress = Clock::now();
        progress(static_cast<double>(m.log_time - begin) / 1e9, total_s);
      }
    }
    ++summary.loops;
  } while (options.loop && !stop.stop_requested());
  for (const auto& [id, w] : writers) w->WaitForAcknowledgments(std::chrono::seconds(5));
  sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  summary.lateness_p50_us = pivot::mesh::Percentile(lateness_us, 50);
  summary.lateness_p99_us = pivot::mesh::Percentile(lateness_us, 99);
  summary.lateness_max_us = pivot::mesh::Percentile(lateness_us, 100);
  return summary;
}

}  // namespace pivot::bag
