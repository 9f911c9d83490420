// Speed of the generic codec on the 200 Hz robot state: what `pivot echo` and the CSV
// exporter pay per message. Run: build/bin/bench_idl_codec
#include <benchmark/benchmark.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "pivot/idl_codec/idl_codec.h"
#include "robotPubSubTypes.h"

namespace {

using namespace pivot::idl_codec;

std::vector<uint8_t> RobotStatePayload() {
  pivot::robot::RobotState s;
  s.step(123456789);
  s.stamp(617.285);
  for (int i = 0; i < 30; ++i) {
    s.q()[i] = 0.01 * i - 0.13;
    s.dq()[i] = -0.002 * i;
    s.tau()[i] = 3.5 * i + 0.25;
  }
  for (int k = 0; k < 4; ++k) {
    s.ft()[k].force().x(1.5 * k);
    s.ft()[k].force().z(-25.0 + k);
    s.ft()[k].torque().y(0.125 * k);
  }
  s.imu().orientation().w(1.0);
  s.imu().linear_acceleration().z(9.81);
  s.holding(true);
  pivot::robot::RobotStatePubSubType ps;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(ps.getSerializedSizeProvider(&s)());
  ps.serialize(&s, &payload);
  return std::vector<uint8_t>(payload.data, payload.data + payload.length);
}

struct Fixture {
  TypeRegistry registry = TypeRegistry::FromProjectIdl();
  const Type& type = registry.Get("pivot::robot::RobotState");
  std::vector<uint8_t> payload = RobotStatePayload();
};

Fixture& F() {
  static Fixture f;
  return f;
}

void BM_DecodeRobotState(benchmark::State& state) {
  Fixture& f = F();
  for (auto _ : state) {
    nlohmann::json j = Decode(f.type, f.payload);
    benchmark::DoNotOptimize(j);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * f.payload.size()));
}
BENCHMARK(BM_DecodeRobotState);

void BM_DecodeOrderedRobotState(benchmark::State& state) {
  Fixture& f = F();
  for (auto _ : state) {
    nlohmann::ordered_json j = DecodeOrdered(f.type, f.payload.data(), f.payload.size());
    benchmark::DoNotOptimize(j);
  }
}
BENCHMARK(BM_DecodeOrderedRobotState);

// What `pivot echo` prints per message: decode plus dump to one JSON line.
void BM_DecodeAndDumpRobotState(benchmark::State& state) {
  Fixture& f = F();
  for (auto _ : state) {
    std::string line = DecodeOrdered(f.type, f.payload.data(), f.payload.size()).dump();
    benchmark::DoNotOptimize(line);
  }
}
BENCHMARK(BM_DecodeAndDumpRobotState);

void BM_EncodeRobotState(benchmark::State& state) {
  Fixture& f = F();
  const nlohmann::json j = Decode(f.type, f.payload);
  for (auto _ : state) {
    std::vector<uint8_t> bytes = Encode(f.type, j);
    benchmark::DoNotOptimize(bytes);
  }
}
BENCHMARK(BM_EncodeRobotState);

void BM_CsvRowRobotState(benchmark::State& state) {
  Fixture& f = F();
  const CsvFlattener csv(f.type);
  const nlohmann::json j = Decode(f.type, f.payload);
  for (auto _ : state) {
    std::string row = csv.Row(j);
    benchmark::DoNotOptimize(row);
  }
}
BENCHMARK(BM_CsvRowRobotState);

void BM_ParseProjectIdl(benchmark::State& state) {
  for (auto _ : state) {
    TypeRegistry r = TypeRegistry::FromProjectIdl();
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_ParseProjectIdl);

}  // namespace

BENCHMARK_MAIN();
