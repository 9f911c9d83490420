// The generic codec against fastddsgen 2.3 / Fast CDR 1.0.26 generated code: same bytes,
// same values, same key hashes, for every project type and for the test IDL that covers the
// rest of the supported subset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <sstream>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "codec_test_typesPubSubTypes.h"
#include "operator_apiPubSubTypes.h"
#include "test_registries.h"
#include "pivot/idl_codec/idl_codec.h"
#include "robotPubSubTypes.h"
#if __has_include("healthPubSubTypes.h")
#include "healthPubSubTypes.h"
#define PIVOT_HAVE_HEALTH 1
#endif
#if __has_include("safetyPubSubTypes.h")
#include "safetyPubSubTypes.h"
#define PIVOT_HAVE_SAFETY 1
#endif

namespace pivot::idl_codec {
namespace {

using eprosima::fastdds::dds::TopicDataType;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using Bytes = std::vector<uint8_t>;
using Json = nlohmann::json;

// ---- generated-code access through the TopicDataType interface -------------------------

struct Generated {
  const char* name;
  std::function<std::unique_ptr<TopicDataType>()> make;
};

template <typename T>
Generated G(const char* name) {
  return {name, [] { return std::make_unique<T>(); }};
}

const std::vector<Generated>& ProjectGenerated() {
  static const std::vector<Generated> list = {
      G<robot::Vector3PubSubType>("pivot::robot::Vector3"),
      G<robot::QuaternionPubSubType>("pivot::robot::Quaternion"),
      G<robot::Pose3DPubSubType>("pivot::robot::Pose3D"),
      G<robot::WrenchPubSubType>("pivot::robot::Wrench"),
      G<robot::ImuSamplePubSubType>("pivot::robot::ImuSample"),
      G<robot::RobotStatePubSubType>("pivot::robot::RobotState"),
      G<robot::JointCommandPubSubType>("pivot::robot::JointCommand"),
      G<robot::GroundTruthPubSubType>("pivot::robot::GroundTruth"),
      G<api::Pose2DPubSubType>("pivot::api::Pose2D"),
      G<api::MoveBoxGoalPubSubType>("pivot::api::MoveBoxGoal"),
      G<api::CancelGoalPubSubType>("pivot::api::CancelGoal"),
      G<api::GoalStatePubSubType>("pivot::api::GoalState"),
#ifdef PIVOT_HAVE_HEALTH
      G<health::LoopStatsPubSubType>("pivot::health::LoopStats"),
      G<health::CounterPubSubType>("pivot::health::Counter"),
      G<health::HeartbeatPubSubType>("pivot::health::Heartbeat"),
#endif
#ifdef PIVOT_HAVE_SAFETY
      G<safety::EStopPubSubType>("pivot::safety::EStop"),
#endif
  };
  return list;
}

const std::vector<Generated>& TestGenerated() {
  static const std::vector<Generated> list = {
      G<codec_test::inner::PointPubSubType>("pivot::codec_test::inner::Point"),
      G<codec_test::BasePubSubType>("pivot::codec_test::Base"),
      G<codec_test::DerivedPubSubType>("pivot::codec_test::Derived"),
      G<codec_test::ShortKeyPubSubType>("pivot::codec_test::ShortKey"),
      G<codec_test::StructKeyPubSubType>("pivot::codec_test::StructKey"),
      G<codec_test::LongKeyPubSubType>("pivot::codec_test::LongKey"),
      G<codec_test::AllPubSubType>("pivot::codec_test::All"),
  };
  return list;
}

using test_support::Project;
using test_support::TestTypes;

// Serializes a generated object through its PubSubType, as a DataWriter would.
Bytes SerializeGenerated(TopicDataType& ps, void* data) {
  SerializedPayload_t payload(ps.getSerializedSizeProvider(data)());
  EXPECT_TRUE(ps.serialize(data, &payload));
  return Bytes(payload.data, payload.data + payload.length);
}

template <typename PubSub, typename T>
Bytes SerializeObject(T& obj) {
  PubSub ps;
  return SerializeGenerated(ps, &obj);
}

// Deserializes bytes into a fresh generated object (returned; delete with ps.deleteData).
void* DeserializeGenerated(TopicDataType& ps, const Bytes& bytes) {
  SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<uint32_t>(bytes.size());
  void* data = ps.createData();
  EXPECT_TRUE(ps.deserialize(&payload, data));
  return data;
}

// Always through a fresh PubSubType: Fast CDR 1.0 does not write padding bytes, and the
// generated getKey reuses one key buffer, so on a reused PubSubType a key with inner padding
// (Heartbeat: string, string, long) hashes stale bytes of the previous, longer key. The spec
// (and this codec) pad with zeros, which is what a fresh PubSubType gives.
KeyHash GeneratedKey(const Generated& g, void* data, bool force_md5) {
  std::unique_ptr<TopicDataType> ps = g.make();
  InstanceHandle_t handle;
  EXPECT_TRUE(ps->getKey(data, &handle, force_md5));
  KeyHash h{};
  for (size_t i = 0; i < 16; ++i) h[i] = handle.value[i];
  return h;
}

// ---- seeded random samples ---------------------------------------------------------------

class RandomSample {
 public:
  explicit RandomSample(uint32_t seed) : rng_(seed) {}

