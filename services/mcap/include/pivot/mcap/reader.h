#pragma once
// MCAP reader: opens a file, validates magic and CRCs, and iterates messages in log-time order.
//
// Open path: if the file ends with a Footer and magic and has a summary, the summary (Schema,
// Channel, ChunkIndex, Statistics, MetadataIndex records) is read and checked against its CRC:
// opening costs O(summary). Otherwise the records are scanned from the start (O(file)). Unknown
// opcodes are skipped, as the spec requires; unknown trailing fields in known records are ignored.
// Everything is bounds-checked: malformed input of any kind gives an Error naming the file, the
// byte offset and the problem, never a crash or an unbounded allocation.
//
// Not supported (Error when met while reading messages): compressed chunks (zstd, lz4).
// Attachments are counted but their contents are not exposed.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include "pivot/mcap/types.h"

namespace pivot::mcap {

struct ReaderOptions {
  /// A file without Footer/trailing magic (a recorder that was killed, a copy in progress) is an
  /// Error when false (the default: such a file is damaged and Recover() should repair it). When
  /// true it is read up to its last complete record; truncated() then tells it was.
  bool allow_truncated = false;
  /// Check chunk CRCs when a chunk is read and the summary CRC at open (default true).
  bool verify_crcs = true;
  /// Also read the whole data section at open and check the DataEnd CRC (default false: O(file)).
  bool verify_data_section_crc = false;
};

/// One message as the cursor returns it. The pointers are valid until the cursor's next Next()
/// call or its destruction; channel and schema point into the Reader.
struct MessageView {
  const Channel* channel = nullptr;
  const Schema* schema = nullptr;  ///< nullptr if the channel has no schema
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  const uint8_t* data = nullptr;
  size_t size = 0;
  uint64_t file_offset = 0;  ///< offset of the record holding the message (its chunk, if chunked)
};

struct ReadFilter {
  uint64_t start_time = 0;           ///< messages with log_time >= start_time ...
  uint64_t end_time = UINT64_MAX;    ///< ... and log_time <= end_time
  std::vector<std::string> topics;   ///< only these topics; empty = all
};

class Reader;

/// Iterates a Reader's messages in log_time order (ties in file order), merging overlapping
/// chunks. Memory: the chunks whose time ranges overlap the current position. The Reader must
/// outlive the cursor.
class MessageCursor {
 public:
  /// Fills *out with the next message and returns true, or returns false at the end.
  /// Throws Error on a bad chunk (CRC mismatch, malformed records, unsupported compression).
  bool Next(MessageView* out);

 private:
  friend class Reader;
  struct Entry {
    uint64_t log_time;
    uint32_t chunk;   // index into Reader::blocks_ order
    uint64_t offset;  // record offset within the loaded block
    bool operator>(const Entry& o) const {
      if (log_time != o.log_time) return log_time > o.log_time;
      if (chunk != o.chunk) return chunk > o.chunk;
      return offset > o.offset;
    }
  };
  struct Loaded {
    std::vector<uint8_t> bytes;
    uint64_t remaining = 0;
  };
  MessageCursor(const Reader* reader, ReadFilter filter);
  void Load(uint32_t block);

  const Reader* reader_;
  ReadFilter filter_;
  std::vector<bool> channel_wanted_;  // by channel id
  size_t next_block_ = 0;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap_;
  std::map<uint32_t, Loaded> loaded_;
  int64_t release_after_ = -1;  // block whose last message was returned by the previous Next()
};

class Reader {
 public:
  /// Opens and indexes `path`. Throws Error for a missing, empty, truncated (unless allowed),
  /// non-MCAP or corrupt file.
  explicit Reader(const std::string& path, const ReaderOptions& options = {});
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::string& path() const { return path_; }
  const Header& header() const { return header_; }
  uint64_t file_size() const { return file_size_; }
  /// True if the summary was read (fast path); false if the records were scanned.
  bool has_summary() const { return has_summary_; }
  /// True if the file had no Footer (only with allow_truncated); truncated_at() is then the end
  /// of the last complete record: bytes after it were ignored.
  bool truncated() const { return truncated_; }
  uint64_t truncated_at() const { return truncated_at_; }

  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  /// Metadata records in file order.
  const std::vector<Metadata>& metadata() const { return metadata_; }
  /// From the summary's Statistics record when there is one, else computed by scanning.
  const Statistics& statistics() const { return stats_; }
  /// The channel with this topic, or nullptr.
  const Channel* FindChannel(const std::string& topic) const;

  /// A cursor over the messages that pass `filter`, in log-time order.
  MessageCursor Messages(const ReadFilter& filter = {}) const;

 private:
  friend class MessageCursor;
  // A chunk, or a single message record outside any chunk.
  struct Block {
    uint64_t start_time, end_time;
    uint64_t offset, length;  // of the record, opcode and length prefix included
    bool is_chunk;
  };
  void ReadAt(uint64_t offset, void* out, size_t size) const;
  bool ReadSummary();
  void Scan();
  void AddSchemaRecord(Schema s, uint64_t offset);
  void AddChannelRecord(Channel c, uint64_t offset);
  void VerifyDataSectionCrc(uint64_t data_end_offset, uint32_t expected) const;

  std::string path_;
  ReaderOptions options_;
  int fd_ = -1;
  uint64_t file_size_ = 0;
  Header header_;
  bool has_summary_ = false;
  bool truncated_ = false;
  uint64_t truncated_at_ = 0;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<Metadata> metadata_;
  Statistics stats_;
  std::vector<Block> blocks_;  // sorted by (start_time, offset)
};

}  // namespace pivot::mcap
