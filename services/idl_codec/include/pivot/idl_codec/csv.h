#pragma once
// Flattening of decoded samples into CSV columns for `pivot bag export --csv`.
//
// One column per leaf value, named by its member path: "step", "q[3]", "ft[0].force.x",
// "grid[1][2]". A bounded sequence whose bound is at most CsvOptions::max_sequence_columns
// gets a "<name>.size" column plus the columns of `bound` elements (cells of absent elements
// are empty); any other sequence is one column holding the compact JSON of the whole
// sequence. Cells: integers exact; floating point in the shortest form that reads back to
// the same value, NaN/inf as "nan"/"inf"/"-inf"; booleans "true"/"false"; enums by name;
// strings as they are. Cells are quoted per RFC 4180 when they contain the separator, a
// quote, CR or LF.
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "pivot/idl_codec/types.h"

namespace pivot::idl_codec {

struct CsvOptions {
  /// Bounded sequences up to this bound are expanded into per-element columns.
  size_t max_sequence_columns = 32;
  char separator = ',';
  /// A type that would flatten into more columns than this is refused
  /// (std::invalid_argument) instead of exhausting memory.
  size_t max_columns = 100000;
};

class CsvFlattener {
 public:
  /// `type` must outlive the flattener (it belongs to a TypeRegistry). Throws
  /// std::invalid_argument if the type has more than options.max_columns leaves.
  explicit CsvFlattener(const Type& type, CsvOptions options = {});

  const std::vector<std::string>& ColumnNames() const { return names_; }
  /// Column names joined by the separator (escaped), no line terminator.
  std::string Header() const;
  /// The cells of one sample, as Decode/DecodeOrdered returned it, one per column, unescaped.
  std::vector<std::string> Cells(const nlohmann::json& sample) const;
  std::vector<std::string> Cells(const nlohmann::ordered_json& sample) const;
  /// Cells escaped and joined by the separator, no line terminator.
  std::string Row(const nlohmann::json& sample) const;
  std::string Row(const nlohmann::ordered_json& sample) const;

 private:
  struct Step {
    const std::string* member = nullptr;  // null: an index step
    size_t index = 0;
  };
  enum class Leaf { kValue, kFloat, kSequenceSize, kJson };
  struct Column {
    std::vector<Step> steps;
    Leaf leaf = Leaf::kValue;
  };
  void Build(const Type& type, const std::string& name, std::vector<Step>* steps);
  template <typename Json>
  std::vector<std::string> CellsImpl(const Json& sample) const;

  CsvOptions options_;
  std::vector<std::string> names_;
  std::vector<Column> columns_;
};

/// RFC 4180 quoting of one cell.
std::string CsvEscape(std::string_view cell, char separator = ',');

}  // namespace pivot::idl_codec
