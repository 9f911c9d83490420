// Bad input never crashes: empty, non-MCAP, truncated at every offset, bytes flipped at every
// offset, random garbage; unknown opcodes are skipped; CRCs are checked.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "bytes.h"
#include "pivot/mcap/crc32.h"
#include "pivot/mcap/reader.h"
#include "pivot/mcap/recover.h"
#include "pivot/mcap/writer.h"
#include "test_util.h"

namespace pivot::mcap {
namespace {

using test::ReadAll;
using test::ReadBytes;
using test::TempPath;
using test::U64At;
using test::WriteBytes;

// A small file: 3 chunks of ~5 messages on 2 channels, one metadata record.
std::vector<uint8_t> SmallFile(int* messages) {
  const std::string path = TempPath("small_src");
  WriterOptions o;
  o.chunk_size = 200;
  Writer w(path, o);
  const uint16_t s = w.AddSchema("pivot::t::T", "omgidl", "module t { struct T { long a; }; };");
  const uint16_t a = w.AddChannel(s, "a", "cdr");
  const uint16_t b = w.AddChannel(0, "b", "x-raw");
  w.WriteMetadata({"pivot", {{"version", "0.1.0"}}});
  int n = 0;
  for (int i = 0; i < 16; ++i, ++n) {
    const std::string d(size_t(10 + i), char('a' + i));
    w.Write(i % 2 ? a : b, uint64_t(100 + i), uint64_t(100 + i), d.data(), d.size());
  }
  w.Close();
  *messages = n;
  auto bytes = ReadBytes(path);
  std::remove(path.c_str());
  return bytes;
}

// Opens, reads statistics and every message; only mcap::Error may come out.
// Returns the message count, or -1 if an Error was thrown.
int ReadEverything(const std::string& path, const ReaderOptions& ro, std::string* error = nullptr) {
  try {
    Reader r(path, ro);
    (void)r.statistics();
    return int(ReadAll(r).size());
  } catch (const Error& e) {
    if (error) *error = e.what();
    return -1;
  }
}

TEST(McapBadInput, EmptyMissingAndNotMcap) {
  const std::string path = TempPath("empty_in");
  WriteBytes(path, nullptr, 0);
  try {
    Reader r(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.offset(), 0u);
    EXPECT_NE(e.problem().find("empty"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Recover(path, path + ".out"), Error);

  const std::string text = "this is a text file, not a recording\n";
  WriteBytes(path, reinterpret_cast<const uint8_t*>(text.data()), text.size());
  try {
    Reader r(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(e.problem().find("not an MCAP file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  EXPECT_THROW(Recover(path, path + ".out"), Error);

  try {
    Reader r("/nonexistent/file.mcap");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(e.problem().find("cannot open"), std::string::npos);
  }
  std::remove(path.c_str());
  std::remove((path + ".out").c_str());
}

TEST(McapBadInput, TruncatedAtEveryOffset) {
  int total = 0;
  const auto full = SmallFile(&total);
  const std::string path = TempPath("trunc");
  const std::string out = TempPath("trunc_out");
  ReaderOptions lenient;
  lenient.allow_truncated = true;
  const size_t header_end = 8 + 9 + U64At(full, 9);
  int last_lenient = 0;
  int last_recovered = 0;
  for (size_t len = 0; len < full.size(); ++len) {
    WriteBytes(path, full.data(), len);
    std::string err;
    // Default reader: every proper prefix is an error with a message naming the file.
    ASSERT_EQ(ReadEverything(path, {}, &err), -1) << "prefix " << len;
    ASSERT_NE(err.find(path), std::string::npos);
    // Lenient reader: a prefix after the Header reads, and never loses what a shorter one had.
    const int n = ReadEverything(path, lenient, &err);
    if (len < header_end) {
      ASSERT_EQ(n, -1) << len;
      EXPECT_THROW(Recover(path, out), Error);
      continue;
    }
    ASSERT_GE(n, last_lenient) << "prefix " << len << ": " << err;
    last_lenient = n;
    // Recover: keeps whole chunks only, monotonically, and its output reads with a summary.
    std::remove(out.c_str());
    const RecoverSummary s = Recover(path, out);
    ASSERT_GE(int(s.messages_kept), last_recovered) << len;
    last_recovered = int(s.messages_kept);
    ASSERT_EQ(s.input_bytes, len);
    Reader r(out);
    ASSERT_TRUE(r.has_summary());
    ASSERT_EQ(r.statistics().message_count, s.messages_kept);
    ASSERT_EQ(int(ReadAll(r).size()), n) << len;
  }
  EXPECT_EQ(last_recovered, total);
  std::remove(path.c_str());
  std::remove(out.c_str());
}

TEST(McapBadInput, ByteFlippedAtEveryOffset) {
  int total = 0;
  const auto full = SmallFile(&total);
  const std::string path = TempPath("flip");
  const std::string out = TempPath("flip_out");
  const uint64_t summary_start = U64At(full, full.size() - 8 - 20);
  ReaderOptions all_crcs;
  all_crcs.verify_data_section_crc = true;
  ReaderOptions lenient;
  lenient.allow_truncated = true;
  lenient.verify_crcs = false;
  for (size_t at = 0; at < full.size(); ++at) {
    auto bytes = full;
    bytes[at] ^= 0xA5;
    WriteBytes(path, bytes.data(), bytes.size());
    std::string err;
    const int n = ReadEverything(path, all_crcs, &err);
    // The data-section CRC covers everything before the summary and the summary CRC the rest,
    // so with all checks on every single-byte change is detected.
    ASSERT_EQ(n, -1) << "flip at " << at << " read " << n << " messages";
    if (at >= summary_start) {
      // Summary damage is caught at open even without the full data check.
      ASSERT_EQ(ReadEverything(path, {}), -1) << at;
    }
    ReadEverything(path, lenient);  // must not crash whatever it returns
    std::remove(out.c_str());
    try {
      const RecoverSummary s = Recover(path, out);
      ASSERT_LE(s.messages_kept, uint64_t(total));
      Reader r(out);
      ASSERT_EQ(r.statistics().message_count, s.messages_kept);
    } catch (const Error&) {
      ASSERT_LT(at, 8u + 9u + U64At(full, 9)) << "Recover may only refuse a damaged Header";
    }
  }
  std::remove(path.c_str());
  std::remove(out.c_str());
}

TEST(McapBadInput, RandomGarbageNeverCrashes) {
  std::mt19937 rng(12345);
  const std::string path = TempPath("garbage");
  const std::string out = TempPath("garbage_out");
  int total = 0;
  const auto valid = SmallFile(&total);
  ReaderOptions lenient;
  lenient.allow_truncated = true;
  for (int iter = 0; iter < 400; ++iter) {
    std::vector<uint8_t> bytes;
    const int kind = iter % 4;
    if (kind == 0) {  // pure noise
      bytes.resize(rng() % 2048);
      for (auto& c : bytes) c = uint8_t(rng());
    } else if (kind == 1) {  // magic + noise
      bytes.assign(kMagic, kMagic + 8);
      const size_t n = rng() % 2048;
      for (size_t i = 0; i < n; ++i) bytes.push_back(uint8_t(rng()));
    } else {  // a valid file with bursts of noise, or noisy lengths
      bytes = valid;
      const int bursts = 1 + int(rng() % 8);
      for (int k = 0; k < bursts; ++k) {
        const size_t at = rng() % bytes.size();
        const size_t len = 1 + rng() % (kind == 2 ? 16 : 3);
        for (size_t i = at; i < std::min(bytes.size(), at + len); ++i) {
          bytes[i] = kind == 3 ? uint8_t(0xFF) : uint8_t(rng());
        }
      }
    }
    WriteBytes(path, bytes.data(), bytes.size());
    ReadEverything(path, {});
    ReadEverything(path, lenient);
    std::remove(out.c_str());
    try {
      Recover(path, out);
      Reader r(out);
      ReadAll(r);
    } catch (const Error&) {
    }
  }
  std::remove(path.c_str());
  std::remove(out.c_str());
}

TEST(McapBadInput, ChunkCrcIsChecked) {
  int total = 0;
  auto bytes = SmallFile(&total);
  // Find the first chunk and damage a payload byte inside its records.
  size_t off = 8;
  while (bytes[off] != 0x06) off += 9 + U64At(bytes, off + 1);
  const size_t payload = off + 9 + 40 + 9 + 22 + 2;
  bytes[payload] ^= 1;
  const std::string path = TempPath("crc");
  WriteBytes(path, bytes.data(), bytes.size());
  Reader r(path);  // the summary is intact
  std::string err;
  try {
    ReadAll(r);
    FAIL();
  } catch (const Error& e) {
    err = e.what();
    EXPECT_EQ(e.offset(), off);
  }
  EXPECT_NE(err.find("CRC mismatch"), std::string::npos) << err;
  ReaderOptions no_crc;
  no_crc.verify_crcs = false;
  Reader unchecked(path, no_crc);
  EXPECT_EQ(int(ReadAll(unchecked).size()), total);
  // Recover drops the damaged chunk and keeps the rest.
  const std::string out = TempPath("crc_out");
  const RecoverSummary s = Recover(path, out);
  EXPECT_EQ(s.chunks_discarded, 1u);
  EXPECT_GT(s.messages_kept, 0u);
  EXPECT_LT(int(s.messages_kept), total);
  EXPECT_TRUE(s.input_complete);
  std::remove(path.c_str());
  std::remove(out.c_str());
}

// Hand-made unindexed file with records this library does not know, in and out of a chunk.
TEST(McapBadInput, UnknownOpcodesAreSkipped) {
  std::vector<uint8_t> f;
  internal::Encoder e(&f);
  e.Raw(kMagic, 8);
  size_t at = e.BeginRecord(Opcode::kHeader);
  e.Str("");
  e.Str("hand");
  e.EndRecord(at);
  at = e.BeginRecord(Opcode(0x99));
  e.Str("future record");
  e.EndRecord(at);
  at = e.BeginRecord(Opcode::kChannel);
  e.U16(7);
  e.U16(0);
  e.Str("loose");
  e.Str("json");
  e.U32(0);
  e.EndRecord(at);
  at = e.BeginRecord(Opcode::kMessage);
  e.U16(7);
  e.U32(1);
  e.U64(50);
  e.U64(49);
  e.Raw("{}", 2);
  e.EndRecord(at);
  // A chunk holding an unknown record, a channel and a message.
  std::vector<uint8_t> records;
  internal::Encoder r(&records);
  size_t rat = r.BeginRecord(Opcode(0x81));
  r.U64(12345);
  r.EndRecord(rat);
  rat = r.BeginRecord(Opcode::kChannel);
  r.U16(8);
  r.U16(0);
  r.Str("chunked");
  r.Str("json");
  r.U32(0);
  r.EndRecord(rat);
  rat = r.BeginRecord(Opcode::kMessage);
  r.U16(8);
  r.U32(2);
  r.U64(40);
  r.U64(40);
  r.Raw("[1]", 3);
  r.EndRecord(rat);
  at = e.BeginRecord(Opcode::kChunk);
  e.U64(40);
  e.U64(40);
  e.U64(records.size());
  e.U32(Crc32(records.data(), records.size()));
  e.Str("");
  e.U64(records.size());
  e.Raw(records.data(), records.size());
  e.EndRecord(at);
  const size_t data_end = f.size();
  at = e.BeginRecord(Opcode::kDataEnd);
  e.U32(Crc32(f.data(), data_end));
  e.EndRecord(at);
  at = e.BeginRecord(Opcode::kFooter);
  e.U64(0);
  e.U64(0);
  e.U32(0);
  e.EndRecord(at);
  e.Raw(kMagic, 8);

  const std::string path = TempPath("unknown");
  WriteBytes(path, f.data(), f.size());
  ReaderOptions ro;
  ro.verify_data_section_crc = true;
  Reader rd(path, ro);
  EXPECT_FALSE(rd.has_summary());
  EXPECT_FALSE(rd.truncated());
  EXPECT_EQ(rd.header().library, "hand");
  const auto got = ReadAll(rd);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].topic, "chunked");  // log time 40 before 50
  EXPECT_EQ(got[0].data, "[1]");
  EXPECT_EQ(got[1].topic, "loose");
  EXPECT_EQ(got[1].publish_time, 49u);
  EXPECT_EQ(rd.statistics().message_count, 2u);
  EXPECT_EQ(rd.statistics().chunk_count, 1u);

  const std::string out = TempPath("unknown_out");
  const RecoverSummary s = Recover(path, out);
  EXPECT_EQ(s.messages_kept, 2u);
  EXPECT_EQ(s.channels, 2u);
  Reader rec(out);
  EXPECT_TRUE(rec.has_summary());
  EXPECT_EQ(rec.header().library, "hand");
  EXPECT_EQ(ReadAll(rec).size(), 2u);
  std::remove(path.c_str());
  std::remove(out.c_str());
}

}  // namespace
}  // namespace pivot::mcap
