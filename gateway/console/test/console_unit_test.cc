// Unit tests of the console's pure parts: Foxglove protocol messages, the bounded send queue,
// and the decoding of client commands.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "pivot/console/bounded_queue.h"
#include "pivot/console/command_codec.h"
#include "pivot/console/protocol.h"
#include "pivot/console/robot_view.h"
#include "pivot/idl_codec/idl_codec.h"

namespace pivot::console {
namespace {

using nlohmann::json;

TEST(Protocol, ServerMessagesFollowTheSpec) {
  const json info = json::parse(ServerInfoJson("srv", {"clientPublish"}, {"cdr"}, "7"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["capabilities"], json::array({"clientPublish"}));
  EXPECT_EQ(info["supportedEncodings"], json::array({"cdr"}));
  EXPECT_EQ(info["sessionId"], "7");
  ChannelInfo c{3, "pivot/robot/state", "cdr", "pivot::robot::RobotState", "module pivot {};", "omgidl"};
  const json adv = json::parse(AdvertiseJson({c}));
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 1u);
  EXPECT_EQ(adv["channels"][0]["id"], 3);
  EXPECT_EQ(adv["channels"][0]["topic"], "pivot/robot/state");
  EXPECT_EQ(adv["channels"][0]["encoding"], "cdr");
  EXPECT_EQ(adv["channels"][0]["schemaName"], "pivot::robot::RobotState");
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "omgidl");
  const json st = json::parse(StatusJson(StatusLevel::kError, "bad \xff byte"));
  EXPECT_EQ(st["op"], "status");
  EXPECT_EQ(st["level"], 2);
  EXPECT_EQ(json::parse(UnadvertiseJson({1, 2}))["channelIds"], json::array({1, 2}));
}

TEST(Protocol, MessageDataFrameIsOpcodeSubscriptionTimestampPayloadLittleEndian) {
  const uint8_t payload[] = {0xaa, 0xbb};
  const std::string f = MessageDataFrame(0x01020304u, 0x1122334455667788ull, payload, 2);
  ASSERT_EQ(f.size(), 15u);
  const auto* b = reinterpret_cast<const uint8_t*>(f.data());
  EXPECT_EQ(b[0], 0x01);
  EXPECT_EQ(b[1], 0x04);
  EXPECT_EQ(b[4], 0x01);
  EXPECT_EQ(b[5], 0x88);
  EXPECT_EQ(b[12], 0x11);
  EXPECT_EQ(b[13], 0xaa);
  EXPECT_EQ(b[14], 0xbb);
}

TEST(Protocol, ParsesClientRequests) {
  auto r = ParseClientText(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":5},{"id":1,"channelId":6}]})");
  const auto& s = std::get<SubscribeRequest>(r);
  ASSERT_EQ(s.subscriptions.size(), 2u);
  EXPECT_EQ(s.subscriptions[1], std::make_pair(1u, 6u));
  r = ParseClientText(R"({"op":"unsubscribe","subscriptionIds":[4]})");
  EXPECT_EQ(std::get<UnsubscribeRequest>(r).subscription_ids, std::vector<uint32_t>{4});
  r = ParseClientText(
      R"({"op":"advertise","channels":[{"id":2,"topic":"pivot/api/goal","encoding":"cdr","schemaName":"pivot::api::MoveBoxGoal"}]})");
  const auto& a = std::get<ClientAdvertiseRequest>(r);
  ASSERT_EQ(a.channels.size(), 1u);
  EXPECT_EQ(a.channels[0].topic, "pivot/api/goal");
  EXPECT_EQ(a.channels[0].schema_name, "pivot::api::MoveBoxGoal");
  r = ParseClientText(R"({"op":"unadvertise","channelIds":[2]})");
  EXPECT_EQ(std::get<ClientUnadvertiseRequest>(r).channel_ids, std::vector<uint32_t>{2});
}

TEST(Protocol, BadRequestsThrowWithAReason) {
  auto msg = [](const std::string& text) {
    try {
      ParseClientText(text);
    } catch (const ProtocolError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("{not json").find("malformed JSON"), std::string::npos);
  EXPECT_NE(msg("[1,2]").find("JSON object"), std::string::npos);
  EXPECT_NE(msg(R"({"op":"getParameters"})").find("unsupported operation"), std::string::npos);
  EXPECT_NE(msg(R"({"op":"subscribe"})").find("missing field \"subscriptions\""), std::string::npos);
  EXPECT_NE(msg(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})").find("out of range"),
            std::string::npos);
  EXPECT_NE(msg(R"({"op":"subscribe","subscriptions":[{"id":"a","channelId":1}]})").find("integer"),
            std::string::npos);
  EXPECT_NE(msg(R"({"op":"advertise","channels":[{"id":1,"encoding":"cdr"}]})").find("topic"), std::string::npos);
  const uint8_t bad_op[] = {0x02, 0, 0, 0, 0};
  EXPECT_THROW(ParseClientBinary(bad_op, 5), ProtocolError);
  EXPECT_THROW(ParseClientBinary(bad_op, 0), ProtocolError);
  const uint8_t short_frame[] = {0x01, 0, 0};
  EXPECT_THROW(ParseClientBinary(short_frame, 3), ProtocolError);
  const uint8_t ok[] = {0x01, 7, 0, 0, 0, 9};
  const auto m = ParseClientBinary(ok, 6);
  EXPECT_EQ(m.channel_id, 7u);
  EXPECT_EQ(m.size, 1u);
  EXPECT_EQ(m.payload[0], 9);
}

TEST(BoundedQueue, DropsTheOldestExpendableItemFirst) {
  BoundedQueue<int> q(3, 0);
  EXPECT_EQ(q.Push(1, 1, true), 0u);
  EXPECT_EQ(q.Push(2, 1, false), 0u);  // an event
  EXPECT_EQ(q.Push(3, 1, true), 0u);
  EXPECT_EQ(q.Push(4, 1, true), 1u);   // drops 1 (oldest expendable)
  EXPECT_EQ(q.Push(5, 1, true), 1u);   // drops 3; the event stays
  EXPECT_EQ(q.dropped(), 2u);
  auto all = q.TakeAll();
  EXPECT_EQ(std::vector<int>(all.begin(), all.end()), (std::vector<int>{2, 4, 5}));
  EXPECT_TRUE(q.empty());
}

TEST(BoundedQueue, ByteLimitAndEventsOnly) {
  BoundedQueue<int> q(100, 10);
  q.Push(1, 6, true);
  q.Push(2, 6, true);  // 12 > 10: drops 1
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.bytes(), 6u);
  q.Push(3, 50, true);  // larger than the limit alone: queued alone
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.Pop(), 3);
  BoundedQueue<int> events(2, 0);
  events.Push(1, 1, false);
  events.Push(2, 1, false);
  events.Push(3, 1, false);  // nothing expendable: the oldest goes
  EXPECT_EQ(events.Pop(), 2);
  EXPECT_EQ(events.Pop(), 3);
}

