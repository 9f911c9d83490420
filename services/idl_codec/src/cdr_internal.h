#pragma once
// Pieces of the codec shared between translation units; not part of the public API.
#include <cstdint>
#include <vector>

#include "pivot/idl_codec/types.h"

namespace pivot::idl_codec::internal {

/// Appends the big-endian plain CDR of the @key members of `type` (a struct), alignment
/// measured from the current end of `out`. Throws CdrError for a missing or bad key value.
template <typename Json>
void EncodeKeyMembers(const Type& type, const Json& sample, std::vector<uint8_t>* out);

/// RFC 1321 MD5 of `n` bytes.
void Md5(const uint8_t* data, size_t n, uint8_t digest[16]);

}  // namespace pivot::idl_codec::internal
