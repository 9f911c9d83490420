#include "pivot/idl_codec/csv.h"

#include <charconv>
#include <stdexcept>

namespace pivot::idl_codec {

CsvFlattener::CsvFlattener(const Type& type, CsvOptions options) : options_(options) {
  std::vector<Step> steps;
  Build(type, "", &steps);
}

void CsvFlattener::Build(const Type& type, const std::string& name, std::vector<Step>* steps) {
  const Type& t = type.Resolved();
  auto leaf = [&](Leaf kind, const std::string& column_name) {
    if (names_.size() >= options_.max_columns) {
      throw std::invalid_argument("type flattens into more than " +
                                  std::to_string(options_.max_columns) + " CSV columns");
    }
    names_.push_back(column_name.empty() ? "value" : column_name);
    columns_.push_back({*steps, kind});
  };
  switch (t.kind) {
    case TypeKind::kStruct:
      for (const Member* m : t.AllMembers()) {
        steps->push_back({&m->name, 0});
        Build(*m->type, name.empty() ? m->name : name + "." + m->name, steps);
        steps->pop_back();
      }
      return;
    case TypeKind::kArray: {
      // Walk every index tuple, outermost dimension first (row-major, as on the wire).
      std::vector<uint32_t> idx(t.dims.size(), 0);
      const uint64_t total = t.ElementCount();
      if (total > options_.max_columns) {
        throw std::invalid_argument("array '" + name + "' has " + std::to_string(total) +
                                    " elements, more than max_columns");
      }
      for (uint64_t k = 0; k < total; ++k) {
        std::string n = name;
        for (uint32_t i : idx) {
          n += "[" + std::to_string(i) + "]";
          steps->push_back({nullptr, i});
        }
        Build(*t.element, n, steps);
        steps->resize(steps->size() - idx.size());
        for (size_t d = idx.size(); d-- > 0;) {
          if (++idx[d] < t.dims[d]) break;
          idx[d] = 0;
        }
      }
      return;
    }
    case TypeKind::kSequence:
      if (t.bound != 0 && t.bound <= options_.max_sequence_columns) {
        leaf(Leaf::kSequenceSize, name + ".size");
        for (uint32_t i = 0; i < t.bound; ++i) {
          steps->push_back({nullptr, i});
          Build(*t.element, name + "[" + std::to_string(i) + "]", steps);
          steps->pop_back();
        }
      } else {
        leaf(Leaf::kJson, name);
      }
      return;
    case TypeKind::kFloat32:
    case TypeKind::kFloat64:
      leaf(Leaf::kFloat, name);
      return;
    default:
      leaf(Leaf::kValue, name);
      return;
  }
}

namespace {

template <typename Json>
std::string Scalar(const Json& v) {
  if (v.is_string()) return v.template get<std::string>();
  if (v.is_boolean()) return v.template get<bool>() ? "true" : "false";
  if (v.is_number_unsigned()) return std::to_string(v.template get<uint64_t>());
  if (v.is_number_integer()) return std::to_string(v.template get<int64_t>());
  if (v.is_number_float()) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof(buf), v.template get<double>());
    return std::string(buf, r.ptr);
  }
  if (v.is_null()) return "";
  return v.dump();
}

}  // namespace

template <typename Json>
std::vector<std::string> CsvFlattener::CellsImpl(const Json& sample) const {
  std::vector<std::string> cells;
  cells.reserve(columns_.size());
  for (const Column& c : columns_) {
    const Json* v = &sample;
    for (const Step& s : c.steps) {
      if (s.member != nullptr) {
        if (!v->is_object()) { v = nullptr; break; }
        auto it = v->find(*s.member);
        if (it == v->end()) { v = nullptr; break; }
        v = &*it;
      } else {
        if (!v->is_array() || s.index >= v->size()) { v = nullptr; break; }
        v = &(*v)[s.index];
      }
    }
    if (v == nullptr) {
      cells.emplace_back();
      continue;
    }
    switch (c.leaf) {
      case Leaf::kSequenceSize:
        cells.push_back(v->is_array() ? std::to_string(v->size()) : std::string());
        break;
      case Leaf::kJson:
        cells.push_back(v->dump());
        break;
      case Leaf::kFloat:
        if (v->is_string()) {
          const std::string s = v->template get<std::string>();
          cells.push_back(s == "NaN" ? "nan" : s == "Infinity" ? "inf" : s == "-Infinity" ? "-inf" : s);
        } else {
          cells.push_back(Scalar(*v));
        }
        break;
      case Leaf::kValue:
        cells.push_back(Scalar(*v));
        break;
    }
  }
  return cells;
}

std::vector<std::string> CsvFlattener::Cells(const nlohmann::json& sample) const {
  return CellsImpl(sample);
}
std::vector<std::string> CsvFlattener::Cells(const nlohmann::ordered_json& sample) const {
  return CellsImpl(sample);
}

namespace {
std::string Join(const std::vector<std::string>& cells, char sep) {
  std::string out;
  for (size_t i = 0; i < cells.size(); ++i) {
    if (i != 0) out += sep;
    out += CsvEscape(cells[i], sep);
  }
  return out;
}
}  // namespace

std::string CsvFlattener::Header() const { return Join(names_, options_.separator); }
std::string CsvFlattener::Row(const nlohmann::json& sample) const {
  return Join(Cells(sample), options_.separator);
}
std::string CsvFlattener::Row(const nlohmann::ordered_json& sample) const {
  return Join(Cells(sample), options_.separator);
}

std::string CsvEscape(std::string_view cell, char separator) {
  bool quote = false;
  for (char c : cell) quote = quote || c == separator || c == '"' || c == '\n' || c == '\r';
  if (!quote) return std::string(cell);
  std::string out = "\"";
  for (char c : cell) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace pivot::idl_codec
