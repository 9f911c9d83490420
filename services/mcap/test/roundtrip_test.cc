// Round trip and spec conformance of what Writer produces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "pivot/mcap/crc32.h"
#include "pivot/mcap/reader.h"
#include "pivot/mcap/writer.h"
#include "test_util.h"

namespace pivot::mcap {
namespace {

using test::ReadAll;
using test::ReadBytes;
using test::ReadMessage;
using test::TempPath;
using test::U16At;
using test::U32At;
using test::U64At;

TEST(Crc32, KnownVectorsAndIncremental) {
  const char* s = "123456789";
  EXPECT_EQ(Crc32(s, 9), 0xCBF43926u);
  EXPECT_EQ(Crc32(s, 0), 0u);
  std::string big(10007, '\0');
  std::mt19937 rng(3);
  for (char& c : big) c = char(rng());
  const uint32_t whole = Crc32(big.data(), big.size());
  for (size_t cut : {size_t(0), size_t(1), size_t(7), size_t(4096), big.size()}) {
    EXPECT_EQ(Crc32Update(Crc32(big.data(), cut), big.data() + cut, big.size() - cut), whole);
  }
}

TEST(WriterOptions, IsValid) {
  WriterOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  EXPECT_EQ(o.chunk_size, 1u << 20);
  o.chunk_size = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("chunk_size"), std::string::npos);
  o = WriterOptions{};
  o.compression = "zstd";
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("zstd"), std::string::npos);
  EXPECT_THROW(Writer(TempPath("badopts"), o), Error);
}

struct Expected {
  std::vector<ReadMessage> messages;  // in write order
};

// Writes a file with two schemas, three channels, metadata and `n` messages of varying size on
// interleaved channels. Log times go up by 1000 with a deterministic jitter so chunks overlap.
Expected WriteSample(const std::string& path, const WriterOptions& opts, int n, bool jitter) {
  Writer w(path, opts);
  const uint16_t s1 = w.AddSchema("pivot::robot::JointCommand", "omgidl", "module pivot {};");
  const uint16_t s2 = w.AddSchema("pivot::mesh::Heartbeat", "omgidl", "module mesh {};");
  EXPECT_EQ(w.AddSchema("pivot::robot::JointCommand", "omgidl", "module pivot {};"), s1);
  const uint16_t c0 = w.AddChannel(s1, "pivot/robot/command", "cdr", {{"qos", "reliable"}});
  const uint16_t c1 = w.AddChannel(s2, "pivot/mesh/heartbeat", "cdr");
  const uint16_t c2 = w.AddChannel(0, "raw/bytes", "x-raw", {{"a", "1"}, {"b", ""}});
  w.WriteMetadata({"pivot", {{"version", "0.1.0"}, {"domain", "42"}}});
  const std::string topics[3] = {"pivot/robot/command", "pivot/mesh/heartbeat", "raw/bytes"};
  const uint16_t ids[3] = {c0, c1, c2};
  Expected e;
  std::mt19937 rng(7);
  for (int i = 0; i < n; ++i) {
    const int ch = int(rng() % 3);
    const size_t size = rng() % 300;
    std::string data(size, '\0');
    for (size_t k = 0; k < size; ++k) data[k] = char((i * 31 + int(k)) & 0xFF);
    uint64_t t = 1'000'000'000ull + uint64_t(i) * 1000;
    if (jitter && i % 17 == 5) t -= 50'000;  // goes back in time across a chunk boundary
    const uint32_t seq = uint32_t(i);
    w.Write(ids[ch], seq, t, t + 3, data.data(), data.size());
    e.messages.push_back({topics[ch], seq, t, t + 3, data});
  }
  w.WriteMetadata({"late", {{"k", "v"}}});
  w.Close();
  EXPECT_FALSE(w.is_open());
  return e;
}

std::vector<ReadMessage> SortedByTime(std::vector<ReadMessage> v) {
  std::stable_sort(v.begin(), v.end(),
                   [](const ReadMessage& a, const ReadMessage& b) { return a.log_time < b.log_time; });
  return v;
}

void ExpectSameMessages(const std::vector<ReadMessage>& got, const std::vector<ReadMessage>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].log_time, want[i].log_time) << i;
    ASSERT_EQ(got[i].topic, want[i].topic) << i;
    ASSERT_EQ(got[i].sequence, want[i].sequence) << i;
    ASSERT_EQ(got[i].publish_time, want[i].publish_time) << i;
    ASSERT_EQ(got[i].data, want[i].data) << i;
  }
}

