// Writer::Write() does no heap allocation in the steady state (chunk buffer and per-channel
// index vectors already grown): counted by replacing the global operator new.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#include "pivot/mcap/writer.h"
#include "pivot/testing/allocation_counter.h"
#include "test_util.h"

namespace {
// Counted by pivot_allocation_counter, which replaces the global operator new.
const pivot::testing::AllocationCounter g_allocations;
}  // namespace

namespace pivot::mcap {
namespace {

TEST(McapWriterAlloc, SteadyStateWriteDoesNotAllocate) {
  const std::string path = test::TempPath("alloc");
  WriterOptions o;
  o.chunk_size = 256 * 1024;
  Writer w(path, o);
  const uint16_t s = w.AddSchema("pivot::t::T", "omgidl", "module t {};");
  uint16_t ch[4];
  for (int c = 0; c < 4; ++c) ch[c] = w.AddChannel(s, "t/" + std::to_string(c), "cdr");
  std::vector<uint8_t> payload(1024, 7);
  const int per_chunk = 200;  // 200 * ~1 KB < 256 KiB: no chunk closes inside a round
  uint64_t t = 0;
  auto round = [&] {
    for (int i = 0; i < per_chunk; ++i, ++t) w.Write(ch[i & 3], t, t, payload.data(), 1024);
  };
  const long start = g_allocations.load();
  round();  // warm up: grows the index vectors
  EXPECT_GT(g_allocations.load(), start) << "the counter must see the warm-up growth";
  w.FlushChunk();
  const long before = g_allocations.load();
  round();
  const long during = g_allocations.load() - before;
  EXPECT_EQ(during, 0) << "allocations in " << per_chunk << " Write() calls";
  w.Close();
  std::remove(path.c_str());
}

}  // namespace
}  // namespace pivot::mcap
