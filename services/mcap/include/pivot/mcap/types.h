#pragma once
// Record types of the MCAP container format (https://mcap.dev/spec), major version 0, as this
// library writes and reads them. Times are uint64 nanoseconds since an epoch the user chooses
// (the recorder uses the mesh clock).
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>

namespace pivot::mcap {

/// Every failure of this library: I/O errors, malformed or truncated files, bad CRCs, misuse.
/// what() reads "<file>: offset <N>: <problem>".
class Error : public std::runtime_error {
 public:
  Error(std::string file, uint64_t offset, std::string problem);
  const std::string& file() const { return file_; }
  uint64_t offset() const { return offset_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  uint64_t offset_;
  std::string problem_;
};

using KeyValueMap = std::map<std::string, std::string>;

/// The 8 magic bytes at both ends of an MCAP file.
inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/// Record opcodes (spec "Records").
enum class Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

struct Header {
  std::string profile;
  std::string library;
};

/// A message schema. For this project: encoding "omgidl", name the fully qualified IDL type
/// ("pivot::robot::JointCommand"), data the IDL text that defines it.
struct Schema {
  uint16_t id = 0;  ///< never 0 in a file (0 means "no schema" on a channel)
  std::string name;
  std::string encoding;
  std::string data;
};

/// One stream of messages. For this project: one per DDS topic, message_encoding "cdr".
struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;  ///< 0: no schema
  std::string topic;
  std::string message_encoding;
  KeyValueMap metadata;
};

/// A named key/value record (e.g. name "pivot", {"version": ..., "domain": ...}).
struct Metadata {
  std::string name;
  KeyValueMap metadata;
};

/// The spec's Statistics record. Readers fill it from the file's summary or, for files without
/// one, by scanning.
struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;  ///< earliest log_time; 0 if there are no messages
  uint64_t message_end_time = 0;    ///< latest log_time; 0 if there are no messages
  std::map<uint16_t, uint64_t> channel_message_counts;
};

}  // namespace pivot::mcap
