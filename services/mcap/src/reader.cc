#include "pivot/mcap/reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "bytes.h"
#include "pivot/mcap/crc32.h"

namespace pivot::mcap {

using internal::Decoder;
using internal::GetU16;
using internal::GetU64;

namespace {

constexpr uint64_t kRecordHeader = 9;  // opcode + uint64 length
constexpr uint64_t kFooterRecord = kRecordHeader + 20;

std::string Hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%08x", v);
  return buf;
}

std::string OpName(uint8_t op) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "0x%02x", op);
  return std::string(internal::OpcodeName(op)) + " (opcode " + buf + ")";
}

}  // namespace

Reader::Reader(const std::string& path, const ReaderOptions& options)
    : path_(path), options_(options) {
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw Error(path_, 0, std::string("cannot open: ") + std::strerror(errno));
  try {
    struct stat st {};
    if (::fstat(fd_, &st) != 0) throw Error(path_, 0, std::string("fstat: ") + std::strerror(errno));
    if (!S_ISREG(st.st_mode)) throw Error(path_, 0, "not a regular file");
    file_size_ = uint64_t(st.st_size);
    if (file_size_ == 0) throw Error(path_, 0, "empty file (0 bytes): not an MCAP file");

    uint8_t magic[8] = {};
    const size_t n = size_t(std::min<uint64_t>(8, file_size_));
    ReadAt(0, magic, n);
    if (std::memcmp(magic, kMagic, n) != 0) {
      throw Error(path_, 0, "not an MCAP file: the first bytes are not the MCAP magic "
                            "89 4D 43 41 50 30 0D 0A");
    }
    if (n < 8) throw Error(path_, n, "truncated: the file ends inside the leading magic");
    if (file_size_ < 8 + kRecordHeader) {
      throw Error(path_, 8, "truncated: the file ends before the Header record");
    }
    uint8_t rh[kRecordHeader];
    ReadAt(8, rh, kRecordHeader);
    if (rh[0] != uint8_t(Opcode::kHeader)) {
      throw Error(path_, 8, "the first record is " + OpName(rh[0]) + ", expected Header");
    }
    const uint64_t hlen = GetU64(rh + 1);
    if (hlen > file_size_ - 8 - kRecordHeader) {
      throw Error(path_, 8, "truncated: Header record of " + std::to_string(hlen) +
                                " bytes runs past the end of the file");
    }
    std::vector<uint8_t> hb(hlen);
    ReadAt(8 + kRecordHeader, hb.data(), hb.size());
    header_ = internal::ParseHeader(path_, 8 + kRecordHeader, hb.data(), hb.size());

    // Footer and trailing magic?
    bool has_footer = false;
    if (file_size_ >= 8 + kRecordHeader + hlen + kFooterRecord + 8) {
      uint8_t tail[kFooterRecord + 8];
      ReadAt(file_size_ - sizeof(tail), tail, sizeof(tail));
      has_footer = std::memcmp(tail + kFooterRecord, kMagic, 8) == 0 &&
                   tail[0] == uint8_t(Opcode::kFooter) && GetU64(tail + 1) == 20;
    }
    if (has_footer && ReadSummary()) {
      has_summary_ = true;
    } else {
      Scan();
      if (!has_footer) {
        truncated_ = true;
        if (!options_.allow_truncated) {
          throw Error(path_, truncated_at_,
                      "truncated or unfinished file: no Footer and trailing magic (the writer "
                      "was probably killed); records are complete up to this offset of " +
                          std::to_string(file_size_) +
                          " bytes. Open with allow_truncated or repair with Recover()");
        }
      }
    }
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

Reader::~Reader() {
  if (fd_ >= 0) ::close(fd_);
}

void Reader::ReadAt(uint64_t offset, void* out, size_t size) const {
  auto* p = static_cast<uint8_t*>(out);
  while (size > 0) {
    const ssize_t r = ::pread(fd_, p, size, off_t(offset));
    if (r < 0) {
      if (errno == EINTR) continue;
      throw Error(path_, offset, std::string("read failed: ") + std::strerror(errno));
    }
    if (r == 0) throw Error(path_, offset, "unexpected end of file (file shrank while reading?)");
    p += r;
    offset += uint64_t(r);
    size -= size_t(r);
  }
}

void Reader::AddSchemaRecord(Schema s, uint64_t) {
  if (s.id == 0) return;  // invalid per spec; ignored
  schemas_.emplace(s.id, std::move(s));  // duplicates must be identical: first wins
}

void Reader::AddChannelRecord(Channel c, uint64_t) { channels_.emplace(c.id, std::move(c)); }

const Channel* Reader::FindChannel(const std::string& topic) const {
  for (const auto& [id, c] : channels_) {
    if (c.topic == topic) return &c;
  }
  return nullptr;
}

void Reader::VerifyDataSectionCrc(uint64_t data_end_offset, uint32_t expected) const {
  if (expected == 0) return;  // not available
  std::vector<uint8_t> buf(1 << 20);
  uint32_t crc = 0;
  for (uint64_t off = 0; off < data_end_offset;) {
    const size_t n = size_t(std::min<uint64_t>(buf.size(), data_end_offset - off));
    ReadAt(off, buf.data(), n);
    crc = Crc32Update(crc, buf.data(), n);
    off += n;
  }
  if (crc != expected) {
    throw Error(path_, data_end_offset,
                "data section CRC mismatch: DataEnd says " + Hex(expected) + ", data has " +
                    Hex(crc));
  }
}

// Returns false if the summary cannot serve as an index (then the caller scans).
bool Reader::ReadSummary() {
  const uint64_t footer_off = file_size_ - 8 - kFooterRecord;
  uint8_t f[20];
  ReadAt(footer_off + kRecordHeader, f, sizeof(f));
  const uint64_t summary_start = GetU64(f);
  const uint64_t summary_offset_start = GetU64(f + 8);
  const uint32_t summary_crc = internal::GetU32(f + 16);
  if (summary_start == 0) return false;  // no summary: scan
  if (summary_start < 8 || summary_start > footer_off) {
    throw Error(path_, footer_off, "Footer: summary_start " + std::to_string(summary_start) +
                                       " is outside the file");
  }
  if (summary_offset_start != 0 &&
      (summary_offset_start < summary_start || summary_offset_start > footer_off)) {
    throw Error(path_, footer_off, "Footer: summary_offset_start " +
                                       std::to_string(summary_offset_start) +
                                       " is outside the summary");
  }
  // Summary, summary offsets and the footer up to summary_crc.
  std::vector<uint8_t> sum(footer_off + kRecordHeader + 16 - summary_start);
  ReadAt(summary_start, sum.data(), sum.size());
  if (options_.verify_crcs && summary_crc != 0) {
    const uint32_t crc = Crc32(sum.data(), sum.size());
    if (crc != summary_crc) {
      throw Error(path_, summary_start, "summary CRC mismatch: Footer says " + Hex(summary_crc) +
                                            ", summary has " + Hex(crc));
    }
  }
  const uint64_t end = footer_off - summary_start;  // records end where the footer starts
  bool have_stats = false;
  std::vector<std::pair<uint64_t, uint64_t>> metadata_at;
  uint32_t attachments = 0;
  for (uint64_t pos = 0; pos < end;) {
    const uint64_t abs = summary_start + pos;
    if (end - pos < kRecordHeader) {
      throw Error(path_, abs, "summary: record header runs into the Footer");
    }
    const uint8_t op = sum[pos];
    const uint64_t len = GetU64(&sum[pos + 1]);
    if (len > end - pos - kRecordHeader) {
      throw Error(path_, abs, "summary: " + OpName(op) + " record of " + std::to_string(len) +
                                  " bytes runs into the Footer");
    }
    const uint8_t* d = &sum[pos + kRecordHeader];
    const uint64_t base = abs + kRecordHeader;
    switch (Opcode(op)) {
      case Opcode::kSchema:
        AddSchemaRecord(internal::ParseSchema(path_, base, d, len), abs);
        break;
      case Opcode::kChannel:
        AddChannelRecord(internal::ParseChannel(path_, base, d, len), abs);
        break;
      case Opcode::kChunkIndex: {
        Decoder r(path_, base, d, len, "ChunkIndex");
        Block b{};
        b.start_time = r.U64("message_start_time");
        b.end_time = r.U64("message_end_time");
        b.offset = r.U64("chunk_start_offset");
        b.length = r.U64("chunk_length");
        b.is_chunk = true;
        if (b.offset < 8 || b.length < kRecordHeader || b.offset > file_size_ ||
            b.length > file_size_ - b.offset) {
          throw Error(path_, abs, "ChunkIndex: chunk at offset " + std::to_string(b.offset) +
                                      " length " + std::to_string(b.length) +
                                      " is outside the file");
        }
        blocks_.push_back(b);
        break;
      }
      case Opcode::kStatistics: {
        Decoder r(path_, base, d, len, "Statistics");
        stats_.message_count = r.U64("message_count");
        stats_.schema_count = r.U16("schema_count");
        stats_.channel_count = r.U32("channel_count");
        stats_.attachment_count = r.U32("attachment_count");
        stats_.metadata_count = r.U32("metadata_count");
        stats_.chunk_count = r.U32("chunk_count");
        stats_.message_start_time = r.U64("message_start_time");
        stats_.message_end_time = r.U64("message_end_time");
        stats_.channel_message_counts = r.U16U64Map("channel_message_counts");
        have_stats = true;
        break;
      }
      case Opcode::kMetadataIndex: {
        Decoder r(path_, base, d, len, "MetadataIndex");
        const uint64_t off = r.U64("offset");
        const uint64_t mlen = r.U64("length");
        if (off < 8 || mlen < kRecordHeader || off > file_size_ || mlen > file_size_ - off) {
          throw Error(path_, abs, "MetadataIndex: record at offset " + std::to_string(off) +
                                      " is outside the file");
        }
        metadata_at.emplace_back(off, mlen);
        break;
      }
      case Opcode::kAttachmentIndex:
        ++attachments;
        break;
      default:
        break;  // SummaryOffset, unknown opcodes: skipped
    }
    pos += kRecordHeader + len;
  }

  for (const auto& [off, mlen] : metadata_at) {
    std::vector<uint8_t> rec(mlen);
    ReadAt(off, rec.data(), rec.size());
    if (rec[0] != uint8_t(Opcode::kMetadata) || GetU64(&rec[1]) != mlen - kRecordHeader) {
      throw Error(path_, off, "MetadataIndex points at " + OpName(rec[0]) +
                                  ", not a Metadata record of the indexed length");
    }
    metadata_.push_back(
        internal::ParseMetadata(path_, off + kRecordHeader, rec.data() + kRecordHeader,
                                rec.size() - kRecordHeader));
  }

  if (have_stats && stats_.message_count > 0 && blocks_.empty()) {
    // A summary without chunk indexes (e.g. unchunked messages) cannot locate messages.
    blocks_.clear();
    schemas_.clear();
    channels_.clear();
    metadata_.clear();
    stats_ = Statistics{};
    return false;
  }
  std::sort(blocks_.begin(), blocks_.end(), [](const Block& a, const Block& b) {
    return a.start_time != b.start_time ? a.start_time < b.start_time : a.offset < b.offset;
  });

  // The data section must end with DataEnd right before the summary (spec "Data Section").
  uint8_t de[13] = {};
  if (summary_start >= 8 + 13) ReadAt(summary_start - 13, de, sizeof(de));
  if (de[0] != uint8_t(Opcode::kDataEnd) || GetU64(de + 1) != 4) {
    throw Error(path_, summary_start, "the summary does not follow a DataEnd record");
  }
  if (options_.verify_data_section_crc) {
    VerifyDataSectionCrc(summary_start - 13, internal::GetU32(de + 9));
  }

  if (!have_stats) {
    // Count by reading every chunk.
    stats_ = Statistics{};
    stats_.schema_count = uint16_t(schemas_.size());
    stats_.channel_count = uint32_t(channels_.size());
    stats_.metadata_count = uint32_t(metadata_.size());
    stats_.attachment_count = attachments;
    stats_.chunk_count = uint32_t(blocks_.size());
    for (const auto& [id, c] : channels_) stats_.channel_message_counts[id] = 0;
    MessageCursor cur = Messages();
    MessageView m;
    while (cur.Next(&m)) {
      if (stats_.message_count++ == 0) stats_.message_start_time = m.log_time;
      stats_.message_end_time = m.log_time;  // log-time order
      ++stats_.channel_message_counts[m.channel->id];
    }
  }
  return true;
}

void Reader::Scan() {
  uint8_t rh[kRecordHeader];
  ReadAt(8 + 1, rh, 8);
  uint64_t off = 8 + kRecordHeader + GetU64(rh);  // after the Header
  truncated_at_ = off;
  std::vector<uint8_t> body;
  bool first_message = true;
  auto note_message = [&](uint16_t channel, uint64_t t) {
    if (first_message) {
      stats_.message_start_time = stats_.message_end_time = t;
      first_message = false;
    }
    stats_.message_start_time = std::min(stats_.message_start_time, t);
    stats_.message_end_time = std::max(stats_.message_end_time, t);
    ++stats_.message_count;
    ++stats_.channel_message_counts[channel];
  };
  while (off < file_size_) {
    if (file_size_ - off < kRecordHeader) break;
    ReadAt(off, rh, kRecordHeader);
    const uint8_t op = rh[0];
    const uint64_t len = GetU64(rh + 1);
    if (len > file_size_ - off - kRecordHeader) break;  // cut off
    const uint64_t base = off + kRecordHeader;
    const Opcode code = Opcode(op);
    if (code == Opcode::kFooter) break;
    const bool needs_body = code == Opcode::kSchema || code == Opcode::kChannel ||
                            code == Opcode::kMetadata || code == Opcode::kMessage ||
                            code == Opcode::kChunk || code == Opcode::kDataEnd;
    if (needs_body) {
      body.resize(len);
      ReadAt(base, body.data(), body.size());
    }
    bool data_end = false;
    switch (code) {
      case Opcode::kSchema:
        AddSchemaRecord(internal::ParseSchema(path_, base, body.data(), len), off);
        break;
      case Opcode::kChannel:
        AddChannelRecord(internal::ParseChannel(path_, base, body.data(), len), off);
        break;
      case Opcode::kMetadata:
        metadata_.push_back(internal::ParseMetadata(path_, base, body.data(), len));
        break;
      case Opcode::kAttachment:
        ++stats_.attachment_count;
        break;
      case Opcode::kMessage: {
        const auto m = internal::ParseMessage(path_, base, body.data(), len);
        blocks_.push_back({m.log_time, m.log_time, off, kRecordHeader + len, false});
        note_message(m.channel_id, m.log_time);
        break;
      }
      case Opcode::kChunk: {
        const auto c = internal::ParseChunk(path_, base, body.data(), len);
        if (!c.compression.empty()) {
          throw Error(path_, off, "Chunk compressed with '" + c.compression +
                                      "': not supported (only uncompressed chunks)");
        }
        if (options_.verify_crcs && c.crc != 0) {
          const uint32_t crc = Crc32(c.records, c.records_size);
          if (crc != c.crc) {
            throw Error(path_, off, "Chunk CRC mismatch: record says " + Hex(c.crc) +
                                        ", records have " + Hex(crc));
          }
        }
        for (uint64_t p = 0; p < c.records_size;) {
          const uint64_t rabs = c.records_offset + p;
          if (c.records_size - p < kRecordHeader) {
            throw Error(path_, rabs, "Chunk: record header cut off at the end of the chunk");
          }
          const uint8_t iop = c.records[p];
          const uint64_t ilen = GetU64(c.records + p + 1);
          if (ilen > c.records_size - p - kRecordHeader) {
            throw Error(path_, rabs, "Chunk: " + OpName(iop) + " record of " +
                                         std::to_string(ilen) + " bytes runs past the chunk");
          }
          const uint8_t* d = c.records + p + kRecordHeader;
          if (iop == uint8_t(Opcode::kSchema)) {
            AddSchemaRecord(internal::ParseSchema(path_, rabs + kRecordHeader, d, ilen), rabs);
          } else if (iop == uint8_t(Opcode::kChannel)) {
            AddChannelRecord(internal::ParseChannel(path_, rabs + kRecordHeader, d, ilen), rabs);
          } else if (iop == uint8_t(Opcode::kMessage)) {
            const auto m = internal::ParseMessage(path_, rabs + kRecordHeader, d, ilen);
            note_message(m.channel_id, m.log_time);
          }
          p += kRecordHeader + ilen;
        }
        blocks_.push_back({c.start_time, c.end_time, off, kRecordHeader + len, true});
        ++stats_.chunk_count;
        break;
      }
      case Opcode::kDataEnd: {
        Decoder r(path_, base, body.data(), len, "DataEnd");
        const uint32_t crc = r.U32("data_section_crc");
        if (options_.verify_data_section_crc) VerifyDataSectionCrc(off, crc);
        data_end = true;
        break;
      }
      default:
        break;  // MessageIndex (rebuilt from chunks), unknown opcodes: skipped
    }
    off = base + len;
    truncated_at_ = off;
    if (data_end) break;
  }
  stats_.schema_count = uint16_t(schemas_.size());
  stats_.channel_count = uint32_t(channels_.size());
  stats_.metadata_count = uint32_t(metadata_.size());
  for (const auto& [id, c] : channels_) stats_.channel_message_counts.emplace(id, 0);
  std::sort(blocks_.begin(), blocks_.end(), [](const Block& a, const Block& b) {
    return a.start_time != b.start_time ? a.start_time < b.start_time : a.offset < b.offset;
  });
}

MessageCursor Reader::Messages(const ReadFilter& filter) const {
  return MessageCursor(this, filter);
}

// ---- MessageCursor ----

MessageCursor::MessageCursor(const Reader* reader, ReadFilter filter)
    : reader_(reader), filter_(std::move(filter)) {
  if (!filter_.topics.empty()) {
    channel_wanted_.assign(65536, false);
    for (const auto& [id, c] : reader_->channels_) {
      if (std::find(filter_.topics.begin(), filter_.topics.end(), c.topic) !=
          filter_.topics.end()) {
        channel_wanted_[id] = true;
      }
    }
  }
}

void MessageCursor::Load(uint32_t index) {
  const Reader::Block& b = reader_->blocks_[index];
  const std::string& path = reader_->path_;
  Loaded& l = loaded_[index];
  l.bytes.resize(b.length);
  reader_->ReadAt(b.offset, l.bytes.data(), l.bytes.size());
  const uint8_t op = l.bytes[0];
  const uint64_t len = GetU64(&l.bytes[1]);
  if (len != b.length - kRecordHeader ||
      op != uint8_t(b.is_chunk ? Opcode::kChunk : Opcode::kMessage)) {
    throw Error(path, b.offset, std::string("expected a ") + (b.is_chunk ? "Chunk" : "Message") +
                                    " record of the indexed length, found " + OpName(op) +
                                    " of " + std::to_string(len) + " bytes");
  }
  auto consider = [&](const uint8_t* rec, uint64_t rec_abs, uint64_t rec_len, uint64_t pos) {
    if (rec_len < 22) {
      throw Error(path, rec_abs, "Message record of " + std::to_string(rec_len) +
                                     " bytes is shorter than its 22 fixed bytes");
    }
    const uint16_t channel = GetU16(rec + kRecordHeader);
    const uint64_t t = GetU64(rec + kRecordHeader + 6);
    if (!channel_wanted_.empty() && !channel_wanted_[channel]) return;
    if (t < filter_.start_time || t > filter_.end_time) return;
    heap_.push({t, index, pos});
    ++l.remaining;
  };
  if (!b.is_chunk) {
    consider(l.bytes.data(), b.offset, len, 0);
  } else {
    const auto c =
        internal::ParseChunk(path, b.offset + kRecordHeader, l.bytes.data() + kRecordHeader, len);
    if (!c.compression.empty()) {
      throw Error(path, b.offset, "Chunk compressed with '" + c.compression +
                                      "': not supported (only uncompressed chunks)");
    }
    if (reader_->options_.verify_crcs && c.crc != 0) {
      const uint32_t crc = Crc32(c.records, c.records_size);
      if (crc != c.crc) {
        throw Error(path, b.offset, "Chunk CRC mismatch: record says " + Hex(c.crc) +
                                        ", records have " + Hex(crc));
      }
    }
    const uint64_t rec0 = uint64_t(c.records - l.bytes.data());
    for (uint64_t p = 0; p < c.records_size;) {
      const uint64_t rabs = c.records_offset + p;
      if (c.records_size - p < kRecordHeader) {
        throw Error(path, rabs, "Chunk: record header cut off at the end of the chunk");
      }
      const uint8_t iop = c.records[p];
      const uint64_t ilen = GetU64(c.records + p + 1);
      if (ilen > c.records_size - p - kRecordHeader) {
        throw Error(path, rabs, "Chunk: " + OpName(iop) + " record of " + std::to_string(ilen) +
                                    " bytes runs past the chunk");
      }
      if (iop == uint8_t(Opcode::kMessage)) consider(c.records + p, rabs, ilen, rec0 + p);
      p += kRecordHeader + ilen;
    }
  }
  if (l.remaining == 0) loaded_.erase(index);
}

bool MessageCursor::Next(MessageView* out) {
  if (release_after_ >= 0) {
    auto it = loaded_.find(uint32_t(release_after_));
    if (it != loaded_.end() && it->second.remaining == 0) loaded_.erase(it);
    release_after_ = -1;
  }
  const auto& blocks = reader_->blocks_;
  while (next_block_ < blocks.size() &&
         (heap_.empty() || blocks[next_block_].start_time <= heap_.top().log_time)) {
    const uint32_t i = uint32_t(next_block_++);
    if (blocks[i].end_time < filter_.start_time || blocks[i].start_time > filter_.end_time) {
      continue;
    }
    Load(i);
  }
  if (heap_.empty()) return false;
  const Entry e = heap_.top();
  heap_.pop();
  Loaded& l = loaded_.at(e.chunk);
  const uint8_t* rec = l.bytes.data() + e.offset;
  const uint64_t len = GetU64(rec + 1);
  const uint8_t* d = rec + kRecordHeader;
  const uint16_t channel = GetU16(d);
  auto ch = reader_->channels_.find(channel);
  if (ch == reader_->channels_.end()) {
    throw Error(reader_->path_, blocks[e.chunk].offset,
                "message on channel id " + std::to_string(channel) +
                    " which no Channel record defines");
  }
  out->channel = &ch->second;
  auto sc = reader_->schemas_.find(ch->second.schema_id);
  out->schema = sc == reader_->schemas_.end() ? nullptr : &sc->second;
  out->sequence = internal::GetU32(d + 2);
  out->log_time = GetU64(d + 6);
  out->publish_time = GetU64(d + 14);
  out->data = d + 22;
  out->size = size_t(len - 22);
  out->file_offset = blocks[e.chunk].offset;
  if (--l.remaining == 0) release_after_ = e.chunk;
  return true;
}

}  // namespace pivot::mcap
