#include "pivot/idl_codec/key_hash.h"

#include <stdexcept>

#include "cdr_internal.h"
#include "pivot/idl_codec/cdr.h"

namespace pivot::idl_codec {
namespace {

void RequireKey(const Type& type) {
  if (!type.HasKey()) {
    throw std::invalid_argument("type " + type.name + " has no @key member, so no key hash");
  }
}

template <typename Json>
std::vector<uint8_t> SerializeKeyImpl(const Type& type, const Json& sample) {
  RequireKey(type);
  std::vector<uint8_t> out;
  internal::EncodeKeyMembers(type, sample, &out);
  return out;
}

template <typename Json>
KeyHash HashImpl(const Type& type, const Json& sample, bool force_md5) {
  const std::vector<uint8_t> key = SerializeKeyImpl(type, sample);
  KeyHash h{};
  if (force_md5 || KeyMaxSerializedSize(type) > 16) {
    internal::Md5(key.data(), key.size(), h.data());
  } else {
    for (size_t i = 0; i < key.size() && i < h.size(); ++i) h[i] = key[i];
  }
  return h;
}

}  // namespace

size_t KeyMaxSerializedSize(const Type& type) {
  RequireKey(type);
  size_t cur = 0;
  for (const Member* m : type.Resolved().AllMembers()) {
    if (m->is_key) cur += MaxSerializedSize(*m->type, cur);
  }
  return cur;
}

std::vector<uint8_t> SerializeKey(const Type& type, const nlohmann::json& sample) {
  return SerializeKeyImpl(type, sample);
}
std::vector<uint8_t> SerializeKey(const Type& type, const nlohmann::ordered_json& sample) {
  return SerializeKeyImpl(type, sample);
}

KeyHash ComputeKeyHash(const Type& type, const nlohmann::json& sample, bool force_md5) {
  return HashImpl(type, sample, force_md5);
}
KeyHash ComputeKeyHash(const Type& type, const nlohmann::ordered_json& sample, bool force_md5) {
  return HashImpl(type, sample, force_md5);
}

KeyHash ComputeKeyHashFromCdr(const Type& type, const uint8_t* data, size_t size,
                              bool force_md5) {
  RequireKey(type);
  return HashImpl(type, Decode(type, data, size), force_md5);
}

std::string ToHex(const KeyHash& hash) {
  static const char* kDigits = "0123456789abcdef";
  std::string s;
  for (uint8_t b : hash) {
    s += kDigits[b >> 4];
    s += kDigits[b & 0xF];
  }
  return s;
}

}  // namespace pivot::idl_codec
