#include "pivot/mcap/writer.h"

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "bytes.h"
#include "pivot/mcap/crc32.h"

namespace pivot::mcap {

using internal::Encoder;
using internal::PutU16;
using internal::PutU32;
using internal::PutU64;

namespace {
constexpr size_t kMessageOverhead = 1 + 8 + 2 + 4 + 8 + 8;  // opcode, length, fixed fields
constexpr size_t kChunkHeaderSize = 1 + 8 + 8 + 8 + 8 + 4 + 4 + 8;  // compression "" only
}  // namespace

bool WriterOptions::IsValid(std::string* why) const {
  std::string reason;
  if (chunk_size == 0) {
    reason = "chunk_size must be > 0";
  } else if (chunk_size > (UINT64_C(1) << 32)) {
    reason = "chunk_size must be <= 4 GiB (got " + std::to_string(chunk_size) + ")";
  } else if (!compression.empty()) {
    reason = "compression '" + compression + "' is not supported (only \"\", none)";
  }
  if (why) *why = reason;
  return reason.empty();
}

// ---- Buffer ----

Writer::Buffer::~Buffer() { std::free(data_); }

void Writer::Buffer::Reserve(size_t n) {
  if (n <= capacity_) return;
  auto* p = static_cast<uint8_t*>(std::realloc(data_, n));
  if (!p) throw std::bad_alloc();
  data_ = p;
  capacity_ = n;
}

uint8_t* Writer::Buffer::Extend(size_t n) {
  if (size_ + n > capacity_) Reserve(std::max(size_ + n, capacity_ * 2));
  uint8_t* p = data_ + size_;
  size_ += n;
  return p;
}

// ---- Writer ----

Writer::Writer(const std::string& path, const WriterOptions& options)
    : path_(path), options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw Error(path_, 0, "invalid WriterOptions: " + why);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(path_, 0, std::string("cannot create file: ") + std::strerror(errno));
  channel_state_.resize(65536);
  schema_used_.assign(65536, false);
  // A message that would overflow the chunk closes it right after being added, so the buffer
  // needs chunk_size plus one message; reserve the common case up front.
  chunk_.Reserve(size_t(std::min<uint64_t>(options_.chunk_size, 1u << 20)) + 64 * 1024);
  scratch_.Reserve(64 * 1024);

  std::vector<uint8_t> head;
  Encoder e(&head);
  e.Raw(kMagic, sizeof(kMagic));
  const size_t at = e.BeginRecord(Opcode::kHeader);
  e.Str(options_.profile);
  e.Str(options_.library);
  e.EndRecord(at);
  WriteToFile(head.data(), head.size());
}

Writer::~Writer() {
  try {
    Close();
  } catch (...) {
    // Destructors must not throw; Close() explicitly to see the error.
  }
  if (fd_ >= 0) ::close(fd_);
}

void Writer::Fail(const std::string& problem) const { throw Error(path_, file_offset_, problem); }

void Writer::CheckOpen(const char* what) const {
  if (fd_ < 0) Fail(std::string(what) + ": writer is closed");
}

void Writer::WriteToFile(const void* data, size_t size) {
  WriteToFile2(data, size, nullptr, 0, nullptr, 0);
}

// One writev() for a whole chunk (header, records, indexes) so the kernel gets it at once.
void Writer::WriteToFile2(const void* a, size_t na, const void* b, size_t nb, const void* c,
                          size_t nc) {
  iovec iov[3] = {{const_cast<void*>(a), na}, {const_cast<void*>(b), nb},
                  {const_cast<void*>(c), nc}};
  data_crc_ = Crc32Update(data_crc_, a, na);
  if (nb) data_crc_ = Crc32Update(data_crc_, b, nb);
  if (nc) data_crc_ = Crc32Update(data_crc_, c, nc);
  int first = 0;
  while (first < 3) {
    if (iov[first].iov_len == 0) {
      ++first;
      continue;
    }
    const ssize_t w = ::writev(fd_, iov + first, 3 - first);
    if (w < 0) {
      if (errno == EINTR) continue;
      const std::string err = std::strerror(errno);
      ::close(fd_);
      fd_ = -1;
      Fail("write failed (" + err + "); writer closed");
    }
    file_offset_ += uint64_t(w);
    size_t left = size_t(w);
    while (first < 3 && left >= iov[first].iov_len) {
      left -= iov[first].iov_len;
      iov[first].iov_len = 0;
      ++first;
    }
    if (first < 3) {
      iov[first].iov_base = static_cast<uint8_t*>(iov[first].iov_base) + left;
      iov[first].iov_len -= left;
    }
  }
}

