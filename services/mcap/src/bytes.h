#pragma once
// Little-endian encoding and bounds-checked decoding of MCAP fields (internal).
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "pivot/mcap/types.h"

namespace pivot::mcap::internal {

inline void PutU16(uint8_t* p, uint16_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
}
inline void PutU32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i));
}
inline void PutU64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = uint8_t(v >> (8 * i));
}
inline uint16_t GetU16(const uint8_t* p) { return uint16_t(p[0] | (p[1] << 8)); }
inline uint32_t GetU32(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}
inline uint64_t GetU64(const uint8_t* p) {
  return uint64_t(GetU32(p)) | (uint64_t(GetU32(p + 4)) << 32);
}

// Serializes records into a std::vector (used for the rare records: header, schema, summary).
class Encoder {
 public:
  explicit Encoder(std::vector<uint8_t>* out) : out_(out) {}
  void U8(uint8_t v) { out_->push_back(v); }
  void U16(uint16_t v) { PutU16(Grow(2), v); }
  void U32(uint32_t v) { PutU32(Grow(4), v); }
  void U64(uint64_t v) { PutU64(Grow(8), v); }
  void Raw(const void* d, size_t n) {
    if (n) std::memcpy(Grow(n), d, n);
  }
  void Str(std::string_view s) {
    U32(uint32_t(s.size()));
    Raw(s.data(), s.size());
  }
  void StrMap(const KeyValueMap& m) {
    const size_t at = Begin32();
    for (const auto& [k, v] : m) {
      Str(k);
      Str(v);
    }
    End32(at);
  }
  // Record framing: BeginRecord writes opcode + placeholder length; EndRecord patches it.
  size_t BeginRecord(Opcode op) {
    U8(uint8_t(op));
    const size_t at = out_->size();
    U64(0);
    return at;
  }
  void EndRecord(size_t at) { PutU64(out_->data() + at, out_->size() - at - 8); }
  size_t Begin32() {
    const size_t at = out_->size();
    U32(0);
    return at;
  }
  void End32(size_t at) { PutU32(out_->data() + at, uint32_t(out_->size() - at - 4)); }

 private:
  uint8_t* Grow(size_t n) {
    out_->resize(out_->size() + n);
    return out_->data() + out_->size() - n;
  }
  std::vector<uint8_t>* out_;
};

// Reads fields from a byte range; every read is bounds-checked and throws Error naming the
// file, the absolute offset and what was being read.
class Decoder {
 public:
  Decoder(const std::string& file, uint64_t base_offset, const uint8_t* data, size_t size,
          const char* what)
      : file_(file), base_(base_offset), p_(data), n_(size), what_(what) {}
  size_t pos() const { return pos_; }
  size_t remaining() const { return n_ - pos_; }
  uint64_t offset() const { return base_ + pos_; }
  uint8_t U8(const char* field) { return *Take(1, field); }
  uint16_t U16(const char* field) { return GetU16(Take(2, field)); }
  uint32_t U32(const char* field) { return GetU32(Take(4, field)); }
  uint64_t U64(const char* field) { return GetU64(Take(8, field)); }
  const uint8_t* Take(size_t k, const char* field) {
    if (k > n_ - pos_) {
      throw Error(file_, base_ + pos_,
                  std::string(what_) + " record: field '" + field + "' needs " +
                      std::to_string(k) + " bytes, only " + std::to_string(n_ - pos_) +
                      " left in the record");
    }
    const uint8_t* r = p_ + pos_;
    pos_ += k;
    return r;
  }
  std::string Str(const char* field) {
    const uint32_t len = U32(field);
    const uint8_t* d = Take(len, field);
    return std::string(reinterpret_cast<const char*>(d), len);
  }
  // A uint32-length-prefixed sub-range (arrays and maps).
  Decoder Sub32(const char* field) {
    const uint32_t len = U32(field);
    const uint64_t at = offset();
    const uint8_t* d = Take(len, field);
    return Decoder(file_, at, d, len, what_);
  }
  KeyValueMap StrMap(const char* field) {
    Decoder sub = Sub32(field);
    KeyValueMap m;
    while (sub.remaining() > 0) {
      std::string k = sub.Str(field);
      m[std::move(k)] = sub.Str(field);
    }
    return m;
  }
  std::map<uint16_t, uint64_t> U16U64Map(const char* field) {
    Decoder sub = Sub32(field);
    std::map<uint16_t, uint64_t> m;
    while (sub.remaining() > 0) {
      const uint16_t k = sub.U16(field);
      m[k] = sub.U64(field);
    }
    return m;
  }

 private:
  const std::string& file_;
  uint64_t base_;
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
  const char* what_;
};

// Shared parsers of the records both Reader and Recover need. `base` is the file offset of the
// record content.
Schema ParseSchema(const std::string& file, uint64_t base, const uint8_t* d, size_t n);
Channel ParseChannel(const std::string& file, uint64_t base, const uint8_t* d, size_t n);
Metadata ParseMetadata(const std::string& file, uint64_t base, const uint8_t* d, size_t n);
Header ParseHeader(const std::string& file, uint64_t base, const uint8_t* d, size_t n);

struct ChunkHeader {
  uint64_t start_time, end_time, uncompressed_size;
  uint32_t crc;
  std::string compression;
  const uint8_t* records;
  uint64_t records_size;
  uint64_t records_offset;  // file offset of records[0]
};
ChunkHeader ParseChunk(const std::string& file, uint64_t base, const uint8_t* d, size_t n);

struct MessageHeader {
  uint16_t channel_id;
  uint32_t sequence;
  uint64_t log_time, publish_time;
  const uint8_t* data;
  size_t size;
};
MessageHeader ParseMessage(const std::string& file, uint64_t base, const uint8_t* d, size_t n);

const char* OpcodeName(uint8_t op);

}  // namespace pivot::mcap::internal