TEST(McapRoundTrip, SchemasChannelsMetadataMessages) {
  const std::string path = TempPath("roundtrip");
  WriterOptions opts;
  opts.chunk_size = 4096;
  opts.profile = "x-pivot";
  const Expected e = WriteSample(path, opts, 2000, /*jitter=*/true);

  Reader r(path);
  EXPECT_TRUE(r.has_summary());
  EXPECT_FALSE(r.truncated());
  EXPECT_EQ(r.header().profile, "x-pivot");
  EXPECT_EQ(r.header().library, "pivot_mcap 0.1");
  ASSERT_EQ(r.schemas().size(), 2u);
  EXPECT_EQ(r.schemas().at(1).name, "pivot::robot::JointCommand");
  EXPECT_EQ(r.schemas().at(1).encoding, "omgidl");
  EXPECT_EQ(r.schemas().at(1).data, "module pivot {};");
  ASSERT_EQ(r.channels().size(), 3u);
  const Channel* cmd = r.FindChannel("pivot/robot/command");
  ASSERT_NE(cmd, nullptr);
  EXPECT_EQ(cmd->message_encoding, "cdr");
  EXPECT_EQ(cmd->schema_id, 1);
  EXPECT_EQ(cmd->metadata.at("qos"), "reliable");
  const Channel* raw = r.FindChannel("raw/bytes");
  ASSERT_NE(raw, nullptr);
  EXPECT_EQ(raw->schema_id, 0);
  EXPECT_EQ(raw->metadata.size(), 2u);
  EXPECT_EQ(r.FindChannel("nope"), nullptr);
  ASSERT_EQ(r.metadata().size(), 2u);
  EXPECT_EQ(r.metadata()[0].name, "pivot");
  EXPECT_EQ(r.metadata()[0].metadata.at("domain"), "42");
  EXPECT_EQ(r.metadata()[1].name, "late");

  const auto got = ReadAll(r);
  ExpectSameMessages(got, SortedByTime(e.messages));
  // A schema-less channel's messages come with schema == nullptr.
  MessageCursor c = r.Messages({0, UINT64_MAX, {"raw/bytes"}});
  MessageView m;
  ASSERT_TRUE(c.Next(&m));
  EXPECT_EQ(m.schema, nullptr);
  EXPECT_EQ(m.channel->topic, "raw/bytes");
  std::remove(path.c_str());
}

TEST(McapRoundTrip, StatisticsMatchTheMessages) {
  const std::string path = TempPath("stats");
  WriterOptions opts;
  opts.chunk_size = 2048;
  const Expected e = WriteSample(path, opts, 1500, true);
  Reader r(path);
  const Statistics& s = r.statistics();
  EXPECT_EQ(s.message_count, 1500u);
  EXPECT_EQ(s.schema_count, 2);
  EXPECT_EQ(s.channel_count, 3u);
  EXPECT_EQ(s.metadata_count, 2u);
  EXPECT_EQ(s.attachment_count, 0u);
  uint64_t lo = UINT64_MAX, hi = 0;
  std::map<std::string, uint64_t> per_topic;
  for (const auto& m : e.messages) {
    lo = std::min(lo, m.log_time);
    hi = std::max(hi, m.log_time);
    ++per_topic[m.topic];
  }
  EXPECT_EQ(s.message_start_time, lo);
  EXPECT_EQ(s.message_end_time, hi);
  ASSERT_EQ(s.channel_message_counts.size(), 3u);
  for (const auto& [id, count] : s.channel_message_counts) {
    EXPECT_EQ(count, per_topic[r.channels().at(id).topic]) << id;
  }
  // ~1500 * ~180 bytes in 2 KiB chunks.
  EXPECT_GT(s.chunk_count, 50u);

  // Scanning (summary ignored) must agree: cut the file right after DataEnd.
  auto bytes = ReadBytes(path);
  const uint64_t summary_start = U64At(bytes, bytes.size() - 8 - 20);
  const std::string cut = TempPath("stats_cut");
  test::WriteBytes(cut, bytes.data(), summary_start);
  ReaderOptions ro;
  ro.allow_truncated = true;
  Reader scanned(cut, ro);
  EXPECT_FALSE(scanned.has_summary());
  EXPECT_TRUE(scanned.truncated());
  EXPECT_EQ(scanned.truncated_at(), summary_start);
  const Statistics& t = scanned.statistics();
  EXPECT_EQ(t.message_count, s.message_count);
  EXPECT_EQ(t.chunk_count, s.chunk_count);
  EXPECT_EQ(t.message_start_time, s.message_start_time);
  EXPECT_EQ(t.message_end_time, s.message_end_time);
  EXPECT_EQ(t.channel_message_counts, s.channel_message_counts);
  EXPECT_EQ(t.metadata_count, 2u);
  ExpectSameMessages(ReadAll(scanned), ReadAll(r));
  std::remove(path.c_str());
  std::remove(cut.c_str());
}