  Json Of(const Type& type) {
    const Type& t = type.Resolved();
    switch (t.kind) {
      case TypeKind::kBoolean: return Json(Int(0, 1) == 1);
      case TypeKind::kOctet:
      case TypeKind::kUInt8: return Json(static_cast<uint64_t>(Int(0, 255)));
      case TypeKind::kInt8: return Json(Int(-128, 127));
      case TypeKind::kChar: return Json(std::string(1, static_cast<char>(Int(32, 126))));
      case TypeKind::kInt16: return Json(Int(-32768, 32767));
      case TypeKind::kUInt16: return Json(static_cast<uint64_t>(Int(0, 65535)));
      case TypeKind::kInt32: return Json(Int(std::numeric_limits<int32_t>::min(),
                                             std::numeric_limits<int32_t>::max()));
      case TypeKind::kUInt32: return Json(static_cast<uint64_t>(Int(0, 0xFFFFFFFFll)));
      case TypeKind::kInt64: return Json(static_cast<int64_t>(U64()));
      case TypeKind::kUInt64: return Json(U64());
      case TypeKind::kFloat32: return Json(static_cast<double>(static_cast<float>(Real())));
      case TypeKind::kFloat64: return Real(true);
      case TypeKind::kEnum:
        return Json(t.enumerators[static_cast<size_t>(Int(0, static_cast<int64_t>(t.enumerators.size()) - 1))].name);
      case TypeKind::kString: {
        const int64_t max = t.bound == 0 ? 24 : std::min<int64_t>(t.bound, 24);
        std::string s;
        const int64_t n = Int(0, max);
        while (static_cast<int64_t>(s.size()) < n) {
          // Mostly ASCII, sometimes a two-byte UTF-8 character (counts 2 against the bound).
          if (static_cast<int64_t>(s.size()) + 2 <= n && Int(0, 9) == 0) {
            s += "\xC3\xA9";
          } else {
            s += static_cast<char>(Int(32, 126));
          }
        }
        return Json(s);
      }
      case TypeKind::kSequence: {
        const int64_t max = t.bound == 0 ? 5 : std::min<int64_t>(t.bound, 6);
        Json arr = Json::array();
        for (int64_t i = Int(0, max); i > 0; --i) arr.push_back(Of(*t.element));
        return arr;
      }
      case TypeKind::kArray: return Array(t, 0);
      case TypeKind::kStruct: {
        Json obj = Json::object();
        for (const Member* m : t.AllMembers()) obj[m->name] = Of(*m->type);
        return obj;
      }
      case TypeKind::kAlias: break;
    }
    return Json();
  }

 private:
  int64_t Int(int64_t lo, int64_t hi) { return std::uniform_int_distribution<int64_t>(lo, hi)(rng_); }

  uint64_t U64() {
    const uint64_t hi = static_cast<uint32_t>(rng_());
    return (hi << 32) | static_cast<uint32_t>(rng_());
  }

  double Real() { return std::uniform_real_distribution<double>(-1e3, 1e3)(rng_); }

  Json Real(bool specials) {
    if (specials) {
      switch (Int(0, 30)) {
        case 0: return Json("NaN");
        case 1: return Json("Infinity");
        case 2: return Json("-Infinity");
        case 3: return Json(-0.0);
        case 4: return Json(std::numeric_limits<double>::denorm_min());
        case 5: return Json(std::numeric_limits<double>::max());
        default: break;
      }
    }
    return Json(Real());
  }

  Json Array(const Type& t, size_t dim) {
    Json arr = Json::array();
    for (uint32_t i = 0; i < t.dims[dim]; ++i) {
      arr.push_back(dim + 1 == t.dims.size() ? Of(*t.element) : Array(t, dim + 1));
    }
    return arr;
  }