std::vector<uint8_t> Bytes(const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); }

TEST(CommandCodec, JsonGoalBecomesATypedSample) {
  const auto b = Bytes(R"({"goal_id":"g1","target":{"x":1.5,"y":-0.25,"yaw":0.1},"position_tolerance":0,"yaw_tolerance":0.05})");
  const Command c = DecodeCommand(kGoalTopic, "json", b.data(), b.size());
  const auto& g = std::get<pivot::api::MoveBoxGoal>(c);
  EXPECT_EQ(g.goal_id().to_string(), "g1");
  EXPECT_DOUBLE_EQ(g.target().x(), 1.5);
  EXPECT_DOUBLE_EQ(g.target().y(), -0.25);
  EXPECT_DOUBLE_EQ(g.target().yaw(), 0.1);
  EXPECT_DOUBLE_EQ(g.yaw_tolerance(), 0.05);
  EXPECT_NE(Describe(c).find("g1"), std::string::npos);
}

TEST(CommandCodec, CdrCancelAndNonFiniteGoalPassThroughForTheGatewayToJudge) {
  const auto& types = pivot::idl_codec::ProjectTypes();
  const auto cdr = pivot::idl_codec::Encode(types.Get("pivot::api::CancelGoal"), json{{"goal_id", "g2"}});
  const Command c = DecodeCommand(kCancelTopic, "cdr", cdr.data(), cdr.size());
  EXPECT_EQ(std::get<pivot::api::CancelGoal>(c).goal_id().to_string(), "g2");
  // NaN is a well-formed double: the operator gateway rejects it with its own reason.
  const auto nan_goal = pivot::idl_codec::Encode(
      types.Get("pivot::api::MoveBoxGoal"),
      json{{"goal_id", "g3"}, {"target", {{"x", "NaN"}, {"y", 0}, {"yaw", 0}}}, {"position_tolerance", 0}, {"yaw_tolerance", 0}});
  const Command n = DecodeCommand(kGoalTopic, "cdr", nan_goal.data(), nan_goal.size());
  EXPECT_TRUE(std::isnan(std::get<pivot::api::MoveBoxGoal>(n).target().x()));
}

