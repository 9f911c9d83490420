#include "pivot/bag/raw_types.h"

#include <fnmatch.h>

#include <cstring>

namespace pivot::bag {

bool MatchesAny(const std::vector<std::string>& patterns, const std::string& topic, bool empty_matches) {
  if (patterns.empty()) return empty_matches;
  for (const auto& p : patterns) {
    if (fnmatch(p.c_str(), topic.c_str(), 0) == 0) return true;
  }
  return false;
}

pivot::mesh::RawTypeInfo RawTypeFor(const pivot::idl_codec::Type& type) {
  pivot::mesh::RawTypeInfo info;
  info.type_name = pivot::idl_codec::TypeRegistry::DdsTypeName(type);
  info.keyed = type.HasKey();
  // Header + body; Fast DDS sizes its payload pools from this.
  info.max_size = static_cast<uint32_t>(pivot::idl_codec::MaxSerializedSize(type) + 4);
  if (info.keyed) {
    const auto* t = &type;
    info.key_hash = [t](const uint8_t* data, size_t size, uint8_t out[16]) {
      try {
        const auto hash = pivot::idl_codec::ComputeKeyHashFromCdr(*t, data, size);
        std::memcpy(out, hash.data(), 16);
        return true;
      } catch (const std::exception&) {
        return false;
      }
    };
  }
  return info;
}

}  // namespace pivot::bag