TEST(McapRoundTrip, FiltersByTopicAndTime) {
  const std::string path = TempPath("filter");
  WriterOptions opts;
  opts.chunk_size = 4096;
  const Expected e = WriteSample(path, opts, 1000, false);
  Reader r(path);
  ReadFilter f;
  f.topics = {"pivot/mesh/heartbeat"};
  f.start_time = 1'000'000'000ull + 200'000;
  f.end_time = 1'000'000'000ull + 600'000;
  std::vector<ReadMessage> want;
  for (const auto& m : e.messages) {
    if (m.topic == f.topics[0] && m.log_time >= f.start_time && m.log_time <= f.end_time) {
      want.push_back(m);
    }
  }
  ASSERT_GT(want.size(), 50u);
  ExpectSameMessages(ReadAll(r, f), want);
  std::remove(path.c_str());
}

TEST(McapRoundTrip, EmptyFileAndSmallChunks) {
  const std::string path = TempPath("empty");
  {
    Writer w(path);
    w.Close();
    w.Close();  // idempotent
  }
  Reader r(path);
  EXPECT_TRUE(r.has_summary());
  EXPECT_EQ(r.statistics().message_count, 0u);
  EXPECT_EQ(r.statistics().chunk_count, 0u);
  EXPECT_TRUE(ReadAll(r).empty());
  std::remove(path.c_str());
}

TEST(McapRoundTrip, MaxChunkDurationClosesChunks) {
  const std::string path = TempPath("duration");
  WriterOptions opts;
  opts.max_chunk_duration_ns = 10'000;
  Writer w(path, opts);
  const uint16_t ch = w.AddChannel(0, "t", "x-raw");
  for (int i = 0; i < 100; ++i) w.Write(ch, uint64_t(i) * 1000, uint64_t(i) * 1000, "ab", 2);
  EXPECT_EQ(w.chunks_written(), 9u);  // a chunk spans 10 us = 11 messages
  w.Close();
  Reader r(path);
  EXPECT_EQ(r.statistics().chunk_count, 10u);
  const auto got = ReadAll(r);
  ASSERT_EQ(got.size(), 100u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].sequence, i);  // auto sequence
  std::remove(path.c_str());
}

TEST(McapRoundTrip, MisuseIsAnError) {
  const std::string path = TempPath("misuse");
  Writer w(path);
  EXPECT_THROW(w.AddChannel(5, "t", "cdr"), Error);  // unknown schema
  const uint16_t ch = w.AddChannel(0, "t", "cdr");
  EXPECT_THROW(w.AddChannel(Channel{ch, 0, "u", "cdr", {}}), Error);  // id in use
  EXPECT_THROW(w.AddSchema(Schema{0, "n", "omgidl", ""}), Error);     // id 0
  EXPECT_THROW(w.Write(uint16_t(ch + 1), 1, 1, "x", 1), Error);       // unknown channel
  w.Close();
  EXPECT_THROW(w.Write(ch, 1, 1, "x", 1), Error);                     // closed
  try {
    Writer bad("/nonexistent_dir/x.mcap");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), "/nonexistent_dir/x.mcap");
  }
  std::remove(path.c_str());
}