uint16_t Writer::AddSchema(std::string_view name, std::string_view encoding,
                           std::string_view data) {
  CheckOpen("AddSchema");
  for (const Schema& s : schemas_) {
    if (s.name == name && s.encoding == encoding && s.data == data) return s.id;
  }
  while (next_schema_id_ != 0 && schema_used_[next_schema_id_]) ++next_schema_id_;
  if (next_schema_id_ == 0) Fail("AddSchema: all 65535 schema ids are used");
  Schema s{next_schema_id_, std::string(name), std::string(encoding), std::string(data)};
  AddSchema(s);
  return s.id;
}

void Writer::AddSchema(const Schema& schema) {
  CheckOpen("AddSchema");
  if (schema.id == 0) Fail("AddSchema: schema id 0 is reserved");
  if (schema_used_[schema.id]) Fail("AddSchema: schema id " + std::to_string(schema.id) + " is already used");
  if (schema.data.size() > UINT32_MAX) Fail("AddSchema: schema data over 4 GiB");
  std::vector<uint8_t> rec;
  Encoder e(&rec);
  const size_t at = e.BeginRecord(Opcode::kSchema);
  e.U16(schema.id);
  e.Str(schema.name);
  e.Str(schema.encoding);
  e.Str(schema.data);
  e.EndRecord(at);
  WriteToFile(rec.data(), rec.size());
  schema_used_[schema.id] = true;
  schemas_.push_back(schema);
  ++stats_.schema_count;
}

uint16_t Writer::AddChannel(uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding, const KeyValueMap& metadata) {
  CheckOpen("AddChannel");
  while (next_channel_id_ < 65536 && channel_state_[next_channel_id_].used) ++next_channel_id_;
  if (next_channel_id_ >= 65536) Fail("AddChannel: all 65536 channel ids are used");
  Channel c{uint16_t(next_channel_id_), schema_id, std::string(topic),
            std::string(message_encoding), metadata};
  AddChannel(c);
  return c.id;
}

void Writer::AddChannel(const Channel& channel) {
  CheckOpen("AddChannel");
  if (channel_state_[channel.id].used) {
    Fail("AddChannel: channel id " + std::to_string(channel.id) + " is already used");
  }
  if (channel.schema_id != 0 && !schema_used_[channel.schema_id]) {
    Fail("AddChannel: topic '" + channel.topic + "' refers to unknown schema id " +
         std::to_string(channel.schema_id));
  }
  std::vector<uint8_t> rec;
  Encoder e(&rec);
  const size_t at = e.BeginRecord(Opcode::kChannel);
  e.U16(channel.id);
  e.U16(channel.schema_id);
  e.Str(channel.topic);
  e.Str(channel.message_encoding);
  e.StrMap(channel.metadata);
  e.EndRecord(at);
  WriteToFile(rec.data(), rec.size());
  channel_state_[channel.id].used = true;
  channels_.push_back(channel);
  ++stats_.channel_count;
}

void Writer::WriteMetadata(const Metadata& metadata) {
  CheckOpen("WriteMetadata");
  std::vector<uint8_t> rec;
  Encoder e(&rec);
  const size_t at = e.BeginRecord(Opcode::kMetadata);
  e.Str(metadata.name);
  e.StrMap(metadata.metadata);
  e.EndRecord(at);
  metadata_index_.push_back({file_offset_, rec.size(), metadata.name});
  WriteToFile(rec.data(), rec.size());
  ++stats_.metadata_count;
}

void Writer::Write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time,
                   const void* data, size_t size) {
  Write(channel_id, channel_state_[channel_id].next_sequence, log_time, publish_time, data, size);
}

