// Writer throughput: 1 KB messages on 8 channels into a file in /tmp, default 1 MiB chunks.
// Run: build-*/bin/bench_mcap [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "pivot/mcap/reader.h"
#include "pivot/mcap/writer.h"

namespace {

using pivot::mcap::Writer;
using pivot::mcap::WriterOptions;

void BM_WriteMessages(benchmark::State& state) {
  const size_t size = size_t(state.range(0));
  const bool sync = state.range(1) != 0;
  const std::string path = "/tmp/bench_mcap_" + std::to_string(::getpid()) + ".mcap";
  std::vector<uint8_t> payload(size);
  for (size_t i = 0; i < size; ++i) payload[i] = uint8_t(i * 7);
  const int kPerFile = 200000;
  uint64_t messages = 0;
  for (auto _ : state) {
    std::remove(path.c_str());
    WriterOptions o;
    if (sync) o.sync = WriterOptions::Sync::kFdatasync;
    Writer w(path, o);
    const uint16_t s = w.AddSchema("pivot::robot::RobotState", "omgidl", "module pivot {};");
    uint16_t ch[8];
    for (int c = 0; c < 8; ++c) ch[c] = w.AddChannel(s, "topic/" + std::to_string(c), "cdr");
    for (int i = 0; i < kPerFile; ++i) {
      const uint64_t t = 1'000'000'000ull + uint64_t(i) * 5000;
      w.Write(ch[i & 7], t, t, payload.data(), payload.size());
    }
    w.Close();
    messages += kPerFile;
  }
  state.SetItemsProcessed(int64_t(messages));
  state.SetBytesProcessed(int64_t(messages * size));
  std::remove(path.c_str());
}
BENCHMARK(BM_WriteMessages)->Args({1024, 0})->Args({1024, 1})->Args({64, 0})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReadMessages(benchmark::State& state) {
  const std::string path = "/tmp/bench_mcap_read_" + std::to_string(::getpid()) + ".mcap";
  std::vector<uint8_t> payload(1024, 1);
  const int kCount = 200000;
  {
    Writer w(path);
    const uint16_t ch = w.AddChannel(0, "t", "cdr");
    for (int i = 0; i < kCount; ++i) w.Write(ch, uint64_t(i), uint64_t(i), payload.data(), 1024);
    w.Close();
  }
  uint64_t n = 0;
  for (auto _ : state) {
    pivot::mcap::Reader r(path);
    pivot::mcap::MessageCursor c = r.Messages();
    pivot::mcap::MessageView m;
    while (c.Next(&m)) ++n;
  }
  state.SetItemsProcessed(int64_t(n));
  state.SetBytesProcessed(int64_t(n * 1024));
  std::remove(path.c_str());
}
BENCHMARK(BM_ReadMessages)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
