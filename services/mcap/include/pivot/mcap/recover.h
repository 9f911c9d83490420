#pragma once
// Repair of a file whose writer died: keeps every complete, CRC-valid chunk and the schemas,
// channels and metadata, and writes a well-formed file with summary.
#include <cstdint>
#include <string>

#include "pivot/mcap/writer.h"

namespace pivot::mcap {

struct RecoverOptions {
  /// Options of the output file; profile and library are taken from the input's Header when
  /// empty here (the default leaves the library empty so the input's is kept).
  WriterOptions writer = [] {
    WriterOptions w;
    w.library.clear();
    w.chunk_size = UINT64_C(1) << 32;  // chunk boundaries follow the input's
    return w;
  }();
};

struct RecoverSummary {
  uint64_t input_bytes = 0;
  uint64_t output_bytes = 0;
  bool input_complete = false;    ///< the input had DataEnd (nothing was cut off)
  uint64_t messages_kept = 0;
  uint64_t chunks_kept = 0;
  uint64_t chunks_discarded = 0;  ///< complete chunks dropped: bad CRC, compressed, malformed
  uint64_t messages_discarded = 0;  ///< messages in dropped chunks, or on unknown channels
  uint64_t attachments_discarded = 0;  ///< attachments are not copied
  uint64_t bytes_discarded = 0;   ///< input bytes of the data section not carried over:
                                  ///< the cut-off tail plus dropped chunks
  uint64_t schemas = 0, channels = 0, metadata = 0;
  uint64_t stop_offset = 0;       ///< where reading the input's data section stopped
  std::string stop_reason;        ///< why it stopped there ("DataEnd", "truncated record" ...)
};

/// Reads `input` (need not have a summary or footer; its Header must be intact) and writes
/// `output`. Throws Error if the input is not MCAP (bad magic/header), if output == input, or on
/// I/O errors. Damage after the Header is never an error: it is reported in the summary.
RecoverSummary Recover(const std::string& input, const std::string& output,
                       const RecoverOptions& options = {});

}  // namespace pivot::mcap