void Writer::Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                   uint64_t publish_time, const void* data, size_t size) {
  if (fd_ < 0) CheckOpen("Write");
  ChannelState& st = channel_state_[channel_id];
  if (!st.used) Fail("Write: unknown channel id " + std::to_string(channel_id));
  const uint64_t offset = chunk_.size();
  uint8_t* p = chunk_.Extend(kMessageOverhead + size);
  p[0] = uint8_t(Opcode::kMessage);
  PutU64(p + 1, kMessageOverhead - 9 + size);
  PutU16(p + 9, channel_id);
  PutU32(p + 11, sequence);
  PutU64(p + 15, log_time);
  PutU64(p + 23, publish_time);
  if (size) std::memcpy(p + kMessageOverhead, data, size);

  st.index.push_back(log_time);
  st.index.push_back(offset);
  if (!st.in_chunk) {
    st.in_chunk = true;
    chunk_channels_.push_back(channel_id);
  }
  st.next_sequence = sequence + 1;
  ++st.message_count;
  if (!chunk_has_messages_) {
    chunk_has_messages_ = true;
    chunk_start_time_ = chunk_end_time_ = log_time;
  } else {
    chunk_start_time_ = std::min(chunk_start_time_, log_time);
    chunk_end_time_ = std::max(chunk_end_time_, log_time);
  }
  if (stats_.message_count == 0) {
    stats_.message_start_time = stats_.message_end_time = log_time;
  } else {
    stats_.message_start_time = std::min(stats_.message_start_time, log_time);
    stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  }
  ++stats_.message_count;

  if (chunk_.size() >= options_.chunk_size ||
      (options_.max_chunk_duration_ns > 0 &&
       chunk_end_time_ - chunk_start_time_ >= options_.max_chunk_duration_ns)) {
    FlushChunk();
  }
}

void Writer::FlushChunk() {
  CheckOpen("FlushChunk");
  if (chunk_.size() == 0) return;
  const uint64_t records_size = chunk_.size();
  const uint32_t crc = Crc32(chunk_.data(), records_size);
  uint8_t head[kChunkHeaderSize];
  head[0] = uint8_t(Opcode::kChunk);
  PutU64(head + 1, kChunkHeaderSize - 9 + records_size);
  PutU64(head + 9, chunk_has_messages_ ? chunk_start_time_ : 0);
  PutU64(head + 17, chunk_has_messages_ ? chunk_end_time_ : 0);
  PutU64(head + 25, records_size);
  PutU32(head + 33, crc);
  PutU32(head + 37, 0);  // compression "" (none)
  PutU64(head + 41, records_size);

  const uint64_t chunk_offset = file_offset_;
  const uint64_t chunk_length = kChunkHeaderSize + records_size;
  ChunkIndexEntry entry{chunk_has_messages_ ? chunk_start_time_ : 0,
                        chunk_has_messages_ ? chunk_end_time_ : 0,
                        chunk_offset,
                        chunk_length,
                        0,
                        records_size,
                        {}};
  // Message indexes follow the chunk, in channel-id order.
  std::sort(chunk_channels_.begin(), chunk_channels_.end());
  entry.index_offsets.reserve(chunk_channels_.size());
  scratch_.Clear();
  for (uint16_t id : chunk_channels_) {
    ChannelState& st = channel_state_[id];
    const size_t array_bytes = st.index.size() * 8;
    entry.index_offsets.emplace_back(id, chunk_offset + chunk_length + scratch_.size());
    uint8_t* p = scratch_.Extend(1 + 8 + 2 + 4 + array_bytes);
    p[0] = uint8_t(Opcode::kMessageIndex);
    PutU64(p + 1, 2 + 4 + array_bytes);
    PutU16(p + 9, id);
    PutU32(p + 11, uint32_t(array_bytes));
    uint8_t* q = p + 15;
    for (uint64_t v : st.index) {
      PutU64(q, v);
      q += 8;
    }
    st.index.clear();
    st.in_chunk = false;
  }
  chunk_channels_.clear();
  entry.index_length = scratch_.size();

  WriteToFile2(head, sizeof(head), chunk_.data(), records_size, scratch_.data(), scratch_.size());
  if (options_.sync == WriterOptions::Sync::kFdatasync && ::fdatasync(fd_) != 0) {
    Fail(std::string("fdatasync failed: ") + std::strerror(errno));
  }
  chunk_index_.push_back(std::move(entry));
  ++stats_.chunk_count;
  chunk_.Clear();
  chunk_has_messages_ = false;
}

