#include "pivot/idl_codec/types.h"

#include <sstream>

namespace pivot::idl_codec {

std::string SourceLocation::ToString() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

const Type& Type::Resolved() const {
  const Type* t = this;
  // A typedef chain cannot loop (each alias refers to an earlier declaration).
  while (t->kind == TypeKind::kAlias) t = t->element;
  return *t;
}

bool Type::IsPrimitive() const {
  return PrimitiveSize(kind) != 0 && kind != TypeKind::kEnum;
}

std::vector<const Member*> Type::AllMembers() const {
  std::vector<const Member*> out;
  if (kind != TypeKind::kStruct) return out;
  if (base != nullptr) out = base->AllMembers();
  for (const Member& m : members) out.push_back(&m);
  return out;
}

bool Type::HasKey() const {
  if (kind == TypeKind::kAlias) return Resolved().HasKey();
  if (kind != TypeKind::kStruct) return false;
  for (const Member* m : AllMembers()) {
    if (m->is_key) return true;
  }
  return false;
}

uint64_t Type::ElementCount() const {
  uint64_t n = 1;
  for (uint32_t d : dims) n *= d;
  return n;
}

std::string Type::ShortName() const {
  const size_t pos = name.rfind("::");
  return pos == std::string::npos ? name : name.substr(pos + 2);
}

std::string Type::ModuleName() const {
  const size_t pos = name.rfind("::");
  return pos == std::string::npos ? std::string() : name.substr(0, pos);
}

std::string Type::Spelling() const {
  switch (kind) {
    case TypeKind::kString:
      return bound == 0 ? "string" : "string<" + std::to_string(bound) + ">";
    case TypeKind::kSequence: {
      std::string inner = element->Spelling() + element->ArraySuffix();
      std::string s = "sequence<" + inner;
      if (bound != 0) s += ", " + std::to_string(bound);
      // "> >" keeps old IDL compilers from reading ">>" as a shift.
      if (!s.empty() && s.back() == '>') s += ' ';
      return s + ">";
    }
    case TypeKind::kArray:
      return element->Spelling();
    default:
      return name;
  }
}

std::string Type::ArraySuffix() const {
  if (kind != TypeKind::kArray) return "";
  std::string s;
  for (uint32_t d : dims) s += "[" + std::to_string(d) + "]";
  return s;
}

size_t PrimitiveSize(TypeKind kind) {
  switch (kind) {
    case TypeKind::kBoolean:
    case TypeKind::kOctet:
    case TypeKind::kChar:
    case TypeKind::kInt8:
    case TypeKind::kUInt8:
      return 1;
    case TypeKind::kInt16:
    case TypeKind::kUInt16:
      return 2;
    case TypeKind::kInt32:
    case TypeKind::kUInt32:
    case TypeKind::kFloat32:
    case TypeKind::kEnum:
      return 4;
    case TypeKind::kInt64:
    case TypeKind::kUInt64:
    case TypeKind::kFloat64:
      return 8;
    default:
      return 0;
  }
}

const char* KindName(TypeKind kind) {
  switch (kind) {
    case TypeKind::kBoolean: return "boolean";
    case TypeKind::kOctet: return "octet";
    case TypeKind::kChar: return "char";
    case TypeKind::kInt8: return "int8";
    case TypeKind::kUInt8: return "uint8";
    case TypeKind::kInt16: return "short";
    case TypeKind::kUInt16: return "unsigned short";
    case TypeKind::kInt32: return "long";
    case TypeKind::kUInt32: return "unsigned long";
    case TypeKind::kInt64: return "long long";
    case TypeKind::kUInt64: return "unsigned long long";
    case TypeKind::kFloat32: return "float";
    case TypeKind::kFloat64: return "double";
    case TypeKind::kString: return "string";
    case TypeKind::kEnum: return "enum";
    case TypeKind::kStruct: return "struct";
    case TypeKind::kSequence: return "sequence";
    case TypeKind::kArray: return "array";
    case TypeKind::kAlias: return "typedef";
  }
  return "?";
}

}  // namespace pivot::idl_codec
