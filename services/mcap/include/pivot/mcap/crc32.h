#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, the zlib/PNG one), which MCAP uses for
// chunk, data-section and summary checksums.
#include <cstddef>
#include <cstdint>

namespace pivot::mcap {

/// Continues a CRC: Crc32Update(Crc32Update(0, a), b) == CRC of a followed by b.
/// Crc32Update(0, data, n) is the plain CRC-32 of the n bytes.
uint32_t Crc32Update(uint32_t crc, const void* data, size_t size);

inline uint32_t Crc32(const void* data, size_t size) { return Crc32Update(0, data, size); }

}  // namespace pivot::mcap
