#include <string>

#include "bytes.h"
#include "pivot/mcap/types.h"

namespace pivot::mcap {

Error::Error(std::string file, uint64_t offset, std::string problem)
    : std::runtime_error(file + ": offset " + std::to_string(offset) + ": " + problem),
      file_(std::move(file)),
      offset_(offset),
      problem_(std::move(problem)) {}

namespace internal {

Header ParseHeader(const std::string& file, uint64_t base, const uint8_t* d, size_t n) {
  Decoder r(file, base, d, n, "Header");
  Header h;
  h.profile = r.Str("profile");
  h.library = r.Str("library");
  return h;
}

Schema ParseSchema(const std::string& file, uint64_t base, const uint8_t* d, size_t n) {
  Decoder r(file, base, d, n, "Schema");
  Schema s;
  s.id = r.U16("id");
  s.name = r.Str("name");
  s.encoding = r.Str("encoding");
  s.data = r.Str("data");
  return s;
}

Channel ParseChannel(const std::string& file, uint64_t base, const uint8_t* d, size_t n) {
  Decoder r(file, base, d, n, "Channel");
  Channel c;
  c.id = r.U16("id");
  c.schema_id = r.U16("schema_id");
  c.topic = r.Str("topic");
  c.message_encoding = r.Str("message_encoding");
  c.metadata = r.StrMap("metadata");
  return c;
}

Metadata ParseMetadata(const std::string& file, uint64_t base, const uint8_t* d, size_t n) {
  Decoder r(file, base, d, n, "Metadata");
  Metadata m;
  m.name = r.Str("name");
  m.metadata = r.StrMap("metadata");
  return m;
}

ChunkHeader ParseChunk(const std::string& file, uint64_t base, const uint8_t* d, size_t n) {
  Decoder r(file, base, d, n, "Chunk");
  ChunkHeader c;
  c.start_time = r.U64("message_start_time");
  c.end_time = r.U64("message_end_time");
  c.uncompressed_size = r.U64("uncompressed_size");
  c.crc = r.U32("uncompressed_crc");
  c.compression = r.Str("compression");
  c.records_size = r.U64("records length");
  c.records_offset = r.offset();
  if (c.records_size > r.remaining()) {
    throw Error(file, r.offset(),
                "Chunk record: records length " + std::to_string(c.records_size) +
                    " exceeds the " + std::to_string(r.remaining()) + " bytes left in the record");
  }
  c.records = r.Take(size_t(c.records_size), "records");
  return c;
}

MessageHeader ParseMessage(const std::string& file, uint64_t base, const uint8_t* d, size_t n) {
  Decoder r(file, base, d, n, "Message");
  MessageHeader m;
  m.channel_id = r.U16("channel_id");
  m.sequence = r.U32("sequence");
  m.log_time = r.U64("log_time");
  m.publish_time = r.U64("publish_time");
  m.size = r.remaining();
  m.data = r.Take(m.size, "data");
  return m;
}

const char* OpcodeName(uint8_t op) {
  switch (op) {
    case 0x01: return "Header";
    case 0x02: return "Footer";
    case 0x03: return "Schema";
    case 0x04: return "Channel";
    case 0x05: return "Message";
    case 0x06: return "Chunk";
    case 0x07: return "MessageIndex";
    case 0x08: return "ChunkIndex";
    case 0x09: return "Attachment";
    case 0x0A: return "AttachmentIndex";
    case 0x0B: return "Statistics";
    case 0x0C: return "Metadata";
    case 0x0D: return "MetadataIndex";
    case 0x0E: return "SummaryOffset";
    case 0x0F: return "DataEnd";
    default: return "unknown";
  }
}

}  // namespace internal
}  // namespace pivot::mcap
