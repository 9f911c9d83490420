#pragma once
// MCAP writer: chunked, indexed, CRC-checked, crash tolerant.
//
// File layout it produces (spec "Multiple Messages with Chunk Indices"):
//   Magic Header
//   [Schema | Channel | Metadata records, written the moment they are added]
//   [Chunk(Message...) MessageIndex(per channel)]...
//   DataEnd(data_section_crc)
//   Schema... Channel... ChunkIndex... MetadataIndex... Statistics   (summary, grouped by opcode)
//   SummaryOffset (one per group)  Footer(summary_crc)  Magic
//
// Crash tolerance: Schema/Channel/Metadata records go to the file immediately and every finished
// chunk (with its message indexes) is handed to the kernel in one write() as soon as it is full,
// so a process killed at any moment (SIGKILL included) leaves a file that holds every message of
// every completed chunk, plus all schemas and channels. Such a file has no summary or footer;
// Reader (ReaderOptions::allow_truncated) reads it and Recover() rewrites it with a summary. With
// Sync::kFdatasync each chunk is also fdatasync'ed, which extends the guarantee to power loss.
//
// Threading: a Writer is not thread-safe; use it from one thread (the recorder's writer thread).
// Steady state (channels added, chunk buffer grown to size) Write() does no heap allocation.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pivot/mcap/types.h"

namespace pivot::mcap {

struct WriterOptions {
  /// Header profile. "" = no well-known profile (this project's files do not follow the ros1 or
  /// ros2 profiles; custom profiles should start with "x-").
  std::string profile;
  /// Header library string: writer name and version, for debugging.
  std::string library = "pivot_mcap 0.1";
  /// A chunk is closed once its uncompressed records reach this many bytes (default 1 MiB). A
  /// crash loses at most the messages of the open chunk.
  uint64_t chunk_size = 1u << 20;
  /// If > 0, a chunk is also closed once it spans this much log time (ns), which bounds what a
  /// crash can lose on slow topics. 0 = size only.
  uint64_t max_chunk_duration_ns = 0;
  /// Chunk compression: only "" (none) is supported.
  std::string compression;
  enum class Sync {
    kWrite,      ///< write() each finished chunk: survives a killed process (default)
    kFdatasync,  ///< also fdatasync() after each chunk: survives power loss, slower
  };
  Sync sync = Sync::kWrite;

  /// False (with the reason in *why) for chunk_size 0 or > 4 GiB or a compression other than "".
  bool IsValid(std::string* why) const;
};

class Writer {
 public:
  /// Creates (truncates) `path` and writes the magic and Header. Throws Error if the options are
  /// invalid or the file cannot be created.
  explicit Writer(const std::string& path, const WriterOptions& options = {});
  /// Calls Close(); errors there are swallowed, so call Close() yourself to see them.
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Adds a schema and returns its id (1, 2, ...). A schema identical (name, encoding, data) to
  /// one already added returns the existing id.
  uint16_t AddSchema(std::string_view name, std::string_view encoding, std::string_view data);
  /// Adds a schema with the caller's id (non-zero, not used yet). For copying files.
  void AddSchema(const Schema& schema);
  /// Adds a channel and returns its id (0, 1, ...). schema_id must be 0 or an added schema.
  uint16_t AddChannel(uint16_t schema_id, std::string_view topic,
                      std::string_view message_encoding, const KeyValueMap& metadata = {});
  /// Adds a channel with the caller's id (not used yet). For copying files.
  void AddChannel(const Channel& channel);
  /// Writes a Metadata record (indexed in the summary).
  void WriteMetadata(const Metadata& metadata);

  /// Appends one message to the open chunk; the sequence is this channel's running count.
  /// Throws Error for an unknown channel or an I/O error when a chunk is flushed.
  void Write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const void* data,
             size_t size);
  /// As above with the publisher's sequence number.
  void Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
             const void* data, size_t size);

  /// Closes the open chunk now (no-op if it is empty) and writes it to the file.
  void FlushChunk();
  /// Flushes the open chunk and writes DataEnd, the summary, Footer and magic; closes the file.
  /// Idempotent. After Close() only the accessors may be used.
  void Close();

  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }
  /// Counts so far (what the summary's Statistics record will hold).
  const Statistics& statistics() const;
  /// Bytes handed to the file so far (the open chunk excluded).
  uint64_t bytes_written() const { return file_offset_; }
  /// Bytes of Message records in the open chunk (not yet in the file). bytes_written() +
  /// open_chunk_bytes() approximates the final file size, e.g. to split recordings by size.
  uint64_t open_chunk_bytes() const { return chunk_.size(); }
  /// Chunk records written so far.
  uint32_t chunks_written() const { return stats_.chunk_count; }

 private:
  // A byte buffer that grows without zero-filling and keeps its capacity across clear().
  class Buffer {
   public:
    ~Buffer();
    uint8_t* Extend(size_t n);  // returns a pointer to n new bytes at the end
    void Clear() { size_ = 0; }
    const uint8_t* data() const { return data_; }
    size_t size() const { return size_; }
    void Reserve(size_t n);

   private:
    uint8_t* data_ = nullptr;
    size_t size_ = 0;
    size_t capacity_ = 0;
  };
  struct ChannelState {
    bool used = false;
    uint32_t next_sequence = 0;
    uint64_t message_count = 0;
    bool in_chunk = false;
    std::vector<uint64_t> index;  // (log_time, offset) pairs for the open chunk, flattened
  };
  struct ChunkIndexEntry {
    uint64_t start_time, end_time, offset, length, index_length, records_size;
    std::vector<std::pair<uint16_t, uint64_t>> index_offsets;
  };
  struct MetadataIndexEntry {
    uint64_t offset, length;
    std::string name;
  };

  void CheckOpen(const char* what) const;
  void WriteToFile(const void* data, size_t size);
  void WriteToFile2(const void* a, size_t na, const void* b, size_t nb, const void* c, size_t nc);
  void Fail(const std::string& problem) const;

  std::string path_;
  WriterOptions options_;
  int fd_ = -1;
  uint64_t file_offset_ = 0;
  uint32_t data_crc_ = 0;  // running CRC of everything written so far (the data section)

  std::vector<Schema> schemas_;    // in id order of addition
  std::vector<Channel> channels_;  // in order of addition
  std::vector<ChannelState> channel_state_;  // indexed by channel id
  std::vector<bool> schema_used_;            // indexed by schema id
  uint16_t next_schema_id_ = 1;
  uint32_t next_channel_id_ = 0;

  Buffer chunk_;                      // records of the open chunk
  Buffer scratch_;                    // record header / message index bytes
  std::vector<uint16_t> chunk_channels_;  // channels with messages in the open chunk
  uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  bool chunk_has_messages_ = false;

  std::vector<ChunkIndexEntry> chunk_index_;
  std::vector<MetadataIndexEntry> metadata_index_;
  mutable Statistics stats_;  // channel_message_counts is filled by statistics()
};

}  // namespace pivot::mcap