// Walks the file bytes as the spec describes them, independently of Reader.
TEST(McapRoundTrip, LayoutFollowsTheSpec) {
  const std::string path = TempPath("layout");
  WriterOptions opts;
  opts.chunk_size = 3000;
  WriteSample(path, opts, 400, true);
  const auto b = ReadBytes(path);
  const uint8_t magic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  ASSERT_GT(b.size(), 100u);
  EXPECT_TRUE(std::equal(magic, magic + 8, b.begin()));
  EXPECT_TRUE(std::equal(magic, magic + 8, b.end() - 8));
  const size_t footer = b.size() - 8 - 29;
  ASSERT_EQ(b[footer], 0x02);
  ASSERT_EQ(U64At(b, footer + 1), 20u);
  const uint64_t summary_start = U64At(b, footer + 9);
  const uint64_t summary_offset_start = U64At(b, footer + 17);
  const uint32_t summary_crc = U32At(b, footer + 25);
  EXPECT_EQ(summary_crc, Crc32(b.data() + summary_start, footer + 25 - summary_start));
  // DataEnd immediately precedes the summary; its CRC covers everything before it.
  const size_t data_end = summary_start - 13;
  ASSERT_EQ(b[data_end], 0x0F);
  EXPECT_EQ(U32At(b, data_end + 9), Crc32(b.data(), data_end));
  ASSERT_EQ(b[8], 0x01);

  // Data section: every chunk's CRC and its message indexes.
  size_t off = 8;
  int chunks = 0, indexes = 0;
  std::vector<uint64_t> chunk_offsets;
  while (off < data_end) {
    const uint8_t op = b[off];
    const uint64_t len = U64At(b, off + 1);
    ASSERT_LE(off + 9 + len, data_end);
    if (op == 0x06) {
      ++chunks;
      chunk_offsets.push_back(off);
      const uint64_t records_len = U64At(b, off + 9 + 32);
      EXPECT_EQ(U32At(b, off + 9 + 28), 0u);  // compression ""
      EXPECT_EQ(U64At(b, off + 9 + 16), records_len);
      const size_t records = off + 9 + 40;
      EXPECT_EQ(U32At(b, off + 9 + 24), Crc32(b.data() + records, records_len));
      // Following message indexes point at Message records with the indexed log time.
      size_t mi = off + 9 + len;
      while (b[mi] == 0x07) {
        ++indexes;
        const uint64_t mlen = U64At(b, mi + 1);
        const uint16_t ch = U16At(b, mi + 9);
        const uint32_t arr = U32At(b, mi + 11);
        EXPECT_EQ(mlen, 6u + arr);
        for (size_t k = 0; k < arr; k += 16) {
          const uint64_t t = U64At(b, mi + 15 + k);
          const uint64_t rec = records + U64At(b, mi + 15 + k + 8);
          EXPECT_EQ(b[rec], 0x05);
          EXPECT_EQ(U16At(b, rec + 9), ch);
          EXPECT_EQ(U64At(b, rec + 15), t);
        }
        mi += 9 + mlen;
      }
    }
    off += 9 + len;
  }
  EXPECT_EQ(off, data_end);
  EXPECT_GT(chunks, 5);
  EXPECT_GE(indexes, chunks);

  // Summary offsets: each group holds only records of its opcode; chunk indexes match chunks.
  std::map<uint8_t, std::pair<uint64_t, uint64_t>> groups;
  for (size_t so = summary_offset_start; so < footer;) {
    ASSERT_EQ(b[so], 0x0E);
    groups[b[so + 9]] = {U64At(b, so + 10), U64At(b, so + 18)};
    so += 9 + U64At(b, so + 1);
  }
  for (uint8_t op : {0x03, 0x04, 0x08, 0x0B, 0x0D}) ASSERT_TRUE(groups.count(op)) << int(op);
  uint64_t covered = 0;
  for (const auto& [op, g] : groups) {
    covered += g.second;
    for (size_t p = g.first; p < g.first + g.second; p += 9 + U64At(b, p + 1)) {
      EXPECT_EQ(b[p], op);
    }
  }
  EXPECT_EQ(covered, summary_offset_start - summary_start);
  std::vector<uint64_t> indexed;
  for (size_t p = groups[0x08].first; p < groups[0x08].first + groups[0x08].second;
       p += 9 + U64At(b, p + 1)) {
    const uint64_t co = U64At(b, p + 9 + 16);
    indexed.push_back(co);
    EXPECT_EQ(U64At(b, p + 9 + 24), 9 + U64At(b, co + 1));  // chunk_length
    const uint32_t map_len = U32At(b, p + 9 + 32);
    for (size_t k = 0; k < map_len; k += 10) {
      const uint64_t mio = U64At(b, p + 9 + 36 + k + 2);
      EXPECT_EQ(b[mio], 0x07);
      EXPECT_EQ(U16At(b, mio + 9), U16At(b, p + 9 + 36 + k));
    }
  }
  EXPECT_EQ(indexed, chunk_offsets);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace pivot::mcap
