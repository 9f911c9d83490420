#pragma once
// RTPS key hash (instance handle) of a keyed sample, as Fast DDS 2.9 computes it in the
// generated XxxPubSubType::getKey: the @key members in declaration order (base struct first;
// a key member of struct type is written whole) serialized as big-endian plain CDR with
// alignment from the first key byte and no encapsulation header. If the type's maximum key
// size (KeyMaxSerializedSize) is at most 16 bytes the hash is those bytes zero-padded to 16,
// otherwise (or with force_md5) it is the MD5 of the serialized key.
//
// One deliberate difference: for a variable-length key whose maximum fits 16 bytes, the
// generated code reuses its key buffer and may leave bytes of a previous, longer key after
// the current one; this implementation always pads with zeros, as the RTPS spec says. (No
// project type has such a key: all project keys contain string<64>, hence use MD5.)
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pivot/idl_codec/types.h"

namespace pivot::idl_codec {

using KeyHash = std::array<uint8_t, 16>;

/// fastddsgen's getKeyMaxCdrSerializedSize(): unbounded strings count 255 characters,
/// unbounded sequences 100 elements. Throws std::invalid_argument if `type` has no key.
size_t KeyMaxSerializedSize(const Type& type);

/// The big-endian CDR bytes of the key members of a decoded sample (JSON as Decode returns,
/// members other than keys may be absent). Throws std::invalid_argument if `type` has no
/// key, CdrError if a key member is missing or invalid.
std::vector<uint8_t> SerializeKey(const Type& type, const nlohmann::json& sample);
std::vector<uint8_t> SerializeKey(const Type& type, const nlohmann::ordered_json& sample);

KeyHash ComputeKeyHash(const Type& type, const nlohmann::json& sample, bool force_md5 = false);
KeyHash ComputeKeyHash(const Type& type, const nlohmann::ordered_json& sample,
                       bool force_md5 = false);
/// Key hash of a serialized payload (decodes it first; throws CdrError like Decode).
KeyHash ComputeKeyHashFromCdr(const Type& type, const uint8_t* data, size_t size,
                              bool force_md5 = false);

/// 32 lower-case hex digits.
std::string ToHex(const KeyHash& hash);

}  // namespace pivot::idl_codec
