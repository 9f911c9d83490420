// IDL parser and type registry: the project IDL, the wider subset, and error reporting.
#include <gtest/gtest.h>

#include "pivot/idl_codec/registry.h"

namespace pivot::idl_codec {
namespace {

TypeRegistry ParseOne(const std::string& text, const std::string& name = "test.idl") {
  return TypeRegistry::FromSources({{name, text}});
}

// Parses `text`, expects an IdlError at line:column whose problem mentions `needle`.
void ExpectError(const std::string& text, int line, int column, const std::string& needle) {
  SCOPED_TRACE(text);
  try {
    ParseOne(text, "bad.idl");
    ADD_FAILURE() << "no error";
  } catch (const IdlError& e) {
    EXPECT_EQ(e.location().file, "bad.idl");
    EXPECT_EQ(e.location().line, line) << e.what();
    EXPECT_EQ(e.location().column, column) << e.what();
    EXPECT_NE(e.problem().find(needle), std::string::npos) << e.what();
    const std::string prefix = "bad.idl:" + std::to_string(line) + ":" + std::to_string(column) + ": ";
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
  }
}

TEST(IdlParser, ParsesAllProjectIdl) {
  const TypeRegistry reg = TypeRegistry::FromProjectIdl();
  for (const char* name :
       {"pivot::robot::Vector3", "pivot::robot::Quaternion", "pivot::robot::Pose3D",
        "pivot::robot::Wrench", "pivot::robot::ImuSample", "pivot::robot::RobotState",
        "pivot::robot::JointCommand", "pivot::robot::GroundTruth", "pivot::api::Pose2D",
        "pivot::api::GoalStatus", "pivot::api::MoveBoxGoal", "pivot::api::CancelGoal",
        "pivot::api::GoalState"}) {
    EXPECT_NE(reg.Find(name), nullptr) << name;
  }
  EXPECT_GE(reg.Structs().size(), 15u);

  // Looked up by name, so members added to idl/ later do not break this test.
  const Type& rs = reg.Get("pivot::robot::RobotState");
  EXPECT_EQ(rs.kind, TypeKind::kStruct);
  auto member = [](const Type& t, const std::string& name) -> const Member& {
    for (const Member* m : t.AllMembers()) {
      if (m->name == name) return *m;
    }
    throw std::runtime_error("no member " + name + " in " + t.name);
  };
  EXPECT_EQ(rs.members[0].name, "step");
  EXPECT_EQ(member(rs, "step").type->kind, TypeKind::kUInt64);
  const Type* q = member(rs, "q").type;
  EXPECT_EQ(q->kind, TypeKind::kArray);
  EXPECT_EQ(q->dims, std::vector<uint32_t>{30});
  EXPECT_EQ(q->element->kind, TypeKind::kFloat64);
  EXPECT_EQ(member(rs, "ft").type->element, reg.Find("pivot::robot::Wrench"));
  EXPECT_EQ(member(rs, "holding").type->kind, TypeKind::kBoolean);
  EXPECT_FALSE(rs.HasKey());
  // Leading "::" is accepted; the DDS type name is what fastddsgen's setName() uses.
  EXPECT_EQ(reg.Find("::pivot::robot::RobotState"), &rs);
  EXPECT_EQ(TypeRegistry::DdsTypeName(rs), "pivot::robot::RobotState");

  // The heartbeat's module may move (it did once); find it by its short name.
  const Type* hb_ptr = nullptr;
  for (const Type* t : reg.Structs()) {
    if (t->ShortName() == "Heartbeat") hb_ptr = t;
  }
  ASSERT_NE(hb_ptr, nullptr);
  const Type& hb = *hb_ptr;
  EXPECT_TRUE(hb.HasKey());
  EXPECT_TRUE(member(hb, "name").is_key);
  EXPECT_TRUE(member(hb, "host").is_key);
  EXPECT_TRUE(member(hb, "pid").is_key);
  EXPECT_FALSE(member(hb, "state").is_key);
  EXPECT_EQ(member(hb, "name").type->kind, TypeKind::kString);
  EXPECT_EQ(member(hb, "name").type->bound, 64u);
  const Type* counters = member(hb, "counters").type;
  EXPECT_EQ(counters->kind, TypeKind::kSequence);
  EXPECT_EQ(counters->bound, 16u);
  EXPECT_EQ(counters->element->ShortName(), "Counter");

  // The operator API is a public contract (DESIGN §3): exact members and order.
  const Type& goal = reg.Get("pivot::api::GoalState");
  std::vector<std::string> names;
  for (const Member* m : goal.AllMembers()) names.push_back(m->name);
  EXPECT_EQ(names, (std::vector<std::string>{"goal_id", "status", "reason", "box", "steps_done",
                                             "steps_planned"}));
  EXPECT_TRUE(goal.members[0].is_key);
  EXPECT_EQ(goal.members[2].type->bound, 256u);
  const Type& gs = reg.Get("pivot::api::GoalStatus");
  ASSERT_EQ(gs.enumerators.size(), 6u);
  EXPECT_EQ(gs.enumerators[5].name, "GOAL_CANCELED");
  EXPECT_EQ(gs.enumerators[5].value, 5u);
  EXPECT_EQ(gs.location.file, "operator_api.idl");
  EXPECT_GT(gs.location.line, 0);
}

TEST(IdlParser, ProjectTypesIsParsedOnce) {
  EXPECT_EQ(&ProjectTypes(), &ProjectTypes());
  EXPECT_NE(ProjectTypes().Find("pivot::api::MoveBoxGoal"), nullptr);
}

TEST(IdlParser, UnknownTypeSuggestsQualifiedName) {
  const TypeRegistry reg = TypeRegistry::FromProjectIdl();
  try {
    reg.Get("RobotState");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pivot::robot::RobotState"), std::string::npos);
  }
  EXPECT_EQ(reg.Find("pivot::robot::Nope"), nullptr);
}

TEST(IdlParser, WiderSubset) {
  const TypeRegistry reg = ParseOne(R"idl(
    #ifndef GUARD
    #define GUARD
    #include "other.idl"
    #pragma keylist Foo id
    /* block
       comment */ module a { module b {
      const long N = 2 + 3 * (4 - 1);      // 11
      const unsigned short H = 0x10 | 1;   // 17
      const long long BIG = 1 << 40;
      const double PI = 3.14159;
      const string GREETING = "hi";
      const boolean YES = TRUE;
      enum E { E0, E1, E2, };
      typedef sequence<long, N> LongSeq, OtherSeq;
      typedef double M3[3][3];
      struct Inner { @unknown_annotation(x = "a(b)") octet o; };
      @topic @final
      struct Base { @key unsigned long long id; };
      struct Fwd;
      struct Outer : Base {
        @Key string<H> name;
        Inner i, j[2];
        sequence<sequence<string<4>, 2>> nested;
        ::a::b::Inner abs;
        b::Inner rel;
        M3 m[N];
        int8 i8; uint16 u16; int64 i64;
        long l; unsigned long ul; long long ll; unsigned long long ull;
        short s; unsigned short us; float f; double d; boolean bo; char c;
        E e;
      };
    }; };
    module a { module c { struct UsesOuter { b::Outer o; a::b::E e; }; }; };
    #endif
  )idl");
  EXPECT_EQ(reg.FindConstant("a::b::N")->int_value, 11);
  EXPECT_EQ(reg.FindConstant("a::b::H")->int_value, 17);
  EXPECT_EQ(reg.FindConstant("a::b::BIG")->int_value, int64_t{1} << 40);
  EXPECT_FALSE(reg.FindConstant("a::b::PI")->is_integer);
  EXPECT_EQ(reg.FindConstant("a::b::GREETING")->text, "\"hi\"");
  const Type& e = reg.Get("a::b::E");
  EXPECT_EQ(e.enumerators.size(), 3u);
  EXPECT_EQ(reg.Get("a::b::LongSeq").Resolved().bound, 11u);
  EXPECT_EQ(reg.Get("a::b::OtherSeq").Resolved().kind, TypeKind::kSequence);
  const Type& m3 = reg.Get("a::b::M3").Resolved();
  EXPECT_EQ(m3.dims, (std::vector<uint32_t>{3, 3}));

  const Type& outer = reg.Get("a::b::Outer");
  EXPECT_EQ(outer.base, reg.Find("a::b::Base"));
  const auto all = outer.AllMembers();
  ASSERT_EQ(all.size(), 22u);
  EXPECT_EQ(all[0]->name, "id");
  EXPECT_TRUE(all[0]->is_key);
  EXPECT_TRUE(all[1]->is_key);  // @Key (legacy spelling)
  EXPECT_EQ(all[1]->type->bound, 17u);
  EXPECT_EQ(all[2]->name, "i");
  EXPECT_EQ(all[3]->name, "j");
  EXPECT_EQ(all[3]->type->dims, std::vector<uint32_t>{2});
  const Type* nested = all[4]->type;
  EXPECT_EQ(nested->kind, TypeKind::kSequence);
  EXPECT_EQ(nested->bound, 0u);
  EXPECT_EQ(nested->element->bound, 2u);
  EXPECT_EQ(nested->element->element->bound, 4u);
  EXPECT_EQ(nested->Spelling(), "sequence<sequence<string<4>, 2> >");
  EXPECT_EQ(all[5]->type, reg.Find("a::b::Inner"));
  EXPECT_EQ(all[6]->type, reg.Find("a::b::Inner"));
  EXPECT_EQ(all[7]->type->dims, std::vector<uint32_t>{11});
  EXPECT_EQ(all[7]->type->element, reg.Find("a::b::M3"));
  EXPECT_EQ(all[8]->type->kind, TypeKind::kInt8);
  EXPECT_EQ(all[9]->type->kind, TypeKind::kUInt16);
  EXPECT_EQ(all[10]->type->kind, TypeKind::kInt64);
  EXPECT_EQ(all[11]->type->kind, TypeKind::kInt32);
  EXPECT_EQ(all[12]->type->kind, TypeKind::kUInt32);
  EXPECT_EQ(all[13]->type->kind, TypeKind::kInt64);
  EXPECT_EQ(all[14]->type->kind, TypeKind::kUInt64);
  EXPECT_EQ(all[15]->type->kind, TypeKind::kInt16);
  EXPECT_EQ(all[16]->type->kind, TypeKind::kUInt16);
  EXPECT_EQ(all[17]->type->kind, TypeKind::kFloat32);
  EXPECT_EQ(all[18]->type->kind, TypeKind::kFloat64);
  EXPECT_EQ(all[19]->type->kind, TypeKind::kBoolean);
  EXPECT_EQ(all[20]->type->kind, TypeKind::kChar);
  EXPECT_EQ(all[21]->type, &e);
  EXPECT_EQ(reg.Get("a::c::UsesOuter").members[0].type, &outer);
}

TEST(IdlParser, FilesMayReferToEachOtherInAnyOrder) {
  // b.idl uses a type from c.idl, which comes later; the registry retries it.
  const TypeRegistry reg = TypeRegistry::FromSources(
      {{"a.idl", "module m { struct A { long x; }; };"},
       {"b.idl", "#include \"c.idl\"\nmodule m { struct B { C c; A a; }; };"},
       {"c.idl", "module m { struct C { double d; }; };"}});
  EXPECT_EQ(reg.Get("m::B").members[0].type, reg.Find("m::C"));
  ASSERT_EQ(reg.NamedTypes().size(), 3u);
}

TEST(IdlParser, ScopeRulesPreferInnermost) {
  const TypeRegistry reg = ParseOne(R"idl(
    struct T { long global; };
    module m { struct T { double inner; };
      module n { struct U { T t; ::T g; }; };
    };
  )idl");
  const Type& u = reg.Get("m::n::U");
  EXPECT_EQ(u.members[0].type, reg.Find("m::T"));
  EXPECT_EQ(u.members[1].type, reg.Find("T"));
}

TEST(IdlParser, ErrorsCarryLineAndColumn) {
  ExpectError("module m {\n  struct S {\n    double x\n  };\n};\n", 4, 3, "expected ';'");
  ExpectError("module m {\n  struct S { Vector3 v; };\n};", 2, 14, "unknown type 'Vector3'");
  ExpectError("struct S { long x; long x; };", 1, 25, "member 'x' already declared");
  ExpectError("struct S { long x; };\nstruct S { long y; };", 2, 8, "already defined");
  ExpectError("struct S { string<0> s; };", 1, 18, "bound must be a positive");
  ExpectError("struct S { double a[0]; };", 1, 20, "array dimension");
  ExpectError("const long N = 2;\nstruct S { double a[N - 3]; };", 2, 20, "array dimension");
  ExpectError("struct S { long double x; };", 1, 12, "long double");
  ExpectError("struct S { wstring w; };", 1, 12, "not supported");
  ExpectError("union U switch (long) { case 1: long a; };", 1, 1, "not supported");
  ExpectError("enum E { @value(3) A, B };", 1, 10, "@value");
  ExpectError("struct S { long x; }", 1, 21, "expected ';' after struct");
  ExpectError("module m {\n  struct S { long x; };\n", 3, 1, "missing '}'");
  ExpectError("struct S { long $x; };", 1, 17, "unexpected character");
  ExpectError("/* never closed\nstruct S {};", 1, 1, "unterminated");
  ExpectError("const octet O = 300;", 1, 17, "does not fit");
  ExpectError("struct S { sequence<long, N> s; };", 1, 27, "unknown constant 'N'");
  ExpectError("const long A = 1 / 0;", 1, 18, "division by zero");
  ExpectError("struct S { unsigned double d; };", 1, 21, "after 'unsigned'");
  ExpectError("struct S { @key(maybe) long k; };", 1, 12, "@key takes");
  ExpectError("const long N = 4;\nstruct S { N n; };", 2, 12, "is a constant, not a type");
  ExpectError("enum E { A, A };", 1, 13, "repeated");
  ExpectError("struct S { long 12x; };", 1, 17, "malformed number");
}

TEST(IdlParser, ErrorInSecondFileNamesThatFile) {
  try {
    TypeRegistry::FromSources({{"good.idl", "struct A { long x; };"},
                               {"broken.idl", "struct B {\n  A a\n};"}});
    FAIL();
  } catch (const IdlError& e) {
    EXPECT_EQ(e.location().file, "broken.idl");
    EXPECT_EQ(e.location().line, 3);
  }
}

}  // namespace
}  // namespace pivot::idl_codec
