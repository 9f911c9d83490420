// pivot record / pivot replay: DDS traffic to and from MCAP (DESIGN §8).
#include <spdlog/spdlog.h>

#include <cstdio>

#include "commands.h"
#include "pivot/bag/recorder.h"
#include "pivot/bag/replayer.h"
#include "pivot/mesh/domain.h"
#include "pivot/mesh/thread_priority.h"
#include "pivot/mesh/topic_watcher.h"

namespace pivot::cli {
namespace {

// The recorder runs as a service so `pivot status` shows its counters while it records.
class RecordService : public pivot::mesh::Service {
 public:
  RecordService(pivot::bag::RecorderOptions options, bool realtime)
      : options_(std::move(options)), realtime_(realtime) {}

  // Recording happens on a Node of its own: the service's Node already uses the heartbeat
  // type typed, and a participant knows a type under one name once.
  void OnConfigure(pivot::mesh::ServiceContext& context) override {
    options_.domain = context.node.options().domain;
    auto node_options = context.node.options();
    node_options.name += "-raw";
    node_options.on_discovery = [this](const pivot::mesh::DiscoveredEndpoint& e) { watcher_.OnDiscovery(e); };
    {
      // The log time is stamped in the DDS receive thread. At normal priority, on a busy
      // 2-core machine, that thread often waited milliseconds for a CPU (replayed mesh runs:
      // p99 0.35-1.0 ms behind the schedule; SCHED_FIFO: p99 0.06-0.26 ms in most runs). Only the
      // record node's threads get the priority: the file writer thread starts later, at
      // normal priority, and may be slow without delaying a stamp.
      const pivot::mesh::ScopedRealtimePriority priority(pivot::mesh::kRecordReceivePriority, realtime_);
      if (!priority.error().empty())
        spdlog::warn("DDS receive threads at normal priority ({}): log times may lag arrivals", priority.error());
      record_node_ = std::make_unique<pivot::mesh::Node>(node_options);
    }
    recorder_ = std::make_unique<pivot::bag::Recorder>(*record_node_, watcher_, options_);
  }

  void OnShutdown(pivot::mesh::ServiceContext&) override {
    recorder_.reset();
    record_node_.reset();
  }

  int Run(pivot::mesh::ServiceContext& context) override {
    auto& received = context.counters.Get("received");
    auto& written = context.counters.Get("written");
    auto& dropped = context.counters.Get("dropped");
    auto& lost = context.counters.Get("lost");
    auto& late_join = context.counters.Get("late_join");
    auto last_report = std::chrono::steady_clock::now();
    while (!context.stop.WaitFor(std::chrono::milliseconds(100)) && !recorder_->Expired()) {
      recorder_->Poll();
      const auto& c = recorder_->counters();
      received = c.received.load();
      written = c.written.load();
      dropped = c.dropped.load();
      lost = c.lost.load();
      late_join = c.late_join.load();
      if (std::chrono::steady_clock::now() - last_report > std::chrono::seconds(5)) {
        last_report = std::chrono::steady_clock::now();
        spdlog::info("{} topics, {} messages written", recorder_->RecordedTopics().size(),
                     c.written.load());
      }
    }
    recorder_->Stop();
    const auto& c = recorder_->counters();
    std::string files;
    for (const auto& f : recorder_->Files()) files += " " + f;
    // late join: samples a writer published before this recorder's reader matched it (Fast DDS
    // reports them as lost to a volatile late joiner; they were never ours to record).
    std::printf("recorded %zu topics: received %lu, written %lu, dropped %lu, lost %lu, late join %lu ->%s\n",
                recorder_->RecordedTopics().size(), c.received.load(), c.written.load(),
                c.dropped.load(), c.lost.load(), c.late_join.load(), files.c_str());
    std::fflush(stdout);
    return (c.dropped.load() == 0 && c.lost.load() == 0) ? 0 : 3;
  }

 private:
  pivot::bag::RecorderOptions options_;
  bool realtime_ = true;
  pivot::mesh::TopicWatcher watcher_;
  std::unique_ptr<pivot::mesh::Node> record_node_;
  std::unique_ptr<pivot::bag::Recorder> recorder_;
};

}  // namespace

void AddRecordCommand(CLI::App& app, CliContext& context) {
  auto* cmd = app.add_subcommand("record", "record topics of the domain to an MCAP file");
  auto options = std::make_shared<pivot::bag::RecorderOptions>();
  options->output = "pivot.mcap";
  auto split_mb = std::make_shared<double>(0.0);
  cmd->add_option("-o,--output", options->output, "output file (default pivot.mcap)");
  cmd->add_option("--topics", options->topics, "glob patterns of topics to record (default all)");
  cmd->add_option("--exclude", options->exclude, "glob patterns of topics to leave out");
  cmd->add_option("--split-size", *split_mb, "start a new file every this many MB (0 = never)");
  cmd->add_option("--split-duration", options->split_duration_s, "start a new file every this many seconds");
  cmd->add_option("--max-duration", options->max_duration_s, "stop after this many seconds");
  cmd->add_option("--chunk-size", options->chunk_size,
                  "MCAP chunk size in bytes (default 1 MiB); a killed recorder loses at most one chunk");
  auto normal_priority = std::make_shared<bool>(false);
  cmd->add_flag("--normal-priority", *normal_priority,
                "keep the DDS receive threads (which stamp log times) off SCHED_FIFO");
  cmd->callback([&context, options, split_mb, normal_priority] {
    context.run = [&context, options, split_mb, normal_priority]() -> int {
      options->split_bytes = static_cast<uint64_t>(*split_mb * 1e6);
      RecordService service(*options, !*normal_priority);
      return pivot::mesh::RunService(service, context.common, "recorder");
    };
  });
}

void AddReplayCommand(CLI::App& app, CliContext& context) {
  auto* cmd = app.add_subcommand("replay", "republish an MCAP recording with its original timing");
  auto options = std::make_shared<pivot::bag::ReplayOptions>();
  auto wait_s = std::make_shared<double>(10.0);
  cmd->add_option("file", options->input, "MCAP file")->required();
  cmd->add_option("--rate", options->rate, "speed factor (default 1)");
  cmd->add_option("--topics", options->topics, "glob patterns of topics to replay (default all)");
  cmd->add_option("--start", options->start_s, "skip this many seconds of the beginning");
  cmd->add_flag("--loop", options->loop, "start again at the end until Ctrl-C");
  cmd->add_option("--min-readers", options->min_readers,
                  "wait for this many readers per topic before starting (default 1, 0 = no wait)");
  cmd->add_option("--wait", *wait_s, "seconds to wait for those readers (default 10)");
  cmd->callback([&context, options, wait_s] {
    context.run = [&context, options, wait_s]() -> int {
      options->discovery_timeout = std::chrono::milliseconds(static_cast<int>(*wait_s * 1000));
      auto node = context.MakeNode("pivot-replay");
      const auto summary = pivot::bag::Replay(*node, *options, context.stop(), [](double t, double total) {
        std::fprintf(stderr, "\rreplay %.1f / %.1f s", t, total);
      });
      std::fprintf(stderr, "\n");
      std::printf("replayed %lu messages on %zu topics (%lu loop%s); lateness p50 %.0f us, p99 %.0f us, max %.0f us\n",
                  summary.published, summary.topics.size(), summary.loops, summary.loops == 1 ? "" : "s",
                  summary.lateness_p50_us, summary.lateness_p99_us, summary.lateness_max_us);
      return 0;
    };
  });
}

}  // namespace pivot::cli
