#pragma once
// Helpers shared by the mcap tests.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "pivot/mcap/reader.h"

namespace pivot::mcap::test {

inline std::string TempPath(const std::string& name) {
  return "/tmp/pivot_mcap_test_" + std::to_string(::getpid()) + "_" + name + ".mcap";
}

inline std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), {});
}

// Removes the file first: rewriting a file in place with O_TRUNC makes ext4 flush it to disk
// on close (auto_da_alloc), which makes loops over thousands of files slow.
inline void WriteBytes(const std::string& path, const uint8_t* data, size_t n) {
  std::remove(path.c_str());
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), std::streamsize(n));
}

inline uint64_t U64At(const std::vector<uint8_t>& b, size_t at) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b.at(at + size_t(i));
  return v;
}
inline uint32_t U32At(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | b.at(at + size_t(i));
  return v;
}
inline uint16_t U16At(const std::vector<uint8_t>& b, size_t at) {
  return uint16_t(b.at(at) | (b.at(at + 1) << 8));
}

struct ReadMessage {
  std::string topic;
  uint32_t sequence;
  uint64_t log_time, publish_time;
  std::string data;
};

inline std::vector<ReadMessage> ReadAll(const Reader& r, const ReadFilter& filter = {}) {
  std::vector<ReadMessage> out;
  MessageCursor c = r.Messages(filter);
  MessageView m;
  while (c.Next(&m)) {
    out.push_back({m.channel->topic, m.sequence, m.log_time, m.publish_time,
                   std::string(reinterpret_cast<const char*>(m.data), m.size)});
  }
  return out;
}

}  // namespace pivot::mcap::test
