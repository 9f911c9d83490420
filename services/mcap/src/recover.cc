#include "pivot/mcap/recover.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "bytes.h"
#include "pivot/mcap/crc32.h"

namespace pivot::mcap {

using internal::GetU64;

namespace {

constexpr uint64_t kRecordHeader = 9;

class InputFile {
 public:
  explicit InputFile(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw Error(path, 0, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw Error(path, 0, "not a regular file");
    }
    size_ = uint64_t(st.st_size);
    dev_ = st.st_dev;
    ino_ = st.st_ino;
  }
  ~InputFile() { ::close(fd_); }
  uint64_t size() const { return size_; }
  bool SameFileAs(const std::string& other) const {
    struct stat st {};
    return ::stat(other.c_str(), &st) == 0 && st.st_dev == dev_ && st.st_ino == ino_;
  }
  void Read(uint64_t offset, void* out, size_t n) const {
    auto* p = static_cast<uint8_t*>(out);
    while (n > 0) {
      const ssize_t r = ::pread(fd_, p, n, off_t(offset));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) throw Error(path_, offset, "read failed");
      p += r;
      offset += uint64_t(r);
      n -= size_t(r);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  uint64_t size_ = 0;
  dev_t dev_{};
  ino_t ino_{};
};

}  // namespace

RecoverSummary Recover(const std::string& input, const std::string& output,
                       const RecoverOptions& options) {
  InputFile in(input);
  if (in.SameFileAs(output)) throw Error(output, 0, "Recover: output is the input file");
  RecoverSummary sum;
  sum.input_bytes = in.size();
  if (in.size() == 0) throw Error(input, 0, "empty file (0 bytes): not an MCAP file");
  uint8_t head[8 + kRecordHeader] = {};
  const size_t n = size_t(std::min<uint64_t>(sizeof(head), in.size()));
  in.Read(0, head, n);
  if (std::memcmp(head, kMagic, std::min<size_t>(n, 8)) != 0) {
    throw Error(input, 0, "not an MCAP file: the first bytes are not the MCAP magic");
  }
  if (n < sizeof(head)) throw Error(input, n, "truncated before the end of the Header record");
  if (head[8] != uint8_t(Opcode::kHeader)) {
    throw Error(input, 8, "the first record is not a Header");
  }
  const uint64_t hlen = GetU64(head + 9);
  if (hlen > in.size() - sizeof(head)) throw Error(input, 8, "truncated inside the Header record");
  std::vector<uint8_t> body(hlen);
  in.Read(sizeof(head), body.data(), body.size());
  const Header header = internal::ParseHeader(input, sizeof(head), body.data(), body.size());

  WriterOptions wo = options.writer;
  if (wo.profile.empty()) wo.profile = header.profile;
  if (wo.library.empty()) wo.library = header.library;
  Writer w(output, wo);

  std::vector<bool> have_schema(65536, false), have_channel(65536, false);
  auto add_schema = [&](const Schema& s) {
    if (s.id == 0 || have_schema[s.id]) return;
    w.AddSchema(s);
    have_schema[s.id] = true;
    ++sum.schemas;
  };
  auto add_channel = [&](Channel c) {
    if (have_channel[c.id]) return;
    if (c.schema_id != 0 && !have_schema[c.schema_id]) c.schema_id = 0;  // schema lost
    w.AddChannel(c);
    have_channel[c.id] = true;
    ++sum.channels;
  };

  uint64_t off = sizeof(head) + hlen;
  uint8_t rh[kRecordHeader];
  for (;;) {
    if (off == in.size()) {
      sum.stop_reason = "end of file without DataEnd";
      break;
    }
    if (in.size() - off < kRecordHeader) {
      sum.stop_reason = "truncated record header";
      break;
    }
    in.Read(off, rh, kRecordHeader);
    const uint8_t op = rh[0];
    const uint64_t len = GetU64(rh + 1);
    if (len > in.size() - off - kRecordHeader) {
      sum.stop_reason = std::string("truncated ") + internal::OpcodeName(op) + " record";
      break;
    }
    const uint64_t base = off + kRecordHeader;
    const Opcode code = Opcode(op);
    if (code == Opcode::kDataEnd) {
      sum.input_complete = true;
      sum.stop_reason = "DataEnd";
      break;
    }
    if (code == Opcode::kFooter) {
      sum.input_complete = true;
      sum.stop_reason = "Footer";
      break;
    }
    const bool wanted = code == Opcode::kSchema || code == Opcode::kChannel ||
                        code == Opcode::kMetadata || code == Opcode::kMessage ||
                        code == Opcode::kChunk;
    if (wanted) {
      body.resize(len);
      in.Read(base, body.data(), body.size());
    }
    try {
      switch (code) {
        case Opcode::kSchema:
          add_schema(internal::ParseSchema(input, base, body.data(), len));
          break;
        case Opcode::kChannel:
          add_channel(internal::ParseChannel(input, base, body.data(), len));
          break;
        case Opcode::kMetadata:
          w.WriteMetadata(internal::ParseMetadata(input, base, body.data(), len));
          ++sum.metadata;
          break;
        case Opcode::kAttachment:
          ++sum.attachments_discarded;
          sum.bytes_discarded += kRecordHeader + len;
          break;
        case Opcode::kMessage: {
          const auto m = internal::ParseMessage(input, base, body.data(), len);
          if (have_channel[m.channel_id]) {
            w.Write(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data, m.size);
            ++sum.messages_kept;
          } else {
            ++sum.messages_discarded;
          }
          break;
        }
        case Opcode::kChunk: {
          bool ok = true;
          internal::ChunkHeader c{};
          try {
            c = internal::ParseChunk(input, base, body.data(), len);
            ok = c.compression.empty() && (c.crc == 0 || Crc32(c.records, c.records_size) == c.crc);
            // Every inner record must be framed correctly before anything is copied.
            for (uint64_t p = 0; ok && p < c.records_size;) {
              if (c.records_size - p < kRecordHeader) {
                ok = false;
                break;
              }
              const uint64_t ilen = GetU64(c.records + p + 1);
              if (ilen > c.records_size - p - kRecordHeader) ok = false;
              p += kRecordHeader + ilen;
            }
          } catch (const Error&) {
            ok = false;
          }
          if (!ok) {
            ++sum.chunks_discarded;
            sum.bytes_discarded += kRecordHeader + len;
            break;
          }
          for (uint64_t p = 0; p < c.records_size;) {
            const uint8_t iop = c.records[p];
            const uint64_t ilen = GetU64(c.records + p + 1);
            const uint8_t* d = c.records + p + kRecordHeader;
            const uint64_t dabs = c.records_offset + p + kRecordHeader;
            try {
              if (iop == uint8_t(Opcode::kSchema)) {
                add_schema(internal::ParseSchema(input, dabs, d, ilen));
              } else if (iop == uint8_t(Opcode::kChannel)) {
                add_channel(internal::ParseChannel(input, dabs, d, ilen));
              } else if (iop == uint8_t(Opcode::kMessage)) {
                const auto m = internal::ParseMessage(input, dabs, d, ilen);
                if (have_channel[m.channel_id]) {
                  w.Write(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data, m.size);
                  ++sum.messages_kept;
                } else {
                  ++sum.messages_discarded;
                }
              }
            } catch (const Error& e) {
              if (e.file() != input) throw;  // output errors are fatal
              ++sum.messages_discarded;    // one malformed record inside a CRC-valid chunk
            }
            p += kRecordHeader + ilen;
          }
          w.FlushChunk();
          ++sum.chunks_kept;
          break;
        }
        default:
          break;  // MessageIndex (rebuilt), unknown opcodes
      }
    } catch (const Error& e) {
      if (e.file() != input) throw;  // output errors are fatal
      // A malformed record outside chunks: skip it, its framing was intact.
      sum.bytes_discarded += kRecordHeader + len;
    }
    off = base + len;
  }
  sum.stop_offset = off;
  if (!sum.input_complete) sum.bytes_discarded += in.size() - off;
  w.Close();
  sum.output_bytes = w.bytes_written();
  return sum;
}

}  // namespace pivot::mcap