void Writer::Close() {
  if (fd_ < 0) return;
  FlushChunk();

  uint8_t data_end[13];
  data_end[0] = uint8_t(Opcode::kDataEnd);
  PutU64(data_end + 1, 4);
  PutU32(data_end + 9, data_crc_);
  WriteToFile(data_end, sizeof(data_end));

  const uint64_t summary_start = file_offset_;
  std::vector<uint8_t> sum;
  Encoder e(&sum);
  struct Group {
    Opcode op;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Opcode op, size_t begin) {
    if (sum.size() > begin) groups.push_back({op, summary_start + begin, sum.size() - begin});
  };

  size_t begin = sum.size();
  for (const Schema& s : schemas_) {
    const size_t at = e.BeginRecord(Opcode::kSchema);
    e.U16(s.id);
    e.Str(s.name);
    e.Str(s.encoding);
    e.Str(s.data);
    e.EndRecord(at);
  }
  group(Opcode::kSchema, begin);

  begin = sum.size();
  for (const Channel& c : channels_) {
    const size_t at = e.BeginRecord(Opcode::kChannel);
    e.U16(c.id);
    e.U16(c.schema_id);
    e.Str(c.topic);
    e.Str(c.message_encoding);
    e.StrMap(c.metadata);
    e.EndRecord(at);
  }
  group(Opcode::kChannel, begin);

  begin = sum.size();
  for (const ChunkIndexEntry& ci : chunk_index_) {
    const size_t at = e.BeginRecord(Opcode::kChunkIndex);
    e.U64(ci.start_time);
    e.U64(ci.end_time);
    e.U64(ci.offset);
    e.U64(ci.length);
    const size_t map_at = e.Begin32();
    for (const auto& [id, off] : ci.index_offsets) {
      e.U16(id);
      e.U64(off);
    }
    e.End32(map_at);
    e.U64(ci.index_length);
    e.Str("");
    e.U64(ci.records_size);  // compressed_size == uncompressed_size without compression
    e.U64(ci.records_size);
    e.EndRecord(at);
  }
  group(Opcode::kChunkIndex, begin);

  begin = sum.size();
  for (const MetadataIndexEntry& mi : metadata_index_) {
    const size_t at = e.BeginRecord(Opcode::kMetadataIndex);
    e.U64(mi.offset);
    e.U64(mi.length);
    e.Str(mi.name);
    e.EndRecord(at);
  }
  group(Opcode::kMetadataIndex, begin);

  begin = sum.size();
  const Statistics& st = statistics();
  {
    const size_t at = e.BeginRecord(Opcode::kStatistics);
    e.U64(st.message_count);
    e.U16(st.schema_count);
    e.U32(st.channel_count);
    e.U32(st.attachment_count);
    e.U32(st.metadata_count);
    e.U32(st.chunk_count);
    e.U64(st.message_start_time);
    e.U64(st.message_end_time);
    const size_t map_at = e.Begin32();
    for (const auto& [id, n] : st.channel_message_counts) {
      e.U16(id);
      e.U64(n);
    }
    e.End32(map_at);
    e.EndRecord(at);
  }
  group(Opcode::kStatistics, begin);

  const uint64_t summary_offset_start = summary_start + sum.size();
  for (const Group& g : groups) {
    const size_t at = e.BeginRecord(Opcode::kSummaryOffset);
    e.U8(uint8_t(g.op));
    e.U64(g.start);
    e.U64(g.length);
    e.EndRecord(at);
  }
  e.U8(uint8_t(Opcode::kFooter));
  e.U64(20);
  e.U64(summary_start);
  e.U64(summary_offset_start);
  // The summary CRC covers the summary and summary offset sections and the footer up to and
  // including summary_offset_start.
  e.U32(Crc32(sum.data(), sum.size()));
  e.Raw(kMagic, sizeof(kMagic));
  WriteToFile(sum.data(), sum.size());
  if (options_.sync == WriterOptions::Sync::kFdatasync && ::fdatasync(fd_) != 0) {
    Fail(std::string("fdatasync failed: ") + std::strerror(errno));
  }
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) Fail(std::string("close failed: ") + std::strerror(errno));
}

const Statistics& Writer::statistics() const {
  stats_.channel_message_counts.clear();
  for (const Channel& c : channels_) {
    const uint64_t n = channel_state_[c.id].message_count;
    stats_.channel_message_counts[c.id] = n;
  }
  return stats_;
}

}  // namespace pivot::mcap
