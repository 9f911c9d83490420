#pragma once
// TypeRegistry: every type declared in a set of IDL files, looked up by name.
//
// Supported IDL (a superset of what idl/*.idl uses): nested and reopened modules; struct
// (with single inheritance `struct B : A`, and forward declarations); enum; typedef;
// const of integer type (expressions with + - * / % << >> & | ^ ~ and parentheses, referring
// to other consts) and of float/boolean/string type (parsed, not usable as bounds);
// primitive types boolean octet char short long "long long" and their unsigned forms, float,
// double, int8..uint64; string and string<N>; sequence<T> and sequence<T, N>; fixed arrays with
// any number of dimensions; scoped names, fully qualified ("::a::b::T" or "a::b::T") or
// relative to the enclosing modules (IDL scope rules); // and /* */ comments. Annotations:
// @key / @key(TRUE|FALSE) mark key members; @value is refused (fastddsgen 2.3 ignores it, so
// the wire value would not be what the text says); every other annotation is ignored.
// Preprocessor lines (#include, #pragma, include guards) are ignored: all files given to one
// registry share one scope, in any order. Not supported (clear error): union, bitmask,
// bitset, wchar, wstring, long double, fixed, any, interfaces, valuetypes, map.
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "pivot/idl_codec/types.h"

namespace pivot::idl_codec {

/// A problem in IDL text. what() is "file:line:column: problem".
class IdlError : public std::runtime_error {
 public:
  IdlError(SourceLocation location, const std::string& problem);
  const SourceLocation& location() const { return location_; }
  const std::string& problem() const { return problem_; }

 private:
  SourceLocation location_;
  std::string problem_;
};

struct IdlSource {
  std::string name;  ///< file name used in error messages and locations
  std::string text;
};

/// A named constant (`const long N = 3;`).
struct Constant {
  std::string name;  ///< fully qualified
  const Type* type = nullptr;
  /// Integer constants: the value. (Other constant kinds keep their literal text.)
  bool is_integer = false;
  int64_t int_value = 0;
  std::string text;  ///< the literal/expression as written
  SourceLocation location;
};

class TypeRegistry {
 public:
  /// Parses all files as one IDL specification. Throws IdlError for bad input.
  static TypeRegistry FromSources(const std::vector<IdlSource>& sources);
  /// Parses every embedded project IDL file (pivot::idl::IdlFiles()).
  static TypeRegistry FromProjectIdl();

  TypeRegistry();
  TypeRegistry(TypeRegistry&&) noexcept;
  TypeRegistry& operator=(TypeRegistry&&) noexcept;
  TypeRegistry(const TypeRegistry&) = delete;
  TypeRegistry& operator=(const TypeRegistry&) = delete;
  ~TypeRegistry();

  /// Struct, enum or typedef by name: "pivot::robot::RobotState", "::pivot::robot::RobotState",
  /// or the DDS type name Fast DDS registers (the same string, see DdsTypeName). Null if absent.
  const Type* Find(std::string_view name) const;
  /// As Find, but throws std::invalid_argument naming the type (and similar names) if absent.
  const Type& Get(std::string_view name) const;
  const Constant* FindConstant(std::string_view name) const;

  /// Every struct, enum and typedef in declaration order (files in the order given).
  const std::vector<const Type*>& NamedTypes() const { return named_; }
  /// Structs only, declaration order.
  std::vector<const Type*> Structs() const;

  /// The type name fastddsgen's PubSubType registers with setName() for a struct:
  /// the fully qualified name without leading "::" ("pivot::robot::RobotState").
  static std::string DdsTypeName(const Type& type);

 private:
  friend class Parser;
  struct Storage;
  std::unique_ptr<Storage> storage_;
  std::map<std::string, const Type*, std::less<>> by_name_;
  std::map<std::string, Constant, std::less<>> constants_;
  std::vector<const Type*> named_;
};

/// The registry of the embedded project IDL, parsed once on first use (thread-safe; throws
/// IdlError on first use if idl/*.idl does not parse, which the tests rule out).
const TypeRegistry& ProjectTypes();

}  // namespace pivot::idl_codec
