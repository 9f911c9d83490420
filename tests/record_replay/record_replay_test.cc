// Record a live multi-process run, replay it into a fresh domain and re-record it; kill a
// recorder and recover its file; feed the bag tools bad files.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "pivot/idl_codec/idl_codec.h"
#include "pivot/mcap/reader.h"
#include "pivot/mesh/loop_stats.h"
#include "pivot/testing/scene_run.h"
#include "pivot/testing/subprocess.h"

namespace {

using namespace std::chrono_literals;
using pivot::testing::RunCommand;
using pivot::testing::Subprocess;
using pivot::testing::WaitUntil;

// Fast DDS pads a payload it sends to a multiple of 4 bytes with zeros when the sample's
// CDR length is not one (only some heartbeats here): the CDR content is the same, so the
// comparison ignores up to 3 trailing zero bytes.
std::vector<uint8_t> WithoutPadding(std::vector<uint8_t> bytes) {
  if (bytes.size() % 4 != 0) return bytes;
  for (int i = 0; i < 3 && bytes.back() == 0; ++i) bytes.pop_back();
  return bytes;
}

struct Recorded {
  std::vector<uint64_t> log_time, publish_time;
  std::vector<std::vector<uint8_t>> payload;
};

// Messages per topic; heartbeats of the process `skip_pid` (a recorder's own) left out.
std::map<std::string, Recorded> ReadAll(const std::string& path, int skip_pid = 0) {
  const auto& heartbeat = pivot::idl_codec::ProjectTypes().Get("pivot::health::Heartbeat");
  pivot::mcap::Reader reader(path);
  std::map<std::string, Recorded> out;
  auto cursor = reader.Messages();
  pivot::mcap::MessageView m;
  while (cursor.Next(&m)) {
    if (m.channel->topic == "pivot/mesh/heartbeat" && skip_pid != 0 &&
        pivot::idl_codec::Decode(heartbeat, m.data, m.size)["pid"] == skip_pid) {
      continue;
    }
    auto& r = out[m.channel->topic];
    r.log_time.push_back(m.log_time);
    r.publish_time.push_back(m.publish_time);
    r.payload.emplace_back(m.data, m.data + m.size);
  }
  return out;
}

bool Recording(const Subprocess& recorder, const std::vector<std::string>& topics) {
  const std::string out = recorder.Output();
  for (const auto& t : topics) {
    if (out.find("recording " + t) == std::string::npos) return false;
  }
  return true;
}

int ExitCode(Subprocess& p, std::chrono::milliseconds timeout) {
  const auto status = p.Wait(timeout);
  if (!status) return -1000;
  return WIFEXITED(*status) ? WEXITSTATUS(*status) : -WTERMSIG(*status);
}

// The replayer's own count of messages it could not send on time through no fault of its
// schedule: `label` is " message(s) late by machine stalls" or " behind earlier write calls".
uint64_t ReplayCount(const std::string& output, const std::string& label) {
  const auto at = output.find(label);
  if (at == std::string::npos) throw std::runtime_error("replay output lacks '" + label + "':\n" + output);
  const auto from = output.rfind(' ', at - 1) + 1;
  return std::stoull(output.substr(from, at - from));
}

// Per-message offsets [us] from the schedule, less their median (the replay's start): the
// timing error's p50, p99, max and how many are 1 ms or more.
struct TimingError {
  double p50 = 0, p99 = 0, max = 0;
  size_t over_1ms = 0;
};
TimingError CentredTimingError(const std::vector<double>& offset_us) {
  const double median = pivot::mesh::Percentile(offset_us, 50);
  std::vector<double> e;
  for (double o : offset_us) e.push_back(std::abs(o - median));
  TimingError t;
  t.p50 = pivot::mesh::Percentile(e, 50);
  t.p99 = pivot::mesh::Percentile(e, 99);
  t.max = pivot::mesh::Percentile(e, 100);
  t.over_1ms = static_cast<size_t>(std::count_if(e.begin(), e.end(), [](double x) { return x >= 1000.0; }));
  return t;
}

// Stops `recorder` (which re-recorded a replay of `first` into `second`) and checks the
// must-show of a replay: every message of `topics` (all of `first`'s when empty) again, same
// count, same bytes, and (if `check_timing`) each published within 1 ms of its schedule but for
// those the replayer reports as delayed by a machine stall or earlier write calls, which must
// stay rare. The timing figures are printed either way.
void ExpectSameRecording(const std::string& first, const std::string& second, Subprocess& recorder,
                         const std::string& replay_output, std::vector<std::string> topics,
                         bool check_timing) {
  // Messages due while the machine did not run the replayer's real-time thread (runnable,
  // SCHED_FIFO, yet kept off the CPU by the kernel or the hypervisor: on the 2-core CI VM a
  // spinning SCHED_FIFO probe sees such gaps of 1-7 ms a few times a minute under load; the
  // 10-46 ms ones of a 200 Hz mesh replay were RT throttling, which the replayer now avoids).
  // The replayer detects them from its own clock reads; nothing else may be late.
  // And those due while the previous write call was still inside Fast DDS (one blocked call,
  // or a burst of messages due within microseconds written back to back).
  const uint64_t excused = ReplayCount(replay_output, " message(s) late by machine stalls") +
                           ReplayCount(replay_output, " behind earlier write calls");
  const auto timing_at = replay_output.find("replay timing:");
  if (timing_at != std::string::npos) {
    std::printf("%s\n", replay_output.substr(timing_at, replay_output.find('\n', timing_at) - timing_at).c_str());
  }
  std::this_thread::sleep_for(500ms);
  recorder.Signal(SIGINT);
  ASSERT_EQ(ExitCode(recorder, 20s), 0) << recorder.Output();

  const auto a = ReadAll(first);
  const auto b = ReadAll(second, recorder.pid());
  if (topics.empty()) {
    for (const auto& [topic, r] : a) topics.push_back(topic);
  }
  size_t late_messages = 0, replayed_messages = 0;
  for (const auto& topic : topics) {
    ASSERT_TRUE(a.count(topic)) << topic;
    ASSERT_TRUE(b.count(topic)) << topic;
    const auto& ra = a.at(topic);
    const auto& rb = b.at(topic);
    ASSERT_EQ(ra.payload.size(), rb.payload.size()) << topic;
    // Same bytes. Messages of different writers (heartbeats of several processes) that were
    // written within microseconds of each other may be re-recorded in another order, so
    // messages are matched by content (in order among equal payloads).
    std::map<std::vector<uint8_t>, std::vector<size_t>> index_in_b;
    for (size_t j = rb.payload.size(); j-- > 0;) index_in_b[WithoutPadding(rb.payload[j])].push_back(j);
    std::vector<double> offset_us, arrival_us;
    for (size_t i = 0; i < ra.payload.size(); ++i) {
      const auto it = index_in_b.find(WithoutPadding(ra.payload[i]));
      ASSERT_TRUE(it != index_in_b.end() && !it->second.empty())
          << topic << " message " << i << " missing from the replay";
      const size_t j = it->second.back();
      it->second.pop_back();
      // The replay schedules by the first recording's log times (reception clock of the
      // first recorder) and stamps each write's publish time right before the write call:
      // publish time minus scheduled time, less its median (the replay's start), is the
      // replay's timing error. What the write call and delivery then take is DDS's, not the
      // schedule's (the replayer reports its write-call durations apart).
      offset_us.push_back((static_cast<double>(rb.publish_time[j]) - static_cast<double>(ra.log_time[i])) /
                          1000.0);
      arrival_us.push_back((static_cast<double>(rb.log_time[j]) - static_cast<double>(ra.log_time[i])) / 1000.0);
    }
    const TimingError sent = CentredTimingError(offset_us);
    // Reported only: when the second recorder received each message (its log time) against the
    // schedule, which adds what DDS and the recorder's threads took.
    const TimingError received = CentredTimingError(arrival_us);
    std::printf("%s: %zu messages, same bytes; timing error p50 %.0f us, p99 %.0f us, max %.0f us, %zu over 1 ms; "
                "at the recorder p99 %.0f us, max %.0f us, %zu over 1 ms\n",
                topic.c_str(), ra.payload.size(), sent.p50, sent.p99, sent.max, sent.over_1ms, received.p99, received.max,
                received.over_1ms);
    // Every message within 1 ms of its schedule ("timing within 1 ms at rate 1") ...
    if (check_timing && excused == 0) {
      EXPECT_LT(sent.max, 1000.0) << topic << ": p50 " << sent.p50 << " us, p99 " << sent.p99 << " us";
    }
    late_messages += sent.over_1ms;
    replayed_messages += offset_us.size();
  }
  std::printf("%zu of %zu messages more than 1 ms off schedule; the replayer excuses %lu\n", late_messages,
              replayed_messages, static_cast<unsigned long>(excused));
  if (!check_timing) return;
  // ... but those a machine stall delayed, which must stay rare.
  EXPECT_LE(late_messages, excused) << "messages more than 1 ms off schedule, not explained by stalls "
                                       "or earlier write calls";
  // (One stall may delay several messages in a row, and a machine busy with other work may
  // stall often: seen up to 17 of 310 once. A detector that excused everything fails.)
  EXPECT_LE(excused, std::max<uint64_t>(5, replayed_messages / 10)) << "stalls and messages behind earlier write calls";
}

TEST(RecordReplay, ReplayIntoAFreshDomainReproducesTheRecording) {
  const std::string dir = pivot::testing::MakeTempDir("pivot_record_replay");
  const std::string first = dir + "/first.mcap", second = dir + "/second.mcap";
  const std::vector<std::string> topics = {"pivot/test/probe", "pivot/mesh/heartbeat"};

  // A live run on domain 30: a talker at 100 Hz and a listener, recorded.
  {
    Subprocess talker({"pivot_probe", "--domain", "30", "--name", "talker", "--role", "talker", "--rate", "100"},
                      {}, dir + "/talker.log");
    Subprocess listener({"pivot_probe", "--domain", "30", "--name", "listener", "--role", "listener"}, {},
                        dir + "/listener.log");
    Subprocess recorder({"pivot", "--domain", "30", "record", "-o", first, "--topics", topics[0], topics[1]},
                        {}, dir + "/recorder1.log");
    ASSERT_TRUE(WaitUntil([&] { return Recording(recorder, topics); }, 60s)) << recorder.Output();
    std::this_thread::sleep_for(3s);  // the length of the recording, not a synchronisation
    talker.Signal(SIGINT);
    listener.Signal(SIGINT);
    ASSERT_EQ(ExitCode(talker, 20s), 0);
    ASSERT_EQ(ExitCode(listener, 20s), 0);
    std::this_thread::sleep_for(500ms);  // let the last samples reach the recorder
    recorder.Signal(SIGINT);
    ASSERT_EQ(ExitCode(recorder, 20s), 0) << recorder.Output();  // 0: nothing dropped or lost
    EXPECT_NE(recorder.Output().find("dropped 0, lost 0"), std::string::npos) << recorder.Output();
  }

  // Replay into domain 31 at rate 1 and record again.
  Subprocess recorder({"pivot", "--domain", "31", "record", "-o", second, "--topics", topics[0], topics[1]},
                      {}, dir + "/recorder2.log");
  ASSERT_TRUE(WaitUntil([&] { return Recording(recorder, {topics[1]}); }, 60s)) << recorder.Output();
  const auto replay = RunCommand({"pivot", "--domain", "31", "replay", first, "--wait", "30"}, {}, 120s);
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  std::printf("%s", replay.output.substr(replay.output.find("replayed")).c_str());
  ExpectSameRecording(first, second, recorder, replay.output, topics, /*check_timing=*/true);
}

// Counts and bytes the same with the robot's own mesh: the paper's scene run live (`pivot scenario`: Bullet
// behind hrp2_gateway, pivot_control and pivot_estimator as separate processes, lockstep,
// recorded by the scene), every topic of its recording replayed into a fresh domain and
// recorded again there.
TEST(RecordReplay, ALiveMeshRunReplayedIntoAFreshDomainIsTheSameRun) {
  const pivot::testing::SceneRun live = pivot::testing::RunScene("paper-table2", 35, std::chrono::minutes(5));
  ASSERT_TRUE(live.exit_code == 0 || live.exit_code == 1) << live.output;  // 1: a bound missed
  const std::string first = live.out_dir + "/run.mcap", second = live.out_dir + "/replayed.mcap";
  const auto topics = ReadAll(first);
  for (const char* t : {"pivot/robot/state", "pivot/robot/command", "pivot/control/status",
                        "pivot/control/plan", "pivot/estimator/object"}) {
    ASSERT_TRUE(topics.count(t)) << first << " lacks " << t;
  }

  Subprocess recorder({"pivot", "--domain", "36", "record", "-o", second}, {}, live.out_dir + "/recorder2.log");
  // The replayer waits for a reader of each of its writers; the recorder makes one for each
  // topic it discovers, so it only has to be up first.
  ASSERT_TRUE(WaitUntil([&] { return recorder.Output().find("recording") != std::string::npos; }, 60s))
      << recorder.Output();
  const auto replay = RunCommand({"pivot", "--log-level", "info", "--domain", "36", "replay", first, "--wait", "60"},
                                 {}, 180s);
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  std::printf("%s", replay.output.substr(replay.output.find("replayed")).c_str());
  // Timing as for the probe: every message within 1 ms of its schedule but those a counted
  // machine stall held or that fell due while earlier write calls were still inside Fast DDS
  // (up to 9 messages of a mesh recording fall due within 0.5 ms).
  ExpectSameRecording(first, second, recorder, replay.output, {}, /*check_timing=*/true);
}

TEST(RecordReplay, RecordingsOpenInReadersThisProjectDidNotWrite) {
  // A live recording, opened by @mcap/core and decoded with @foxglove/omgidl-serialization
  // from the schema stored in the file.
  const std::string dir = pivot::testing::MakeTempDir("pivot_record_interop");
  const std::string file = dir + "/live.mcap";
  {
    Subprocess talker({"pivot_probe", "--domain", "34", "--name", "talker", "--role", "talker", "--rate", "50"},
                      {}, dir + "/talker.log");
    Subprocess recorder({"pivot", "--domain", "34", "record", "-o", file, "--max-duration", "30"}, {},
                        dir + "/recorder.log");
    ASSERT_TRUE(WaitUntil([&] { return Recording(recorder, {"pivot/test/probe", "pivot/mesh/heartbeat"}); }, 60s))
        << recorder.Output();
    std::this_thread::sleep_for(1s);
    recorder.Signal(SIGINT);
    ASSERT_EQ(ExitCode(recorder, 20s), 0) << recorder.Output();
  }
  const auto decoded = RunCommand({"bash", pivot::testing::SourceDir() + "/tests/mcap_interop/decode_recording.sh", file},
                                  {}, 300s);
  ASSERT_EQ(decoded.exit_code, 0) << decoded.output;
  std::map<std::string, nlohmann::json> by_topic;
  std::istringstream lines(decoded.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] != '{') continue;
    const auto j = nlohmann::json::parse(line);
    by_topic[j["topic"]] = j;
  }
  ASSERT_TRUE(by_topic.count("pivot/test/probe")) << decoded.output;
  ASSERT_TRUE(by_topic.count("pivot/mesh/heartbeat")) << decoded.output;
  EXPECT_EQ(by_topic["pivot/test/probe"]["schema"], "pivot::robot::JointCommand");
  EXPECT_GT(by_topic["pivot/test/probe"]["first"]["step"].get<uint64_t>(), 0u);
  EXPECT_EQ(by_topic["pivot/test/probe"]["first"]["q"].size(), 30u);
  EXPECT_EQ(by_topic["pivot/mesh/heartbeat"]["schema"], "pivot::health::Heartbeat");
  EXPECT_FALSE(by_topic["pivot/mesh/heartbeat"]["first"]["name"].get<std::string>().empty());
  // Same counts as our own reader sees.
  const auto ours = ReadAll(file);
  EXPECT_EQ(by_topic["pivot/test/probe"]["messages"].get<size_t>(), ours.at("pivot/test/probe").payload.size());
}

