#include "pivot/bag/replayer.h"

#include <spdlog/spdlog.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <map>
#include <thread>

#include "pivot/bag/raw_types.h"
#include "pivot/mcap/reader.h"
#include "pivot/mesh/latched_topics.h"
#include "pivot/mesh/profiles.h"
#include "pivot/mesh/thread_priority.h"

namespace pivot::bag {
namespace {

namespace dds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;  // CLOCK_MONOTONIC (what clock_nanosleep below uses)
using eprosima::fastrtps::types::ReturnCode_t;

// One message ready to go: everything the send path needs is prepared by the loader (bytes
// copied, key hash computed), so the publishing thread only waits, stamps and writes.
struct Item {
  pivot::mesh::RawWriter* writer = nullptr;
  dds::InstanceHandle_t handle;  // key hash for keyed topics (else nil: Fast DDS needs none)
  int64_t offset_ns = 0;         // due time from the start of this pass, rate applied
  uint64_t log_time = 0;
  bool pass_start = false;       // first message of a pass (the schedule restarts here)
  pivot::mesh::RawSample sample;  // its buffer is reused from pass to pass: no allocation
};

// Single producer (loader, the calling thread) / single consumer (publisher thread) ring.
// Lock-free so the real-time publisher never waits on a mutex a preempted loader holds.
class Ring {
 public:
  explicit Ring(size_t capacity) : slots_(capacity) {}
  Item* BeginPush() {
    const size_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) == slots_.size()) return nullptr;
    return &slots_[h % slots_.size()];
  }
  void EndPush() { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }
  Item* Front() {
    const size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[t % slots_.size()];
  }
  void Pop() { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }
  std::atomic<bool> loaded{false};  // the loader pushed its last item
  std::atomic<bool> primed{false};  // the ring was full once: the schedule may start
  std::atomic<bool> abort{false};   // the loader failed: stop without sending the rest

 private:
  std::vector<Item> slots_;
  std::atomic<size_t> head_{0}, tail_{0};
};

// Microsecond histogram: percentiles without storing (or allocating for) every sample.
class Histogram {
 public:
  void Add(double us) {
    const double clamped = std::max(0.0, us);
    const size_t bin = std::min(bins_.size() - 1, static_cast<size_t>(clamped));
    ++bins_[bin];
    ++count_;
    max_ = std::max(max_, clamped);
  }
  double Percentile(double p) const {
    if (count_ == 0) return 0.0;
    if (p >= 100.0) return max_;
    const auto rank = static_cast<uint64_t>(std::ceil(p / 100.0 * static_cast<double>(count_)));
    uint64_t seen = 0;
    for (size_t i = 0; i < bins_.size(); ++i) {
      seen += bins_[i];
      if (seen >= std::max<uint64_t>(rank, 1)) return std::min(static_cast<double>(i), max_);
    }
    return max_;
  }

 private:
  std::array<uint64_t, 100000> bins_{};  // 0 .. 100 ms in 1 us bins, the last one open
  uint64_t count_ = 0;
  double max_ = 0.0;
};

