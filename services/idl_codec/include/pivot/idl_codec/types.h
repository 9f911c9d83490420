#pragma once
// The type model the IDL parser produces and every codec walks. Types are immutable once a
// TypeRegistry is built; everything refers to them by `const Type*` owned by the registry, so
// a registry must outlive every pointer taken from it.
#include <cstdint>
#include <string>
#include <vector>

namespace pivot::idl_codec {

/// Where a declaration or an error sits in IDL text. Lines and columns count from 1.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  /// "robot.idl:12:5" (just "robot.idl" when line is 0).
  std::string ToString() const;
};

enum class TypeKind {
  kBoolean,
  kOctet,
  kChar,
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat32,
  kFloat64,
  kString,    ///< bound = max characters, 0 = unbounded
  kEnum,      ///< enumerators; on the wire a uint32
  kStruct,    ///< base (may be null) then members
  kSequence,  ///< element, bound = max elements, 0 = unbounded
  kArray,     ///< element (never itself an anonymous array), dims outermost first
  kAlias,     ///< typedef: element is the aliased type
};

struct Type;

struct Member {
  std::string name;
  const Type* type = nullptr;
  bool is_key = false;  ///< @key / @key(TRUE)
  SourceLocation location;
};

struct Enumerator {
  std::string name;
  uint32_t value = 0;  ///< position in the declaration (what fastddsgen 2.3 puts on the wire)
};

struct Type {
  TypeKind kind = TypeKind::kInt32;
  /// Fully qualified name without leading "::" for struct, enum and alias
  /// ("pivot::robot::Vector3"); the IDL keyword for primitives ("unsigned long"); empty for
  /// anonymous string/sequence/array types.
  std::string name;
  uint32_t bound = 0;
  const Type* element = nullptr;
  std::vector<uint32_t> dims;
  const Type* base = nullptr;
  std::vector<Member> members;  ///< own members only; see AllMembers()
  std::vector<Enumerator> enumerators;
  SourceLocation location;

  /// Follows typedefs to the type that determines the wire form.
  const Type& Resolved() const;
  bool IsPrimitive() const;  ///< boolean .. double (not string, not enum)
  /// Base-class members first (recursively), then own members: the serialization order.
  std::vector<const Member*> AllMembers() const;
  /// True if this struct (or its base) has a @key member.
  bool HasKey() const;
  /// Product of dims (arrays only).
  uint64_t ElementCount() const;
  /// Last component of `name` ("Vector3").
  std::string ShortName() const;
  /// Module part of `name` ("pivot::robot"), empty at global scope.
  std::string ModuleName() const;
  /// How a member of this type is spelled in IDL, without array dims:
  /// "double", "string<64>", "sequence<pivot::robot::Vector3, 8>", "pivot::robot::Wrench".
  /// For an array this is the element's spelling; use ArraySuffix() for the dims.
  std::string Spelling() const;
  /// "[30]" or "[2][3]" for arrays, "" otherwise.
  std::string ArraySuffix() const;
};

/// Byte size and alignment of a primitive or enum on the wire (bool/char/octet 1, ...).
/// Returns 0 for non-primitive kinds.
size_t PrimitiveSize(TypeKind kind);

/// "double", "unsigned long", ... for primitive kinds; "string", "enum", ... otherwise.
const char* KindName(TypeKind kind);

}  // namespace pivot::idl_codec
