// Costs on the console's I/O thread per sample and client (not a test; figures for
// docs/PERFORMANCE.md): the Foxglove data frame of a 200 Hz robot state, its JSON transcoding
// for the page, the bounded send queue under overflow, and decoding a client goal.
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include "pivot/console/bounded_queue.h"
#include "pivot/console/command_codec.h"
#include "pivot/console/protocol.h"
#include "pivot/idl_codec/idl_codec.h"

namespace {

namespace codec = pivot::idl_codec;
using nlohmann::json;

std::vector<uint8_t> RobotStateCdr() {
  const auto& type = codec::ProjectTypes().Get("pivot::robot::RobotState");
  json q = json::array();
  for (int i = 0; i < 30; ++i) q.push_back(0.01 * i);
  json v3 = {{"x", 0.1}, {"y", -0.2}, {"z", 9.81}};
  json wrench = {{"force", v3}, {"torque", v3}};
  json sample = {{"step", 12345}, {"stamp", 61.725}, {"q", q}, {"dq", q}, {"tau", q},
                 {"ft", {wrench, wrench, wrench, wrench}},
                 {"imu", {{"orientation", {{"w", 1.0}, {"x", 0.0}, {"y", 0.0}, {"z", 0.0}}},
                          {"angular_velocity", v3}, {"linear_acceleration", v3}}},
                 {"command_rejects", 0}, {"holding", false}};
  return codec::Encode(type, sample);
}

void BM_MessageDataFrame(benchmark::State& state) {
  const auto cdr = RobotStateCdr();
  for (auto _ : state) {
    auto f = pivot::console::MessageDataFrame(3, 1234567890123ull, cdr.data(), cdr.size());
    benchmark::DoNotOptimize(f);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * cdr.size()));
}
BENCHMARK(BM_MessageDataFrame);

void BM_RobotStateToJson(benchmark::State& state) {
  const auto cdr = RobotStateCdr();
  const auto& type = codec::ProjectTypes().Get("pivot::robot::RobotState");
  for (auto _ : state) {
    auto text = codec::Decode(type, cdr).dump();
    benchmark::DoNotOptimize(text);
  }
}
BENCHMARK(BM_RobotStateToJson);

void BM_BoundedQueueOverflow(benchmark::State& state) {
  pivot::console::BoundedQueue<int> q(512, 0);
  for (int i = 0; i < 512; ++i) q.Push(i, 1000, i % 10 != 0);
  int i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(q.Push(++i, 1000, true));
}
BENCHMARK(BM_BoundedQueueOverflow);

void BM_DecodeGoalJson(benchmark::State& state) {
  const std::string text =
      R"({"goal_id":"console-abc","target":{"x":0.88,"y":0.0,"yaw":0.1},"position_tolerance":0,"yaw_tolerance":0})";
  const auto* data = reinterpret_cast<const uint8_t*>(text.data());
  for (auto _ : state) {
    auto c = pivot::console::DecodeCommand(pivot::console::kGoalTopic, "json", data, text.size());
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_DecodeGoalJson);

}  // namespace

BENCHMARK_MAIN();