TEST(CommandCodec, MalformedPayloadsAreRefusedWithAReason) {
  auto err = [](const std::string& topic, const std::string& enc, const std::string& text) {
    const auto b = Bytes(text);
    try {
      DecodeCommand(topic, enc, b.data(), b.size());
    } catch (const CommandError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(err("pivot/robot/command", "json", "{}").find("not allowed"), std::string::npos);
  EXPECT_NE(err(kGoalTopic, "protobuf", "{}").find("unsupported encoding"), std::string::npos);
  EXPECT_NE(err(kGoalTopic, "json", "{oops").find("not valid JSON"), std::string::npos);
  EXPECT_NE(err(kGoalTopic, "json", R"({"goal_id":"g"})").find("target"), std::string::npos);
  EXPECT_NE(err(kCancelTopic, "json", R"({"goal_id":"g","extra":1})").find("extra"), std::string::npos);
  EXPECT_NE(err(kCancelTopic, "json", R"({"goal_id":")" + std::string(65, 'a') + "\"}").find("goal_id"),
            std::string::npos);
  EXPECT_NE(err(kCancelTopic, "cdr", std::string("\x00\x01\x00\x00\xff\xff", 6)).find("CancelGoal"),
            std::string::npos);
  EXPECT_NE(err(kCancelTopic, "json", R"({"goal_id":5})").find("goal_id"), std::string::npos);
}

// Standing half-sitting (soles at z = 0 around the origin): the view puts the soles there.
TEST(RobotView, SolesOnTheFloorAndEveryLinkFromForwardKinematics) {
  namespace rm = pivot::robot_model;
  const rm::Model model = rm::LoadModel(rm::DefaultUrdfPath());
  const rm::ConfigVector q = rm::StandingConfiguration(model, rm::Model::HalfSitting());
  std::array<double, 30> joints{};
  for (int i = 0; i < 30; ++i) joints[static_cast<size_t>(i)] = q[7 + i];
  RobotView view(model);
  const json v = json::parse(view.Json(joints, {q[0], q[1], q[2]}, {q[3], q[4], q[5], q[6]}, 1.5));
  EXPECT_DOUBLE_EQ(v["stamp"].get<double>(), 1.5);
  EXPECT_EQ(v["links"].size(), static_cast<size_t>(model.num_bodies() - 1));
  ASSERT_EQ(v["feet"].size(), 2u);
  double mean_y[2] = {0, 0};
  for (int f = 0; f < 2; ++f) {
    ASSERT_EQ(v["feet"][f].size(), 4u);
    for (const auto& c : v["feet"][f]) {
      EXPECT_NEAR(c[2].get<double>(), 0.0, 1e-6);
      mean_y[f] += c[1].get<double>() / 4;
    }
  }
  EXPECT_LT(mean_y[0], 0.0);  // right sole on the right (-y)
  EXPECT_GT(mean_y[1], 0.0);
  EXPECT_NEAR(mean_y[0] + mean_y[1], 0.0, 1e-6);
  EXPECT_GT(v["com"][2].get<double>(), 0.5);
  EXPECT_FALSE(RobotViewJsonSchema().empty());
  EXPECT_TRUE(json::parse(RobotViewJsonSchema()).is_object());
}

}  // namespace
}  // namespace pivot::console