TEST(RecordReplay, KilledRecorderLosesAtMostItsOpenChunk) {
  const std::string dir = pivot::testing::MakeTempDir("pivot_record_kill");
  const std::string killed = dir + "/killed.mcap", repaired = dir + "/repaired.mcap";
  Subprocess talker({"pivot_probe", "--domain", "32", "--name", "talker", "--role", "talker", "--rate", "200"},
                    {}, dir + "/talker.log");
  Subprocess recorder({"pivot", "--domain", "32", "record", "-o", killed, "--topics", "pivot/test/probe",
                       "--chunk-size", "16384"},
                      {}, dir + "/recorder.log");
  ASSERT_TRUE(WaitUntil([&] { return Recording(recorder, {"pivot/test/probe"}); }, 60s)) << recorder.Output();
  std::this_thread::sleep_for(3s);
  recorder.Signal(SIGKILL);
  ASSERT_EQ(ExitCode(recorder, 20s), -SIGKILL);
  talker.Signal(SIGINT);
  ASSERT_EQ(ExitCode(talker, 20s), 0);

  // The killed file is refused with advice, not a crash.
  auto info = RunCommand({"pivot", "bag", "info", killed}, {}, 60s);
  EXPECT_EQ(info.exit_code, 0) << info.output;  // info reads incomplete files as far as they go
  EXPECT_NE(info.output.find("INCOMPLETE"), std::string::npos) << info.output;

  const auto recover = RunCommand({"pivot", "bag", "recover", killed, repaired}, {}, 60s);
  ASSERT_EQ(recover.exit_code, 0) << recover.output;
  std::printf("%s", recover.output.c_str());
  const auto got = ReadAll(repaired);
  ASSERT_TRUE(got.count("pivot/test/probe"));
  const auto& r = got.at("pivot/test/probe");
  const auto& type = pivot::idl_codec::ProjectTypes().Get("pivot::robot::JointCommand");
  uint64_t previous = 0;
  for (const auto& payload : r.payload) {
    const uint64_t step = pivot::idl_codec::Decode(type, payload)["step"];
    if (previous != 0) {
      ASSERT_EQ(step, previous + 1) << "a message inside the recording was lost";
    }
    previous = step;
  }
  // Everything older than one chunk survived: what is missing at the end fits in one 16 KiB
  // chunk of ~300-byte records.
  pivot::mcap::Reader reader(repaired);
  const double per_chunk = static_cast<double>(r.payload.size()) / static_cast<double>(reader.statistics().chunk_count);
  const std::string talker_out = talker.Output();
  const uint64_t sent = std::stoull(talker_out.substr(talker_out.rfind("sent ") + 5));
  // The talker ran on briefly after the kill (until its SIGINT): allow 0.5 s of it.
  EXPECT_LE(static_cast<double>(sent - previous), 2.0 * per_chunk + 100.0)
      << "sent " << sent << ", recovered up to " << previous;
  EXPECT_GE(reader.statistics().chunk_count, 5u);
}

TEST(RecordReplay, BadFilesGetClearErrors) {
  const std::string dir = pivot::testing::MakeTempDir("pivot_bad_bags");
  std::ofstream(dir + "/empty.mcap").close();
  std::ofstream(dir + "/text.mcap") << "this is not an MCAP file at all\n";
  std::ofstream(dir + "/magic.mcap") << "\x89MCAP0\r\n";
  for (const std::string name : {"empty.mcap", "text.mcap", "magic.mcap", "missing.mcap"}) {
    const std::string path = dir + "/" + name;
    for (const auto& args : std::vector<std::vector<std::string>>{
             {"pivot", "bag", "info", path},
             {"pivot", "bag", "export", path, "--topic", "x"},
             {"pivot", "bag", "recover", path, dir + "/out.mcap"},
             {"pivot", "--domain", "33", "replay", path, "--min-readers", "0"}}) {
      const auto r = RunCommand(args, {}, 60s);
      EXPECT_EQ(r.exit_code, 1) << args[2] << " " << name << ":\n" << r.output;  // not a crash
      EXPECT_NE(r.output.find(path), std::string::npos) << r.output;
    }
  }
}

}  // namespace