// Sleeps until `t` on CLOCK_MONOTONIC with an absolute deadline (no drift from computing a
// relative interval late), in slices so a stop request or an abort is seen within 50 ms.
void SleepUntil(Clock::time_point t, const pivot::mesh::StopToken& stop, const std::atomic<bool>& abort) {
  for (;;) {
    const auto now = Clock::now();
    if (now >= t || stop.stop_requested() || abort.load(std::memory_order_relaxed)) return;
    const auto target = std::min(t, now + std::chrono::milliseconds(50));
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(target.time_since_epoch()).count();
    timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
}

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

struct PublisherResult {
  uint64_t published = 0;
  uint64_t passes = 0;
  uint64_t write_errors = 0;
  uint64_t stalled = 0;
  uint64_t behind_write = 0;
  uint64_t short_spin = 0;
  double stall_max_us = 0;
  Histogram lateness;
  Histogram write_time;
};

// The publishing thread: waits for each item's due time, stamps it and writes it.
void Publish(Ring& ring, bool realtime, const pivot::mesh::StopToken& stop,
             std::atomic<uint64_t>* position, PublisherResult* out) {
  // Wake-up latency decides the timing. On this project's 2-core VM a SCHED_FIFO thread
  // woken from clock_nanosleep is usually on time but now and then 1-5 ms late, so the
  // thread sleeps until `spin` before each message and spins on the clock from there: 2 ms
  // measured max 25 us late over 2000 wake-ups under full load on both cores (300 us: 5 ms).
  // The window widens by itself if wake-ups turn out later than half of it.
  auto spin = std::chrono::microseconds(2000);
  constexpr auto kMaxSpin = std::chrono::microseconds(4000);
  // Successive clock reads of the spin loop are < 1 us apart while the thread runs.
  constexpr auto kStallGap = std::chrono::microseconds(200);
  // A stalled message is counted when the stall made it this late (a margin under 1 ms).
  constexpr double kStallLateUs = 900.0;
  // RT throttling: Linux runs SCHED_FIFO threads at most sched_rt_runtime_us of every
  // sched_rt_period_us (by default 0.95 s of 1 s) and keeps them off the CPU for the rest. A
  // replay of the live mesh (~800 msg/s in lockstep periods of 3-5 ms) spinning 2 ms before
  // each message ran nearly all the time and in 3 of 4 runs was held 8-48 ms at once. So the
  // thread keeps its running share under kMaxDuty: measured over kDutyWindow, when the last
  // or the current window is over it, the thread sleeps until kShortSpin before a message
  // instead of `spin` (a wake-up later than that shows as a stall).
  constexpr double kMaxDuty = 0.8;
  constexpr auto kDutyWindow = std::chrono::milliseconds(100);
  constexpr auto kShortSpin = std::chrono::microseconds(300);
  const pivot::mesh::ScopedRealtimePriority priority(pivot::mesh::kReplayPublishPriority, realtime);
  const bool fifo = priority.active();
  if (!priority.error().empty())
    spdlog::warn("no real-time priority for replay ({}); timing may jitter", priority.error());
  // The schedule starts only once the loader is ahead (ring full, or the whole selection
  // loaded): a loader preempted while the first messages fall due made them late.
  while (!ring.primed.load(std::memory_order_acquire) && !ring.loaded.load(std::memory_order_acquire) &&
         !stop.stop_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  Clock::time_point t0 = Clock::now();
  Clock::time_point stall_end{};  // end of the last stall seen
  Clock::time_point write_end{};  // end of the last write call
  // The thread's last clock read outside an intended sleep: any gap after it longer than
  // kStallGap is a stall, wherever in the loop the thread was held (after a write, before the
  // spin, between the spin and the write), not only between two reads of the spin.
  Clock::time_point last_seen = t0;
  Clock::time_point window_start = t0;
  Clock::duration asleep{0};  // slept in the current duty window
  double last_duty = 0.0;     // running share of the previous window
  auto duty_now = [&](Clock::time_point now) {
    const auto elapsed = now - window_start;
    const double run = std::chrono::duration<double>(elapsed - asleep).count();
    return elapsed > kDutyWindow / 5 ? run / std::chrono::duration<double>(elapsed).count() : 0.0;
  };
  for (;;) {
    if (stop.stop_requested() || ring.abort.load(std::memory_order_acquire)) break;
    Item* item = ring.Front();
    if (item == nullptr) {
      if (ring.loaded.load(std::memory_order_acquire) && ring.Front() == nullptr) break;
      const auto before = Clock::now();
      std::this_thread::sleep_for(std::chrono::microseconds(200));  // loader behind
      last_seen = Clock::now();
      asleep += last_seen - before;
      continue;
    }
    if (item->pass_start) {
      t0 = last_seen = Clock::now();
      ++out->passes;
    }
    const auto due = t0 + std::chrono::nanoseconds(item->offset_ns);
    const auto picked = Clock::now();  // this message taken up
    if (picked - window_start >= kDutyWindow) {
      last_duty = duty_now(picked);
      window_start = picked;
      asleep = Clock::duration::zero();
    }
    const bool throttle = std::max(last_duty, duty_now(picked)) > kMaxDuty;
    const auto window = throttle ? std::chrono::microseconds(kShortSpin) : spin;
    if (throttle) ++out->short_spin;
    const auto wake = due - window;
    // A stall: the runnable SCHED_FIFO thread was not run (the kernel or the hypervisor kept
    // the CPU). Nothing in this process can prevent it; messages due during one are counted.
    auto note_stall = [&](Clock::time_point from, Clock::time_point to) {
      if (!fifo || to - from <= kStallGap) return;
      stall_end = to;
      out->stall_max_us = std::max(out->stall_max_us, std::chrono::duration<double, std::micro>(to - from).count());
    };
    if (picked < wake) {
      SleepUntil(wake, stop, ring.abort);
      const auto woke = Clock::now();
      asleep += woke - picked;
      const auto overshoot = std::chrono::duration_cast<std::chrono::microseconds>(woke - wake);
      if (!throttle && overshoot > spin / 2 && spin < kMaxSpin) spin = std::min(kMaxSpin, 2 * overshoot);
      note_stall(wake, woke);
      last_seen = woke;
    }
    if (stop.stop_requested() || ring.abort.load(std::memory_order_relaxed)) break;
    Clock::time_point ready = last_seen;
    for (;;) {
      const auto now = Clock::now();
      note_stall(ready, now);
      ready = now;
      if (now >= due) break;
      if (fifo) {
        CpuRelax();
      } else {
        std::this_thread::yield();
      }
    }
    // The publish time is stamped here, right before the write, and handed to Fast DDS:
    // what the write call then spends (locks a DDS thread may hold, transport hand-off) is
    // not the replay's schedule error; it is measured apart as write_time.
    const auto wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
    const auto start = Clock::now();
    note_stall(ready, start);
    // Held by a stall between falling due and now (the last stall ended after `due`; stalls
    // are seen up to `start`).
    const bool stalled = fifo && stall_end > due;
    // Due while the previous write call was still inside Fast DDS: late by DDS, not by the
    // schedule; counted apart. Either one call blocked (on a lock one of Fast DDS's own threads
    // held, typically preempted on a loaded machine), or several ordinary ones in a row (a mesh
    // recording has up to 9 messages within 0.5 ms: a recorder that was not run, then read
    // what had queued; written back to back at a few hundred microseconds each, the last of
    // them falls more than 1 ms behind), or the backlog a stall left.
    const bool behind_write = due < write_end;
    const eprosima::fastrtps::Time_t stamp(static_cast<int32_t>(wall_ns / 1000000000),
                                           static_cast<uint32_t>(wall_ns % 1000000000));
    if (item->writer->dds()->write_w_timestamp(&item->sample, item->handle, stamp) !=
        ReturnCode_t::RETCODE_OK) {
      ++out->write_errors;
    }
    const auto end = last_seen = Clock::now();
    write_end = end;
    const double lateness_us = std::chrono::duration<double, std::micro>(start - due).count();
    out->lateness.Add(lateness_us);
    if (lateness_us >= kStallLateUs) {
      if (stalled) {
        ++out->stalled;
      } else if (behind_write) {
        ++out->behind_write;
      }
    }
    out->write_time.Add(std::chrono::duration<double, std::micro>(end - start).count());
    ++out->published;
    position->store(item->log_time, std::memory_order_relaxed);
    ring.Pop();
  }
}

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

std::string WriterProfileForTopic(const std::string& topic, bool keyed) {
  namespace profile = pivot::mesh::profile;
  if (topic == "pivot/mesh/heartbeat") return profile::kHeartbeat;
  if (pivot::mesh::IsLatchedTopic(topic)) return profile::kLatched;
  // A keyed type needs room for its instances: pivot.event has 1024, pivot.stream Fast DDS's
  // default of 10, past which a writer silently replaces or refuses samples of new keys.
  return keyed ? profile::kEvent : profile::kStream;
}

ReplaySummary Replay(pivot::mesh::Node& node, const ReplayOptions& options,
                     const pivot::mesh::StopToken& stop,
                     const std::function<void(double, double)>& progress) {
  std::string why;
  if (!options.IsValid(&why)) throw pivot::mesh::MeshError("replay: " + why);
  pivot::mcap::Reader reader(options.input);
  ReplaySummary summary;

  // One raw writer per selected channel whose schema is a project type.
  struct Output {
    pivot::mesh::RawWriter* writer;
    pivot::mesh::RawTypeInfo type;
  };
  std::map<uint16_t, Output> writers;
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
    auto info = RawTypeFor(*type);
    auto& writer = node.CreateRawWriter(channel.topic, info, WriterProfileForTopic(channel.topic, info.keyed));
    writers.emplace(id, Output{&writer, std::move(info)});
    summary.topics.push_back(channel.topic);
  }
  if (writers.empty()) {
    throw pivot::mesh::MeshError(options.input + ": no replayable topic (of a project type) selected");
  }

  if (options.min_readers > 0) {
    const auto deadline = Clock::now() + options.discovery_timeout;
    for (const auto& [id, out] : writers) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (!out.writer->WaitForReaders(options.min_readers, std::max(left, std::chrono::milliseconds(0)))) {
        summary.unmatched_topics.push_back(reader.channels().at(id).topic);
      }
    }
    for (const auto& t : summary.unmatched_topics) {
      spdlog::warn("starting although no reader of '{}' matched", t);
    }
  }

  const auto& stats = reader.statistics();
  const uint64_t begin = stats.message_start_time + static_cast<uint64_t>(options.start_s * 1e9);
  const double total_s =
      stats.message_end_time > begin ? static_cast<double>(stats.message_end_time - begin) / 1e9 : 0.0;
  pivot::mcap::ReadFilter filter;
  filter.start_time = begin;

  // This thread reads ahead (decoding chunks, copying payloads, hashing keys) into the ring;
  // the publishing thread only sends. The ring holds seconds of a typical recording.
  Ring ring(4096);
  auto result = std::make_unique<PublisherResult>();
  std::atomic<uint64_t> position{begin};
  std::atomic<bool> publisher_done{false};
  std::thread publisher([&] {
    Publish(ring, options.realtime_priority, stop, &position, result.get());
    publisher_done.store(true);
  });
  auto last_progress = Clock::now();
  auto report = [&] {
    if (progress && Clock::now() - last_progress > std::chrono::seconds(1)) {
      last_progress = Clock::now();
      const uint64_t p = position.load(std::memory_order_relaxed);
      progress(static_cast<double>(p > begin ? p - begin : 0) / 1e9, total_s);
    }
  };
  try {
    do {
      auto cursor = reader.Messages(filter);
      pivot::mcap::MessageView m;
      bool pass_start = true;
      while (!stop.stop_requested() && !publisher_done.load() && cursor.Next(&m)) {
        const auto it = writers.find(m.channel->id);
        if (it == writers.end()) continue;
        Item* item = nullptr;
        while ((item = ring.BeginPush()) == nullptr && !stop.stop_requested() && !publisher_done.load()) {
          ring.primed.store(true, std::memory_order_release);
          report();
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        if (item == nullptr) break;
        item->writer = it->second.writer;
        item->log_time = m.log_time;
        item->offset_ns = static_cast<int64_t>(static_cast<double>(m.log_time - begin) / options.rate);
        item->pass_start = pass_start;
        item->sample.bytes.assign(m.data, m.data + m.size);
        item->handle = dds::InstanceHandle_t();
        if (it->second.type.keyed && it->second.type.key_hash) {
          uint8_t* hash = item->handle.value;
          if (!it->second.type.key_hash(m.data, m.size, hash)) item->handle = dds::InstanceHandle_t();
        }
        ring.EndPush();
        pass_start = false;
      }
      // A pass that selected nothing would loop forever without publishing.
      if (pass_start) break;
    } while (options.loop && !stop.stop_requested() && !publisher_done.load());
  } catch (...) {
    ring.abort.store(true, std::memory_order_release);
    ring.loaded.store(true, std::memory_order_release);
    publisher.join();
      throw;
  }
  ring.loaded.store(true, std::memory_order_release);
  while (!publisher_done.load()) {
    report();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  publisher.join();

  for (const auto& [id, out] : writers) out.writer->WaitForAcknowledgments(std::chrono::seconds(5));
  if (result->write_errors > 0) {
    spdlog::warn("{} of {} writes failed", result->write_errors, result->published);
  }
  summary.published = result->published;
  summary.loops = std::max<uint64_t>(result->passes, 1);
  summary.lateness_p50_us = result->lateness.Percentile(50);
  summary.lateness_p99_us = result->lateness.Percentile(99);
  summary.lateness_max_us = result->lateness.Percentile(100);
  summary.write_p99_us = result->write_time.Percentile(99);
  summary.write_max_us = result->write_time.Percentile(100);
  summary.write_errors = result->write_errors;
  summary.stalled = result->stalled;
  summary.stall_max_us = result->stall_max_us;
  summary.behind_write = result->behind_write;
  summary.short_spin = result->short_spin;
  spdlog::info(
      "replay timing: lateness p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us; write call p99 {:.0f} us, "
      "max {:.0f} us; {} message(s) late by machine stalls (thread not run for up to {:.0f} us), "
      "{} behind earlier write calls; {} waited with a short spin (running share over 80 %)",
      summary.lateness_p50_us, summary.lateness_p99_us, summary.lateness_max_us, summary.write_p99_us,
      summary.write_max_us, summary.stalled, summary.stall_max_us, summary.behind_write, summary.short_spin);
  return summary;
}

}  // namespace pivot::bag