  std::mt19937 rng_;
};

std::string HexDump(const Bytes& b) {
  std::string s;
  char buf[4];
  for (uint8_t c : b) {
    std::snprintf(buf, sizeof(buf), "%02x ", c);
    s += buf;
  }
  return s;
}

// JSON -> Encode -> generated deserialize -> generated serialize -> same bytes -> Decode ->
// same JSON; and the key hash equals the generated getKey.
void RoundTripThroughGenerated(const TypeRegistry& reg, const Generated& g, int samples) {
  SCOPED_TRACE(g.name);
  const Type* type = reg.Find(g.name);
  ASSERT_NE(type, nullptr) << g.name << " not in registry";
  std::unique_ptr<TopicDataType> ps = g.make();
  // The DDS type name Fast DDS registers is the registry's name for the type.
  EXPECT_EQ(ps->getName(), TypeRegistry::DdsTypeName(*type));
  EXPECT_EQ(reg.Find(ps->getName()), type);
  RandomSample random(static_cast<uint32_t>(std::hash<std::string>()(g.name) & 0xFFFF));
  for (int i = 0; i < samples; ++i) {
    const Json sample = random.Of(*type);
    const Bytes mine = Encode(*type, sample);
    void* data = DeserializeGenerated(*ps, mine);
    const Bytes theirs = SerializeGenerated(*ps, data);
    ASSERT_EQ(HexDump(mine), HexDump(theirs)) << sample.dump();
    const Json back = Decode(*type, theirs);
    ASSERT_EQ(back, sample);
    // Big-endian: Fast CDR reads it from the header; what it writes back is little-endian.
    EncodeOptions be;
    be.big_endian = true;
    const Bytes mine_be = Encode(*type, sample, be);
    EXPECT_EQ(mine_be[1], 0x00);
    void* data_be = DeserializeGenerated(*ps, mine_be);
    EXPECT_EQ(HexDump(SerializeGenerated(*ps, data_be)), HexDump(mine));
    EXPECT_EQ(Decode(*type, mine_be), sample);
    if (type->HasKey()) {
      EXPECT_EQ(ToHex(ComputeKeyHash(*type, sample)), ToHex(GeneratedKey(g, data, false)))
          << sample.dump() << " key " << HexDump(SerializeKey(*type, sample));
      EXPECT_EQ(ToHex(ComputeKeyHash(*type, sample, true)), ToHex(GeneratedKey(g, data, true)));
      EXPECT_EQ(ComputeKeyHashFromCdr(*type, theirs.data(), theirs.size()),
                ComputeKeyHash(*type, sample));
    }
    ps->deleteData(data);
    ps->deleteData(data_be);
  }
}

TEST(IdlCodecCdr, EveryProjectTypeRoundTripsThroughGeneratedCode) {
  for (const Generated& g : ProjectGenerated()) RoundTripThroughGenerated(Project(), g, 40);
  // Structs added to idl/ later still get the codec-only checks in other tests; list the
  // ones the generated-code comparison does not cover yet so they are visible in the log.
  for (const Type* t : Project().Structs()) {
    bool covered = false;
    for (const Generated& g : ProjectGenerated()) covered = covered || t->name == g.name;
    if (!covered) std::cout << "note: no generated-code comparison for " << t->name << "\n";
  }
}

TEST(IdlCodecCdr, WiderSubsetRoundTripsThroughGeneratedCode) {
  for (const Generated& g : TestGenerated()) RoundTripThroughGenerated(TestTypes(), g, 60);
}

#ifdef PIVOT_HAVE_HEALTH
// Documents the Fast DDS 2.9 behaviour above (so a future Fast DDS that fixes it is noticed):
// one reused HeartbeatPubSubType hashes the same key differently after a longer key.
TEST(IdlCodecCdr, ReusedGeneratedPubSubTypeHashesStalePadding) {
  health::HeartbeatPubSubType ps;
  health::Heartbeat a;
  a.name("ab");
  a.host("cd");
  a.pid(5);
  health::Heartbeat b = a;
  b.name("abcdefgh");
  InstanceHandle_t first, again;
  ps.getKey(&a, &first, false);
  ps.getKey(&b, &again, false);
  ps.getKey(&a, &again, false);
  EXPECT_NE(first, again) << "Fast DDS now zeroes key padding; drop the fresh-PubSubType note";
  const Type& type = Project().Get("pivot::health::Heartbeat");
  const KeyHash mine = ComputeKeyHash(type, Json{{"name", "ab"}, {"host", "cd"}, {"pid", 5}});
  for (size_t i = 0; i < 16; ++i) EXPECT_EQ(mine[i], first.value[i]);
}
#endif

TEST(IdlCodecCdr, KeyHashRules) {
  const TypeRegistry& reg = TestTypes();
  EXPECT_EQ(KeyMaxSerializedSize(reg.Get("pivot::codec_test::ShortKey")), 16u);
  EXPECT_EQ(KeyMaxSerializedSize(reg.Get("pivot::codec_test::StructKey")), 12u);
  EXPECT_EQ(KeyMaxSerializedSize(reg.Get("pivot::codec_test::Derived")), 4u);
  EXPECT_GT(KeyMaxSerializedSize(reg.Get("pivot::codec_test::LongKey")), 16u);
  // Short key: the big-endian key bytes, zero padded.
  const Type& sk = reg.Get("pivot::codec_test::StructKey");
  const Json v = {{"id", 0x01020304}, {"where", {{"x", 1.0}, {"y", -2.0}}}, {"s", 7}};
  const KeyHash h = ComputeKeyHash(sk, v);
  const KeyHash expected = {0x01, 0x02, 0x03, 0x04, 0x3f, 0x80, 0x00, 0x00,
                            0xc0, 0x00, 0x00, 0x00, 0, 0, 0, 0};
  EXPECT_EQ(h, expected);
  // Non-key members may be absent; key members may not.
  EXPECT_EQ(ComputeKeyHash(sk, Json{{"id", 0x01020304}, {"where", {{"x", 1.0}, {"y", -2.0}}}}), h);
  EXPECT_THROW(ComputeKeyHash(sk, Json{{"id", 1}}), CdrError);
  EXPECT_THROW(ComputeKeyHash(reg.Get("pivot::codec_test::All"), Json::object()),
               std::invalid_argument);
}

TEST(IdlCodecCdr, Md5MatchesKnownVector) {
  // RFC 1321 test suite: MD5("abc") = 900150983cd24fb0d6963f7d28e17f72. Drive it through a
  // key made of a 3-byte array, forced to MD5.
  const TypeRegistry reg = TypeRegistry::FromSources(
      {{"k.idl", "struct K { @key char c[3]; }; struct L { @key octet b[100]; };"}});
  EXPECT_EQ(ToHex(ComputeKeyHash(reg.Get("K"), Json{{"c", {"a", "b", "c"}}}, true)),
            "900150983cd24fb0d6963f7d28e17f72");
  // 100 bytes spans two MD5 blocks; compare with the generated code's digest of the same
  // bytes through a type with a long key (LongKey: "a"*95 string plus an int8).
  const Type& lk = TestTypes().Get("pivot::codec_test::LongKey");
  codec_test::LongKey obj;
  obj.id(std::string(95, 'a'));
  obj.small(-3);
  const Json sample = Decode(lk, SerializeObject<codec_test::LongKeyPubSubType>(obj));
  EXPECT_EQ(ComputeKeyHash(lk, sample),
            GeneratedKey(G<codec_test::LongKeyPubSubType>("LongKey"), &obj, false));
}

// ---- values of hand-filled generated objects ---------------------------------------------

TEST(IdlCodecCdr, RobotStateValues) {
  robot::RobotState s;
  s.step(9007199254740993ull);  // above 2^53: must stay exact
  s.stamp(12.345);
  for (int i = 0; i < 30; ++i) {
    s.q()[i] = 0.1 * i - 1.0;
    s.dq()[i] = -0.01 * i;
    s.tau()[i] = 100.0 / (i + 1);
  }
  for (int k = 0; k < 4; ++k) {
    s.ft()[k].force().x(1.0 + k);
    s.ft()[k].force().y(-2.0 * k);
    s.ft()[k].force().z(25.0 + 0.5 * k);
    s.ft()[k].torque().x(0.01 * k);
    s.ft()[k].torque().y(-0.02 * k);
    s.ft()[k].torque().z(0.03 * k);
  }
  s.imu().orientation().w(0.9);
  s.imu().orientation().x(0.1);
  s.imu().angular_velocity().z(-0.5);
  s.imu().linear_acceleration().z(9.81);
  s.command_rejects(3);
  s.holding(true);
  const Bytes bytes = SerializeObject<robot::RobotStatePubSubType>(s);
  ASSERT_EQ(bytes[0], 0x00);
  ASSERT_EQ(bytes[1], 0x01);
  const Type& type = Project().Get("pivot::robot::RobotState");
  const Json j = Decode(type, bytes);
  EXPECT_EQ(j["step"].get<uint64_t>(), 9007199254740993ull);
  EXPECT_EQ(j["stamp"], 12.345);
  ASSERT_EQ(j["q"].size(), 30u);
  for (int i = 0; i < 30; ++i) {
    EXPECT_EQ(j["q"][i].get<double>(), s.q()[i]);
    EXPECT_EQ(j["dq"][i].get<double>(), s.dq()[i]);
    EXPECT_EQ(j["tau"][i].get<double>(), s.tau()[i]);
  }
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(j["ft"][k]["force"]["z"].get<double>(), s.ft()[k].force().z());
    EXPECT_EQ(j["ft"][k]["torque"]["y"].get<double>(), s.ft()[k].torque().y());
  }
  EXPECT_EQ(j["imu"]["orientation"]["w"], 0.9);
  EXPECT_EQ(j["imu"]["linear_acceleration"]["z"], 9.81);
  EXPECT_EQ(j["command_rejects"], 3);
  EXPECT_EQ(j["holding"], true);
  EXPECT_EQ(HexDump(Encode(type, j)), HexDump(bytes));
  // Declaration order is kept by DecodeOrdered.
  const nlohmann::ordered_json o = DecodeOrdered(type, bytes.data(), bytes.size());
  EXPECT_EQ(o.begin().key(), "step");
  EXPECT_EQ(Encode(type, o), bytes);
}

TEST(IdlCodecCdr, GoalStateAndGoalValues) {
  api::GoalState g;
  g.goal_id("goal-7");
  g.status(api::GOAL_ABORTED);
  g.reason("target outside the reachable floor area");
  g.box().x(1.5);
  g.box().y(-0.25);
  g.box().yaw(0.3);
  g.steps_done(4);
  g.steps_planned(4294967295u);
  const Bytes bytes = SerializeObject<api::GoalStatePubSubType>(g);
  const Type& type = Project().Get("pivot::api::GoalState");
  const Json j = Decode(type, bytes);
  const Json expected = {{"goal_id", "goal-7"},
                         {"status", "GOAL_ABORTED"},
                         {"reason", "target outside the reachable floor area"},
                         {"box", {{"x", 1.5}, {"y", -0.25}, {"yaw", 0.3}}},
                         {"steps_done", 4},
                         {"steps_planned", 4294967295u}};
  EXPECT_EQ(j, expected);
  EXPECT_EQ(Encode(type, j), bytes);
  EXPECT_EQ(ComputeKeyHash(type, j), GeneratedKey(G<api::GoalStatePubSubType>("GoalState"), &g, false));

  // A goal written by an operator tool from JSON reaches a generated reader intact.
  const Type& goal_type = Project().Get("pivot::api::MoveBoxGoal");
  const Json goal = {{"goal_id", "g1"},
                     {"target", {{"x", 0.5}, {"y", 0.0}, {"yaw", 0.2}}},
                     {"position_tolerance", 0.02},
                     {"yaw_tolerance", 0.0}};
  api::MoveBoxGoalPubSubType gps;
  void* data = DeserializeGenerated(gps, Encode(goal_type, goal));
  const auto* decoded = static_cast<api::MoveBoxGoal*>(data);
  EXPECT_EQ(decoded->goal_id(), "g1");
  EXPECT_EQ(decoded->target().yaw(), 0.2);
  EXPECT_EQ(decoded->position_tolerance(), 0.02);
  gps.deleteData(data);
}

TEST(IdlCodecCdr, GroundTruthSequenceValues) {
  robot::GroundTruth t;
  t.step(77);
  t.box_mass(3.0);
  for (int i = 0; i < 3; ++i) {
    robot::Vector3 v;
    v.x(0.1 * i);
    v.y(-0.1 * i);
    v.z(0.0);
    t.box_floor_contacts().push_back(v);
  }
  t.box_body_contact_force(12.5);
  t.box_body_contact_link("r_wrist_yaw");
  t.fell(false);
  const Bytes bytes = SerializeObject<robot::GroundTruthPubSubType>(t);
  const Type& type = Project().Get("pivot::robot::GroundTruth");
  const Json j = Decode(type, bytes);
  ASSERT_EQ(j["box_floor_contacts"].size(), 3u);
  EXPECT_EQ(j["box_floor_contacts"][2]["x"].get<double>(), 0.1 * 2);
  EXPECT_EQ(j["box_mass"], 3.0);
  EXPECT_EQ(j["box_body_contact_force"], 12.5);
  EXPECT_EQ(j["box_body_contact_link"], "r_wrist_yaw");
  EXPECT_EQ(j["fell"], false);
  EXPECT_EQ(Encode(type, j), bytes);
}

TEST(IdlCodecCdr, WiderSubsetValues) {
  codec_test::All a;
  a.b(true);
  a.o(200);
  a.c('z');
  a.s(-12345);
  a.us(54321);
  a.l(-7);
  a.ul(4000000000u);
  a.ll(-(int64_t{1} << 60));
  a.ull(18446744073709551615ull);
  a.f(1.5f);
  a.d(std::nan(""));
  a.str("unbounded");
  a.bstr("eight ch");
  a.name("sixteen");
  a.color(codec_test::BLUE);
  a.colors({codec_test::GREEN, codec_test::RED});
  a.v({1, 2, 3});
  a.grid()[2][6] = 42.0;
  a.longs({1, -2, 3});
  a.after_empty(5);
  a.strs({"", "x", "yz"});
  codec_test::inner::Point p;
  p.x(0.5f);
  p.y(-0.5f);
  a.points({p, p});
  a.nested({{1, 2}, {}, {3}});
  a.pts()[1][0] = p;
  a.color_seq({codec_test::RED, codec_test::BLUE});
  a.flags({true, false, true});
  a.i8(-100);
  a.u8(250);
  a.vecs({{1, 2, 3}, {4, 5, 6}});
  const Bytes bytes = SerializeObject<codec_test::AllPubSubType>(a);
  const Type& type = TestTypes().Get("pivot::codec_test::All");
  const Json j = Decode(type, bytes);
  EXPECT_EQ(j["b"], true);
  EXPECT_EQ(j["o"], 200);
  EXPECT_EQ(j["c"], "z");
  EXPECT_EQ(j["s"], -12345);
  EXPECT_EQ(j["ul"], 4000000000u);
  EXPECT_EQ(j["ll"].get<int64_t>(), -(int64_t{1} << 60));
  EXPECT_EQ(j["ull"].get<uint64_t>(), 18446744073709551615ull);
  EXPECT_EQ(j["f"], 1.5);
  EXPECT_EQ(j["d"], "NaN");
  EXPECT_EQ(j["bstr"], "eight ch");
  EXPECT_EQ(j["color"], "BLUE");
  EXPECT_EQ(j["colors"], Json({"GREEN", "RED"}));
  EXPECT_EQ(j["v"], Json({1.0, 2.0, 3.0}));
  ASSERT_EQ(j["grid"].size(), 3u);
  ASSERT_EQ(j["grid"][2].size(), 7u);
  EXPECT_EQ(j["grid"][2][6], 42.0);
  EXPECT_EQ(j["longs"], Json({1, -2, 3}));
  EXPECT_EQ(j["empty_doubles"], Json::array());
  EXPECT_EQ(j["after_empty"], 5);
  EXPECT_EQ(j["strs"], Json({"", "x", "yz"}));
  EXPECT_EQ(j["points"][1]["y"], -0.5);
  EXPECT_EQ(j["nested"], Json({Json({1, 2}), Json::array(), Json({3})}));
  EXPECT_EQ(j["pts"][1][0]["x"], 0.5);
  EXPECT_EQ(j["color_seq"], Json({"RED", "BLUE"}));
  EXPECT_EQ(j["flags"], Json({true, false, true}));
  EXPECT_EQ(j["i8"], -100);
  EXPECT_EQ(j["u8"], 250);
  EXPECT_EQ(j["vecs"][1], Json({4.0, 5.0, 6.0}));
  EXPECT_EQ(HexDump(Encode(type, j)), HexDump(bytes));

  codec_test::StringArray sa;
  sa.before(1);
  sa.names({"first", ""});
  sa.bounded()[1][0] = "abcd";
  sa.after(2.5);
  const Bytes sab = SerializeObject<codec_test::StringArrayPubSubType>(sa);
  const Type& sat = TestTypes().Get("pivot::codec_test::StringArray");
  const Json saj = Decode(sat, sab);
  EXPECT_EQ(saj["names"], Json({"first", ""}));
  EXPECT_EQ(saj["bounded"], Json::array({Json::array({"", ""}), Json::array({"abcd", ""})}));
  EXPECT_EQ(saj["after"], 2.5);
  EXPECT_EQ(HexDump(Encode(sat, saj)), HexDump(sab));

  codec_test::Derived d;
  d.tag(9);
  d.big(1ull << 63);
  d.c('\x01');
  d.id(-5);
  const Bytes db = SerializeObject<codec_test::DerivedPubSubType>(d);
  const Type& dt = TestTypes().Get("pivot::codec_test::Derived");
  const Json dj = Decode(dt, db);
  EXPECT_EQ(dj, (Json{{"tag", 9}, {"big", 1ull << 63}, {"c", "\x01"}, {"id", -5}}));
  EXPECT_EQ(Encode(dt, dj), db);
  EXPECT_EQ(ComputeKeyHash(dt, dj), GeneratedKey(G<codec_test::DerivedPubSubType>("Derived"), &d, false));
}

// ---- robustness -----------------------------------------------------------------------------

TEST(IdlCodecCdr, TruncatedPayloadsAreErrorsNeverCrashes) {
  for (const TypeRegistry* reg : {&Project(), &TestTypes()}) {
    RandomSample random(1234);
    for (const Type* type : reg->Structs()) {
      SCOPED_TRACE(type->name);
      const Bytes full = Encode(*type, random.Of(*type));
      for (size_t n = 0; n < full.size(); ++n) {
        // A copy of exactly n bytes, so a read past the end is a real overrun under ASan.
        const Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
        try {
          Decode(*type, cut.data(), cut.size());
          ADD_FAILURE() << "prefix of " << n << " of " << full.size() << " bytes decoded";
        } catch (const CdrError& e) {
          EXPECT_NE(std::string(e.what()).find(n < 4 ? "header" : "truncated"), std::string::npos)
              << e.what();
        }
      }
    }
  }
}

TEST(IdlCodecCdr, CorruptPayloadsAreErrorsNeverCrashes) {
  std::mt19937 rng(99);
  int errors = 0;
  for (const TypeRegistry* reg : {&Project(), &TestTypes()}) {
    RandomSample random(4321);
    for (const Type* type : reg->Structs()) {
      const Bytes good = Encode(*type, random.Of(*type));
      for (int trial = 0; trial < 300; ++trial) {
        Bytes bad = good;
        const int flips = 1 + static_cast<int>(rng() % 4);
        for (int k = 0; k < flips; ++k) {
          const size_t at = 4 + rng() % (bad.size() - 4);
          bad[at] = static_cast<uint8_t>(rng());
        }
        try {
          Decode(*type, bad);
        } catch (const CdrError&) {
          ++errors;
        }
      }
    }
  }
  EXPECT_GT(errors, 0);  // some corruptions (lengths, counts, booleans) must be caught
}

TEST(IdlCodecCdr, HugeDeclaredSizesDoNotAllocate) {
  const TypeRegistry reg = TypeRegistry::FromSources(
      {{"h.idl", "struct H { double big[100000][100000]; }; struct S { sequence<double> s; };"}});
  const Bytes tiny = {0x00, 0x01, 0x00, 0x00, 1, 2, 3, 4, 5, 6, 7, 8};
  EXPECT_THROW(Decode(reg.Get("H"), tiny), CdrError);
  const Bytes count = {0x00, 0x01, 0x00, 0x00, 0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0};
  EXPECT_THROW(Decode(reg.Get("S"), count), CdrError);
}

TEST(IdlCodecCdr, DecodeErrorsNameTheField) {
  const Type& type = Project().Get("pivot::robot::GroundTruth");
  Json sample = RandomSample(5).Of(type);
  sample["box_floor_contacts"] = Json::array();
  Bytes bytes = Encode(type, sample);
  // Count of box_floor_contacts sits right before the final boolean: make it 9 (> bound 8).
  const size_t count_at = bytes.size() - 1 - 4;  // after 8-aligned doubles: count, boolean
  Bytes over = bytes;
  over[count_at] = 9;
  try {
    Decode(type, over);
    FAIL();
  } catch (const CdrError& e) {
    EXPECT_EQ(e.path(), "box_floor_contacts");
    EXPECT_NE(e.problem().find("bound 8"), std::string::npos) << e.what();
  }
  Bytes bad_bool = bytes;
  bad_bool.back() = 2;
  try {
    Decode(type, bad_bool);
    FAIL();
  } catch (const CdrError& e) {
    EXPECT_EQ(e.path(), "fell");
    EXPECT_EQ(e.offset(), bytes.size() - 1);
  }
  Bytes pl = bytes;
  pl[1] = 0x03;
  EXPECT_THROW(Decode(type, pl), CdrError);
  DecodeOptions strict;
  strict.allow_trailing_bytes = false;
  Bytes padded = bytes;
  padded.push_back(0);
  EXPECT_NO_THROW(Decode(type, padded));
  EXPECT_THROW(Decode(type, padded, strict), CdrError);
}

TEST(IdlCodecCdr, EncodeErrorsNameTheFieldPath) {
  const Type& type = Project().Get("pivot::robot::RobotState");
  const Json good = RandomSample(8).Of(type);
  auto expect_error = [&](const Json& v, const std::string& path, const std::string& needle,
                          const EncodeOptions& options = {}) {
    try {
      Encode(type, v, options);
      ADD_FAILURE() << "no error for " << path;
    } catch (const CdrError& e) {
      EXPECT_EQ(e.path(), path) << e.what();
      EXPECT_NE(e.problem().find(needle), std::string::npos) << e.what();
      EXPECT_EQ(e.offset(), static_cast<size_t>(-1));
    }
  };
  Json v = good;
  v["ft"][2]["force"]["x"] = "strong";
  expect_error(v, "ft[2].force.x", "expected a number");
  v = good;
  v["q"].erase(29);
  expect_error(v, "q", "30 elements");
  v = good;
  v["ft"][1]["torque"].erase("z");
  expect_error(v, "ft[1].torque.z", "missing");
  EncodeOptions lenient;
  lenient.allow_missing_members = true;
  EXPECT_NO_THROW(Encode(type, v, lenient));
  v = good;
  v["extra"] = 1;
  expect_error(v, "", "no member 'extra'");
  lenient.allow_unknown_members = true;
  EXPECT_NO_THROW(Encode(type, v, lenient));
  v = good;
  v["step"] = -1;
  expect_error(v, "step", "out of range");
  v = good;
  v["holding"] = "yes";
  expect_error(v, "holding", "expected a boolean");
  v = good;
  v["step"] = 1.5;
  expect_error(v, "step", "expected an integer");

  const Type& goal = Project().Get("pivot::api::GoalState");
  Json g = RandomSample(3).Of(goal);
  g["status"] = "GOAL_MAYBE";
  try {
    Encode(goal, g);
    FAIL();
  } catch (const CdrError& e) {
    EXPECT_EQ(e.path(), "status");
    EXPECT_NE(e.problem().find("GOAL_SUCCEEDED"), std::string::npos) << e.what();
  }
  g["status"] = 3;  // enumerator by value
  EXPECT_EQ(Decode(goal, Encode(goal, g))["status"], "GOAL_SUCCEEDED");
  g["goal_id"] = std::string(65, 'x');
  try {
    Encode(goal, g);
    FAIL();
  } catch (const CdrError& e) {
    EXPECT_EQ(e.path(), "goal_id");
    EXPECT_NE(e.problem().find("bound 64"), std::string::npos);
  }
}

TEST(IdlCodecCdr, MissingMembersDefaultLikeGeneratedConstructor) {
  const Type& type = Project().Get("pivot::robot::GroundTruth");
  EncodeOptions lenient;
  lenient.allow_missing_members = true;
  robot::GroundTruth empty;
  EXPECT_EQ(Encode(type, Json::object(), lenient),
            SerializeObject<robot::GroundTruthPubSubType>(empty));
  const Type& all = TestTypes().Get("pivot::codec_test::All");
  codec_test::All all_empty;
  EXPECT_EQ(HexDump(Encode(all, Json::object(), lenient)),
            HexDump(SerializeObject<codec_test::AllPubSubType>(all_empty)));
}

TEST(IdlCodecCdr, SpecialFloatsAndOddInputs) {
  const TypeRegistry reg = TypeRegistry::FromSources({{"f.idl",
      "struct F { float f; double d; char c; string s; };"}});
  const Type& t = reg.Get("F");
  Json v = {{"f", "-Infinity"}, {"d", nullptr}, {"c", 65}, {"s", "caf\xC3\xA9"}};
  const Json j = Decode(t, Encode(t, v));
  EXPECT_EQ(j["f"], "-Infinity");
  EXPECT_EQ(j["d"], "NaN");
  EXPECT_EQ(j["c"], "A");
  EXPECT_EQ(j["s"], "caf\xC3\xA9");
  // A string with bytes that are not UTF-8 decodes to something printable.
  Bytes b = Encode(t, Json{{"f", 1}, {"d", 2}, {"c", "x"}, {"s", "ab"}});
  b[b.size() - 2] = 0xFF;  // 'b' -> invalid byte
  const Json bad = Decode(t, b);
  EXPECT_EQ(bad["s"], "a\xEF\xBF\xBD");
  EXPECT_NO_THROW(bad.dump());
  // A zero string length (some writers send it for "") is read as empty.
  const TypeRegistry sreg = TypeRegistry::FromSources({{"s.idl", "struct S { string s; long x; };"}});
  const Bytes zero = {0x00, 0x01, 0x00, 0x00, 0, 0, 0, 0, 7, 0, 0, 0};
  EXPECT_EQ(Decode(sreg.Get("S"), zero), (Json{{"s", ""}, {"x", 7}}));
  // XCDR2 plain: 8-byte members aligned to 4.
  const TypeRegistry xreg = TypeRegistry::FromSources({{"x.idl", "struct X { long a; double b; };"}});
  Bytes x2 = {0x00, 0x07, 0x00, 0x00, 1, 0, 0, 0};
  const double one = 1.0;
  uint8_t raw[8];
  std::memcpy(raw, &one, 8);
  for (uint8_t c : raw) x2.push_back(c);
  EXPECT_EQ(Decode(xreg.Get("X"), x2), (Json{{"a", 1}, {"b", 1.0}}));
}

}  // namespace
}  // namespace pivot::idl_codec
