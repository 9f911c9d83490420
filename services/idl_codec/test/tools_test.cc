// omgidl schema text and CSV flattening.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <sstream>

#include "test_registries.h"
#include "pivot/idl_codec/idl_codec.h"

namespace pivot::idl_codec {
namespace {

using Json = nlohmann::json;
using Bytes = std::vector<uint8_t>;

using test_support::Project;
using test_support::TestTypes;

// A deterministic, non-trivial sample: every leaf gets a value derived from a counter.
Json Fill(const Type& type, int* counter) {
  const Type& t = type.Resolved();
  const int c = ++*counter;
  switch (t.kind) {
    case TypeKind::kBoolean: return Json(c % 2 == 0);
    case TypeKind::kChar: return Json(std::string(1, static_cast<char>('a' + c % 26)));
    case TypeKind::kFloat32: return Json(0.5 * c);
    case TypeKind::kFloat64: return Json(c + 0.25);
    case TypeKind::kString: {
      std::string s = "s" + std::to_string(c);
      if (t.bound != 0 && s.size() > t.bound) s.resize(t.bound);
      return Json(s);
    }
    case TypeKind::kEnum: return Json(t.enumerators[static_cast<size_t>(c) % t.enumerators.size()].name);
    case TypeKind::kSequence: {
      Json arr = Json::array();
      for (int i = 0; i < 2; ++i) arr.push_back(Fill(*t.element, counter));
      return arr;
    }
    case TypeKind::kArray: {
      std::function<Json(size_t)> dim = [&](size_t d) {
        Json arr = Json::array();
        for (uint32_t i = 0; i < t.dims[d]; ++i) {
          arr.push_back(d + 1 == t.dims.size() ? Fill(*t.element, counter) : dim(d + 1));
        }
        return arr;
      };
      return dim(0);
    }
    case TypeKind::kStruct: {
      Json obj = Json::object();
      for (const Member* m : t.AllMembers()) obj[m->name] = Fill(*m->type, counter);
      return obj;
    }
    default:
      return Json(c % 100);
  }
}

void SchemaReparses(const TypeRegistry& reg) {
  for (const Type* type : reg.Structs()) {
    SCOPED_TRACE(type->name);
    const std::string schema = OmgIdlSchema(*type);
    TypeRegistry again;
    ASSERT_NO_THROW(again = TypeRegistry::FromSources({{"schema.idl", schema}})) << schema;
    const Type* t2 = again.Find(type->name);
    ASSERT_NE(t2, nullptr) << schema;
    // Only what the type needs, each declared once.
    EXPECT_EQ(again.NamedTypes().size(), DependencyOrder(*type).size());
    // Same wire layout: the same JSON encodes to the same bytes through both.
    int counter = 0;
    const Json sample = Fill(*type, &counter);
    EXPECT_EQ(Encode(*type, sample), Encode(*t2, sample)) << schema;
    EXPECT_EQ(t2->HasKey(), type->HasKey());
    if (type->HasKey()) {
      EXPECT_EQ(ComputeKeyHash(*type, sample), ComputeKeyHash(*t2, sample));
    }
    // Emitting again from the re-parsed type gives the same text (a fixed point).
    EXPECT_EQ(OmgIdlSchema(*t2), schema);
  }
}

TEST(IdlCodecSchema, EveryProjectSchemaReparsesToTheSameLayout) { SchemaReparses(Project()); }
TEST(IdlCodecSchema, EveryTestSchemaReparsesToTheSameLayout) { SchemaReparses(TestTypes()); }

// Structural, so members added to robot.idl later do not break it; the exact text format is
// pinned by ModulesReopenAndConstantsFold on local IDL.
TEST(IdlCodecSchema, RobotStateSchemaText) {
  const std::string schema = OmgIdlSchema(Project().Get("pivot::robot::RobotState"));
  EXPECT_EQ(schema.rfind("module pivot {\n  module robot {\n", 0), 0u) << schema;
  const size_t vector3 = schema.find("    struct Vector3 {\n      double x;\n");
  const size_t wrench = schema.find("    struct Wrench {\n");
  const size_t state = schema.find("    struct RobotState {\n      unsigned long long step;\n");
  ASSERT_NE(vector3, std::string::npos) << schema;
  ASSERT_NE(wrench, std::string::npos) << schema;
  ASSERT_NE(state, std::string::npos) << schema;
  EXPECT_LT(vector3, wrench);
  EXPECT_LT(wrench, state);
  EXPECT_NE(schema.find("      double q[30];\n"), std::string::npos);
  EXPECT_NE(schema.find("      pivot::robot::Wrench ft[4];\n"), std::string::npos);
  EXPECT_NE(schema.find("      boolean holding;\n"), std::string::npos);
  EXPECT_EQ(schema.find("GroundTruth"), std::string::npos);  // only what RobotState needs
  const std::string tail = "    };\n  };\n};\n";
  EXPECT_EQ(schema.substr(schema.size() - tail.size()), tail);
}

TEST(IdlCodecSchema, ModulesReopenAndConstantsFold) {
  const TypeRegistry reg = TypeRegistry::FromSources({{"m.idl", R"idl(
    module a { const long N = 2; enum E { X, Y }; };
    module b { typedef a::E EArr[a::N]; struct Mid { EArr e; }; };
    module a { struct Top : b::Mid { @key string<a::N> k; sequence<b::Mid, 3> m; }; };
  )idl"}});
  const std::string schema = OmgIdlSchema(reg.Get("a::Top"));
  EXPECT_EQ(schema,
            "module a {\n"
            "  enum E {\n"
            "    X,\n"
            "    Y\n"
            "  };\n"
            "};\n"
            "module b {\n"
            "  typedef a::E EArr[2];\n"
            "  struct Mid {\n"
            "    b::EArr e;\n"
            "  };\n"
            "};\n"
            "module a {\n"
            "  struct Top : b::Mid {\n"
            "    @key string<2> k;\n"
            "    sequence<b::Mid, 3> m;\n"
            "  };\n"
            "};\n");
}

TEST(IdlCodecCsv, RobotStateColumnsAndRow) {
  const Type& type = Project().Get("pivot::robot::RobotState");
  const CsvFlattener csv(type);
  const std::vector<std::string>& cols = csv.ColumnNames();
  auto col = [&](const std::string& name) {
    const auto it = std::find(cols.begin(), cols.end(), name);
    EXPECT_NE(it, cols.end()) << name;
    return static_cast<size_t>(it - cols.begin());
  };
  EXPECT_EQ(cols[0], "step");
  EXPECT_EQ(cols[1], "stamp");
  EXPECT_EQ(col("q[0]") + 29, col("q[29]"));
  EXPECT_EQ(col("ft[0].force.x") + 5, col("ft[0].torque.z"));
  EXPECT_EQ(col("ft[0].force.x") + 23, col("ft[3].torque.z"));
  EXPECT_LT(col("ft[3].torque.z"), col("imu.orientation.w"));
  EXPECT_EQ(std::count(cols.begin(), cols.end(), "holding"), 1);
  EXPECT_EQ(csv.Header().substr(0, 16), "step,stamp,q[0],");

  int counter = 0;
  Json sample = Fill(type, &counter);
  sample["step"] = 18446744073709551615ull;
  sample["stamp"] = 0.1;
  sample["q"][0] = "NaN";
  sample["q"][1] = "-Infinity";
  sample["q"][2] = 1e-300;
  const Json decoded = Decode(type, Encode(type, sample));
  const std::vector<std::string> cells = csv.Cells(decoded);
  ASSERT_EQ(cells.size(), cols.size());
  EXPECT_EQ(cells[0], "18446744073709551615");
  EXPECT_EQ(cells[1], "0.1");  // shortest form that reads back exactly
  EXPECT_EQ(cells[col("q[0]")], "nan");
  EXPECT_EQ(cells[col("q[1]")], "-inf");
  EXPECT_EQ(cells[col("q[2]")], "1e-300");
  EXPECT_EQ(std::stod(cells[col("ft[0].force.x")]), decoded["ft"][0]["force"]["x"].get<double>());
  EXPECT_EQ(cells[col("holding")], decoded["holding"].get<bool>() ? "true" : "false");
  // Same cells from the declaration-ordered form.
  const Bytes bytes = Encode(type, sample);
  EXPECT_EQ(csv.Cells(DecodeOrdered(type, bytes.data(), bytes.size())), cells);
  const std::string row = csv.Row(decoded);
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), static_cast<long>(cols.size() - 1));
}

TEST(IdlCodecCsv, SequencesStringsAndEnums) {
  const TypeRegistry reg = TypeRegistry::FromSources({{"c.idl", R"idl(
    enum Mode { OFF, ON };
    struct P { double x; double y; };
    struct S {
      string<16> label;
      Mode mode;
      sequence<P, 2> pts;
      sequence<long> free;
      double grid[2][2];
    };
  )idl"}});
  const Type& type = reg.Get("S");
  const CsvFlattener csv(type);
  EXPECT_EQ(csv.ColumnNames(),
            (std::vector<std::string>{"label", "mode", "pts.size", "pts[0].x", "pts[0].y",
                                      "pts[1].x", "pts[1].y", "free", "grid[0][0]", "grid[0][1]",
                                      "grid[1][0]", "grid[1][1]"}));
  const Json v = {{"label", "a,\"b\""},
                  {"mode", "ON"},
                  {"pts", Json::array({Json{{"x", 1.5}, {"y", -2}}})},
                  {"free", {1, 2, 3}},
                  {"grid", Json::array({Json::array({1, 2}), Json::array({3, 4})})}};
  const Json decoded = Decode(type, Encode(type, v));
  EXPECT_EQ(csv.Cells(decoded),
            (std::vector<std::string>{"a,\"b\"", "ON", "1", "1.5", "-2", "", "", "[1,2,3]", "1",
                                      "2", "3", "4"}));
  EXPECT_EQ(csv.Row(decoded), "\"a,\"\"b\"\"\",ON,1,1.5,-2,,,\"[1,2,3]\",1,2,3,4");
  CsvOptions small;
  small.max_sequence_columns = 1;
  EXPECT_EQ(CsvFlattener(type, small).ColumnNames()[2], "pts");
  CsvOptions few;
  few.max_columns = 5;
  EXPECT_THROW(CsvFlattener(type, few), std::invalid_argument);
}

}  // namespace
}  // namespace pivot::idl_codec
