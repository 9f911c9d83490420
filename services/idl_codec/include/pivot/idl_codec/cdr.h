#pragma once
// Generic CDR codec: payload bytes <-> JSON for any type of a TypeRegistry, byte-compatible
// with what Fast DDS 2.9 / Fast CDR 1.0.26 generated code (fastddsgen 2.3) writes.
//
// Wire form (XCDR1 plain CDR, every struct "final"):
//  - 4-byte encapsulation header {0x00, 0x01, 0x00, 0x00} little-endian ({0x00, 0x00, ...} big);
//    the two option bytes are ignored on decode and written as zero.
//  - every primitive aligned to its size (8-byte types to 8) relative to the first byte after
//    the header; padding is written as zero bytes.
//  - boolean/octet/char/int8/uint8 1 byte; enum as uint32 (the enumerator's position).
//  - string: uint32 length including the NUL, the bytes, the NUL.
//  - sequence: uint32 element count, then the elements; arrays: the elements only, row-major.
//  - struct: base members, then members in declaration order, no header of its own.
// Decode also accepts the XCDR2 plain encapsulation ({0x00, 0x06|0x07}) for final types (8-byte
// types aligned to 4). Parameter-list / delimited encodings are refused with a clear error.
//
// JSON mapping (Decode output, Encode input):
//  - struct -> object; sequence and array -> array (a multi-dimensional array -> nested arrays,
//    outermost dimension first); string -> string (invalid UTF-8 bytes become U+FFFD so the
//    result can always be dumped); char -> one-character string (a byte >= 0x80 -> its number);
//    boolean -> true/false; enum -> enumerator name (a value outside the enum -> its number);
//    integers of every width, including 64-bit, -> exact JSON integers.
//  - float/double: finite -> number; NaN -> "NaN", +inf -> "Infinity", -inf -> "-Infinity"
//    (JSON has no such numbers; strings keep the value, unlike null). Encode accepts those
//    strings (and "nan"/"inf"/"-inf"), and null as NaN. NaN payload bits and sign are not kept.
//  - Encode also accepts an enum as its integer value, a char as an integer 0..255, booleans as
//    0/1, and integral floating-point numbers (3.0) for integer members.
// Thus Encode(Decode(x)) == x byte for byte for every payload Fast DDS writes, except
// payloads carrying non-canonical NaNs, strings with bytes that are not UTF-8, or garbage
// in padding bytes.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pivot/idl_codec/types.h"

namespace pivot::idl_codec {

/// A payload that does not match its type, or a JSON value that cannot be encoded.
/// what() is "<path>: <problem>" (path omitted for the sample as a whole).
class CdrError : public std::runtime_error {
 public:
  CdrError(std::string path, size_t offset, const std::string& problem);
  /// Member path of the offending value: "ft[2].force.x", "counters[1].name", "" for the whole.
  const std::string& path() const { return path_; }
  /// Byte offset in the payload (header included) where decoding failed; npos for Encode.
  size_t offset() const { return offset_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string path_;
  size_t offset_;
  std::string problem_;
};

struct DecodeOptions {
  /// Bytes left after the last member are ignored (RTPS allows padding to 4 bytes). When false
  /// they are an error.
  bool allow_trailing_bytes = true;
  /// A string or sequence longer than its IDL bound is an error (Fast DDS itself would not
  /// refuse it on receive; a generic tool should say the writer broke the contract).
  bool check_bounds = true;
};

struct EncodeOptions {
  /// Fast DDS writes host order, little-endian on x86 and ARM. Default: little-endian.
  bool big_endian = false;
  /// A struct member absent from the JSON object is an error, unless this is true: then it
  /// is written as zero / false / "" / first enumerator / empty sequence.
  bool allow_missing_members = false;
  /// A JSON member the struct does not have is an error, unless this is true.
  bool allow_unknown_members = false;
  /// A string or sequence longer than its IDL bound is an error.
  bool check_bounds = true;
};

/// Decodes a serialized payload (encapsulation header included, as in
/// SerializedPayload_t::data[0, length)). Throws CdrError on any mismatch; never reads past
/// `size`. Object members of the result are sorted by name (nlohmann::json); use
/// DecodeOrdered to keep declaration order for display.
nlohmann::json Decode(const Type& type, const uint8_t* data, size_t size,
                      const DecodeOptions& options = {});
nlohmann::json Decode(const Type& type, const std::vector<uint8_t>& payload,
                      const DecodeOptions& options = {});
nlohmann::ordered_json DecodeOrdered(const Type& type, const uint8_t* data, size_t size,
                                     const DecodeOptions& options = {});

/// Encodes a JSON value as a payload with encapsulation header. Throws CdrError naming the
/// member path on a missing/unknown member, wrong JSON kind, out-of-range number, unknown
/// enumerator or exceeded bound.
std::vector<uint8_t> Encode(const Type& type, const nlohmann::json& value,
                            const EncodeOptions& options = {});
std::vector<uint8_t> Encode(const Type& type, const nlohmann::ordered_json& value,
                            const EncodeOptions& options = {});

/// The maximum CDR size (no header) as fastddsgen 2.3 computes getMaxCdrSerializedSize
/// starting at `current_alignment`: unbounded strings count 255 characters, unbounded
/// sequences 100 elements. Used for the key-hash rule.
size_t MaxSerializedSize(const Type& type, size_t current_alignment = 0);

}  // namespace pivot::idl_codec
