#include "pivot/idl_codec/schema.h"

#include <set>
#include <sstream>

namespace pivot::idl_codec {
namespace {

void Visit(const Type* t, std::set<const Type*>* seen, std::vector<const Type*>* out) {
  switch (t->kind) {
    case TypeKind::kSequence:
    case TypeKind::kArray:
      Visit(t->element, seen, out);
      return;
    case TypeKind::kStruct:
    case TypeKind::kEnum:
    case TypeKind::kAlias:
      break;
    default:
      return;  // primitives and strings need no declaration
  }
  if (!seen->insert(t).second) return;
  if (t->kind == TypeKind::kAlias) Visit(t->element, seen, out);
  if (t->kind == TypeKind::kStruct) {
    if (t->base != nullptr) Visit(t->base, seen, out);
    for (const Member& m : t->members) Visit(m.type, seen, out);
  }
  out->push_back(t);
}

std::vector<std::string> SplitModules(const std::string& module) {
  std::vector<std::string> parts;
  size_t start = 0;
  while (!module.empty()) {
    const size_t pos = module.find("::", start);
    parts.push_back(module.substr(start, pos - start));
    if (pos == std::string::npos) break;
    start = pos + 2;
  }
  return parts;
}

}  // namespace

std::vector<const Type*> DependencyOrder(const Type& type) {
  std::set<const Type*> seen;
  std::vector<const Type*> out;
  Visit(&type, &seen, &out);
  return out;
}

std::string OmgIdlSchema(const Type& type) {
  std::ostringstream os;
  std::vector<std::string> open;
  auto indent = [&](size_t extra = 0) { return std::string(2 * (open.size() + extra), ' '); };
  for (const Type* t : DependencyOrder(type)) {
    const std::vector<std::string> want = SplitModules(t->ModuleName());
    size_t common = 0;
    while (common < open.size() && common < want.size() && open[common] == want[common]) ++common;
    while (open.size() > common) {
      open.pop_back();
      os << indent() << "};\n";
    }
    while (open.size() < want.size()) {
      os << indent() << "module " << want[open.size()] << " {\n";
      open.push_back(want[open.size()]);
    }
    const std::string in = indent();
    switch (t->kind) {
      case TypeKind::kEnum: {
        os << in << "enum " << t->ShortName() << " {\n";
        for (size_t i = 0; i < t->enumerators.size(); ++i) {
          os << in << "  " << t->enumerators[i].name
             << (i + 1 < t->enumerators.size() ? ",\n" : "\n");
        }
        os << in << "};\n";
        break;
      }
      case TypeKind::kAlias:
        os << in << "typedef " << t->element->Spelling() << " " << t->ShortName()
           << t->element->ArraySuffix() << ";\n";
        break;
      case TypeKind::kStruct: {
        os << in << "struct " << t->ShortName();
        if (t->base != nullptr) os << " : " << t->base->name;
        os << " {\n";
        for (const Member& m : t->members) {
          os << in << "  " << (m.is_key ? "@key " : "") << m.type->Spelling() << " " << m.name
             << m.type->ArraySuffix() << ";\n";
        }
        os << in << "};\n";
        break;
      }
      default:
        break;
    }
  }
  while (!open.empty()) {
    open.pop_back();
    os << indent() << "};\n";
  }
  return os.str();
}

}  // namespace pivot::idl_codec
