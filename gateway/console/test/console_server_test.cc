// ConsoleServer in one process over real DDS (domain 74) and real sockets: HTTP files, the
// Foxglove handshake, channels and data frames, client publishing into a typed Fast DDS reader,
// bad input answered with error statuses, and clients that stall or vanish.
#include <gtest/gtest.h>

#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <pivot_idl/operator_apiPubSubTypes.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/console/protocol.h"
#include "pivot/console/server.h"
#include "pivot/idl_codec/idl_codec.h"
#include "pivot/mesh/profiles.h"

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr int kDomain = 74;

struct Frame {
  bool text = false;
  std::string data;
};

// A small WebSocket client (Boost.Beast): synchronous handshake and writes, one read always
// pending, frames collected as they come, waited for with a deadline.
class WsClient {
 public:
  WsClient(uint16_t port, const std::string& target, bool subprotocol = true) : ws_(ioc_) {
    tcp::resolver resolver(ioc_);
    net::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    if (subprotocol) {
      ws_.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
        req.set(http::field::sec_websocket_protocol, pivot::console::kSubprotocol);
      }));
    }
    websocket::response_type res;
    ws_.handshake(res, "127.0.0.1", target);
    accepted_protocol_ = std::string(res[http::field::sec_websocket_protocol]);
    StartRead();
  }
  const std::string& accepted_protocol() const { return accepted_protocol_; }

  void SendText(const std::string& s) {
    ws_.text(true);
    beast::error_code ec;
    ws_.write(net::buffer(s), ec);
  }
  void SendBinary(const std::string& s) {
    ws_.binary(true);
    beast::error_code ec;
    ws_.write(net::buffer(s), ec);
  }
  // Next frame, or nothing if none came within `timeout` or the connection ended.
  std::optional<Frame> Read(std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (frames_.empty() && !closed_ && Clock::now() < end) {
      ioc_.restart();
      ioc_.run_one_for(std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()) + 1ms);
    }
    if (frames_.empty()) return std::nullopt;
    Frame f = std::move(frames_.front());
    frames_.pop_front();
    return f;
  }
  bool closed() const { return closed_; }
  // Reads until `pred` accepts a frame (true) or the timeout passes.
  std::optional<Frame> ReadUntil(const std::function<bool(const Frame&)>& pred,
                                 std::chrono::milliseconds timeout = 10s) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      auto f = Read(std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()));
      if (!f) return std::nullopt;
      if (pred(*f)) return f;
    }
    return std::nullopt;
  }
  std::optional<json> ReadStatus() {
    auto f = ReadUntil([](const Frame& fr) { return fr.text && json::parse(fr.data).value("op", "") == "status"; });
    if (!f) return std::nullopt;
    return json::parse(f->data);
  }
  // Waits for an advertise of `topic`; returns its channel.
  std::optional<json> WaitForChannel(const std::string& topic) {
    auto f = ReadUntil([&](const Frame& fr) {
      if (!fr.text) return false;
      const json j = json::parse(fr.data);
      if (j.value("op", "") != "advertise") return false;
      for (const auto& c : j["channels"]) {
        if (c["topic"] == topic) return true;
      }
      return false;
    });
    if (!f) return std::nullopt;
    const json advertise = json::parse(f->data);
    for (const auto& c : advertise["channels"]) {
      if (c["topic"] == topic) return c;
    }
    return std::nullopt;
  }
  void CloseAbruptly() {
    beast::error_code ec;
    ws_.next_layer().close(ec);
  }
  tcp::socket& socket() { return ws_.next_layer(); }

 private:
  void StartRead() {
    ws_.async_read(buffer_, [this](beast::error_code ec, size_t) {
      if (ec) {
        closed_ = true;
        close_reason_ = ec.message();
        return;
      }
      frames_.push_back(Frame{ws_.got_text(), beast::buffers_to_string(buffer_.data())});
      buffer_.consume(buffer_.size());
      StartRead();
    });
  }

  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_;
  std::string accepted_protocol_;
  beast::flat_buffer buffer_;
  std::deque<Frame> frames_;
  bool closed_ = false;
  std::string close_reason_;

 public:
  const std::string& close_reason() const { return close_reason_; }
};

std::pair<int, std::string> HttpGet(uint16_t port, const std::string& target) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  tcp::resolver resolver(ioc);
  stream.connect(resolver.resolve("127.0.0.1", std::to_string(port)));
  http::request<http::empty_body> req{http::verb::get, target, 11};
  req.set(http::field::host, "127.0.0.1");
  http::write(stream, req);
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  http::read(stream, buf, res);
  return {static_cast<int>(res.result_int()), res.body()};
}

uint32_t Le32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(s[at + i]);
  return v;
}

std::string ClientMessage(uint32_t channel, const std::string& payload) {
  std::string out(1, '\x01');
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((channel >> (8 * i)) & 0xff));
  return out + payload;
}

// The mesh side of the test: a robot-state writer and a goal reader in a Node of their own.
class ConsoleServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    using pivot::mesh::Node;
    peer_ = std::make_unique<Node>(Node::Options::For("console_test_peer", kDomain));
    state_writer_ = &peer_->CreateWriter<pivot::robot::RobotStatePubSubType>("pivot/robot/state",
                                                                             pivot::mesh::profile::kStream);
    goal_reader_ = &peer_->CreateReader<pivot::api::MoveBoxGoalPubSubType>(
        "pivot/api/goal", pivot::mesh::profile::kEvent,
        [this](const pivot::api::MoveBoxGoal& g, const pivot::mesh::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          goals_.push_back(g);
        });
    auto o = Node::Options::For("console_test_view", kDomain);
    o.on_discovery = [this](const pivot::mesh::DiscoveredEndpoint& e) { watcher_.OnDiscovery(e); };
    view_ = std::make_unique<Node>(o);
    publish_ = std::make_unique<Node>(Node::Options::For("console_test_publish", kDomain));
  }
  void TearDown() override {
    StopWriting();
    server_.reset();
    view_.reset();
    publish_.reset();
    peer_.reset();
  }

  void StartServer(pivot::console::ConsoleOptions options = {}) {
    options.port = 0;
    options.poll_period_ms = 50;
    server_ = std::make_unique<pivot::console::ConsoleServer>(*view_, watcher_, *publish_, options);
    server_->Start();
  }

  // Publishes robot states (step = 1, 2, ...) from a thread until StopWriting().
  void StartWriting(std::chrono::microseconds period) {
    writing_ = true;
    writer_thread_ = std::thread([this, period] {
      pivot::robot::RobotState s;
      while (writing_) {
        s.step(s.step() + 1);
        s.stamp(static_cast<double>(s.step()) * 0.005);
        s.q()[0] = 0.001 * static_cast<double>(s.step());
        state_writer_->Write(s);
        written_ = s.step();
        std::this_thread::sleep_for(period);
      }
    });
  }
  void StopWriting() {
    writing_ = false;
    if (writer_thread_.joinable()) writer_thread_.join();
  }

  // Subscribes `client` to robot state as subscription `sub`; returns the channel.
  json SubscribeState(WsClient& client, uint32_t sub) {
    auto ch = client.WaitForChannel("pivot/robot/state");
    EXPECT_TRUE(ch.has_value()) << "pivot/robot/state never advertised; connection: "
                                << (client.closed() ? client.close_reason() : "open");
    if (!ch) return json();
    client.SendText(json{{"op", "subscribe"}, {"subscriptions", {{{"id", sub}, {"channelId", (*ch)["id"]}}}}}.dump());
    return *ch;
  }
  static bool IsData(const Frame& f, uint32_t sub) {
    return !f.text && f.data.size() >= 13 && f.data[0] == 0x01 && Le32(f.data, 1) == sub;
  }

  pivot::mesh::TopicWatcher watcher_;
  std::unique_ptr<pivot::mesh::Node> peer_, view_, publish_;
  pivot::mesh::Writer<pivot::robot::RobotStatePubSubType>* state_writer_ = nullptr;
  pivot::mesh::Reader<pivot::api::MoveBoxGoalPubSubType>* goal_reader_ = nullptr;
  std::unique_ptr<pivot::console::ConsoleServer> server_;
  std::mutex mutex_;
  std::vector<pivot::api::MoveBoxGoal> goals_;
  std::atomic<bool> writing_{false};
  std::atomic<uint64_t> written_{0};
  std::thread writer_thread_;
};

TEST_F(ConsoleServerTest, ServesThePageAndNothingOutsideIt) {
  StartServer();
  const auto [code, body] = HttpGet(server_->port(), "/");
  EXPECT_EQ(code, 200);
  EXPECT_NE(body.find("operator console"), std::string::npos);
  EXPECT_EQ(HttpGet(server_->port(), "/console.js").first, 200);
  EXPECT_EQ(HttpGet(server_->port(), "/no_such_file.js").first, 404);
  EXPECT_EQ(HttpGet(server_->port(), "/../CMakeLists.txt").first, 400);
  EXPECT_EQ(HttpGet(server_->port(), "/%2e%2e/CMakeLists.txt").first, 400);
  EXPECT_EQ(server_->Url(), "http://127.0.0.1:" + std::to_string(server_->port()) + "/");
}

TEST_F(ConsoleServerTest, StreamsCdrChannelsWithTheRecordingSchemas) {
  StartServer();
  StartWriting(2ms);
  WsClient client(server_->port(), "/");
  EXPECT_EQ(client.accepted_protocol(), pivot::console::kSubprotocol);
  auto info = client.ReadUntil([](const Frame& f) { return f.text; });
  ASSERT_TRUE(info);
  const json si = json::parse(info->data);
  EXPECT_EQ(si["op"], "serverInfo");
  EXPECT_EQ(si["capabilities"], json::array({"clientPublish"}));
  const json ch = SubscribeState(client, 7);
  ASSERT_FALSE(ch.is_null());
  EXPECT_EQ(ch["encoding"], "cdr");
  EXPECT_EQ(ch["schemaEncoding"], "omgidl");
  EXPECT_EQ(ch["schemaName"], "pivot::robot::RobotState");
  const auto& type = pivot::idl_codec::ProjectTypes().Get("pivot::robot::RobotState");
  EXPECT_EQ(ch["schema"], pivot::idl_codec::OmgIdlSchema(type));
  auto data = client.ReadUntil([](const Frame& f) { return IsData(f, 7); });
  ASSERT_TRUE(data);
  const std::string payload = data->data.substr(13);
  const json sample = pivot::idl_codec::Decode(type, reinterpret_cast<const uint8_t*>(payload.data()), payload.size());
  EXPECT_GE(sample["step"].get<uint64_t>(), 1u);
  EXPECT_DOUBLE_EQ(sample["q"][0].get<double>(), 0.001 * sample["step"].get<double>());
  // Unsubscribed: no more frames of it (drain what was in flight, then silence).
  client.SendText(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  StopWriting();
  while (client.Read(300ms)) {
  }
  EXPECT_FALSE(client.ReadUntil([](const Frame& f) { return IsData(f, 7); }, 300ms));
}

TEST_F(ConsoleServerTest, JsonModeCarriesTheSameSamplesAsJson) {
  StartServer();
  StartWriting(2ms);
  WsClient client(server_->port(), "/?encoding=json");
  const json ch = SubscribeState(client, 1);
  ASSERT_FALSE(ch.is_null());
  EXPECT_EQ(ch["encoding"], "json");
  auto data = client.ReadUntil([](const Frame& f) { return IsData(f, 1); });
  ASSERT_TRUE(data);
  const json sample = json::parse(data->data.substr(13));
  EXPECT_DOUBLE_EQ(sample["q"][0].get<double>(), 0.001 * sample["step"].get<double>());
  EXPECT_EQ(sample["q"].size(), 30u);
}

bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout = 10s) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return pred();
}

TEST_F(ConsoleServerTest, ClientGoalsArePublishedAsTypedSamples) {
  StartServer();
  ASSERT_TRUE(goal_reader_->WaitForWriters(1, 10s)) << "the console's goal writer never matched";
  ASSERT_TRUE(WaitFor([&] { return server_->MatchedReaders("pivot/api/goal") >= 1; }));
  EXPECT_EQ(server_->MatchedReaders("pivot/robot/state"), -1);
  WsClient client(server_->port(), "/");
  client.SendText(R"({"op":"advertise","channels":[{"id":3,"topic":"pivot/api/goal","encoding":"json","schemaName":"pivot::api::MoveBoxGoal"}]})");
  // Both sides report the match, yet a volatile reader may still skip a sample written before
  // it took the writer's first heartbeat: probe goals until one arrives, then the real one.
  auto arrived = [&](const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& g : goals_) {
      if (g.goal_id().to_string() == id) return true;
    }
    return false;
  };
  bool path_up = false;
  for (int i = 0; i < 20 && !path_up; ++i) {
    const std::string id = "probe-" + std::to_string(i);
    client.SendBinary(ClientMessage(
        3, R"({"goal_id":")" + id + R"(","target":{"x":0,"y":0,"yaw":0},"position_tolerance":0,"yaw_tolerance":0})"));
    path_up = WaitFor([&] { return arrived(id); }, 500ms);
  }
  ASSERT_TRUE(path_up) << "no probe goal reached the DDS reader";
  {
    std::lock_guard<std::mutex> lock(mutex_);
    goals_.clear();
  }
  const uint64_t published_before = server_->counters().published.load();
  client.SendBinary(ClientMessage(
      3, R"({"goal_id":"t-1","target":{"x":0.7,"y":-0.1,"yaw":0.2},"position_tolerance":0.01,"yaw_tolerance":0})"));
  ASSERT_TRUE(WaitFor([&] { return arrived("t-1"); })) << "the goal did not reach the DDS reader";
  std::lock_guard<std::mutex> lock(mutex_);
  ASSERT_EQ(goals_.size(), 1u);
  EXPECT_EQ(goals_[0].goal_id().to_string(), "t-1");
  EXPECT_DOUBLE_EQ(goals_[0].target().x(), 0.7);
  EXPECT_DOUBLE_EQ(goals_[0].target().y(), -0.1);
  EXPECT_DOUBLE_EQ(goals_[0].target().yaw(), 0.2);
  EXPECT_DOUBLE_EQ(goals_[0].position_tolerance(), 0.01);
  EXPECT_EQ(server_->counters().published.load(), published_before + 1);
}

TEST_F(ConsoleServerTest, BadInputGetsAnErrorStatusAndTheServerGoesOn) {
  pivot::console::ConsoleOptions options;
  options.max_message_bytes = 4096;
  StartServer(options);
  StartWriting(2ms);
  WsClient client(server_->port(), "/");
  const auto state_channel = client.WaitForChannel("pivot/robot/state");
  ASSERT_TRUE(state_channel);
  const struct {
    std::string what;
    std::function<void()> send;
    std::string expect;
  } cases[] = {
      {"malformed JSON", [&] { client.SendText("{\"op\": subscribe"); }, "malformed JSON"},
      {"not an object", [&] { client.SendText("42"); }, "JSON object"},
      {"unknown op", [&] { client.SendText(R"({"op":"getParameters","parameterNames":[]})"); }, "unsupported operation"},
      {"unknown channel", [&] { client.SendText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":4000}]})"); },
       "unknown channel id 4000"},
      {"oversized", [&] { client.SendText(std::string(20000, ' ')); }, "exceeds the limit of 4096"},
      {"bad binary opcode", [&] { client.SendBinary(std::string("\x07\x00", 2)); }, "opcode"},
      {"unadvertised channel", [&] { client.SendBinary(ClientMessage(99, "{}")); }, "unknown client channel id 99"},
      {"forbidden topic",
       [&] { client.SendText(R"({"op":"advertise","channels":[{"id":1,"topic":"pivot/robot/command","encoding":"json"}]})"); },
       "not allowed"},
      {"wrong schema name",
       [&] { client.SendText(R"({"op":"advertise","channels":[{"id":2,"topic":"pivot/api/goal","encoding":"json","schemaName":"geometry_msgs/Pose"}]})"); },
       "carries pivot::api::MoveBoxGoal"},
      {"incomplete goal",
       [&] {
         client.SendText(R"({"op":"advertise","channels":[{"id":5,"topic":"pivot/api/goal","encoding":"json"}]})");
         client.SendBinary(ClientMessage(5, R"({"goal_id":"x"})"));
       },
       "not a well-formed pivot::api::MoveBoxGoal"},
  };
  for (const auto& c : cases) {
    c.send();
    const auto status = client.ReadStatus();
    ASSERT_TRUE(status) << c.what << ": no status";
    EXPECT_EQ((*status)["level"], 2) << c.what;
    EXPECT_NE((*status)["message"].get<std::string>().find(c.expect), std::string::npos)
        << c.what << ": " << (*status)["message"];
  }
  // The same connection still works, and a frame far over the limit closes only that one.
  client.SendText(json{{"op", "subscribe"}, {"subscriptions", {{{"id", 11}, {"channelId", (*state_channel)["id"]}}}}}.dump());
  EXPECT_TRUE(client.ReadUntil([](const Frame& f) { return IsData(f, 11); }));
  WsClient rude(server_->port(), "/");
  rude.SendText(std::string(4096 * 16 + 100, ' '));
  EXPECT_FALSE(rude.ReadUntil([](const Frame& f) { return f.text && f.data.find("status") != std::string::npos; }, 2s));
  WsClient after(server_->port(), "/");
  SubscribeState(after, 1);
  EXPECT_TRUE(after.ReadUntil([](const Frame& f) { return IsData(f, 1); }));
  EXPECT_GE(server_->counters().bad_requests.load(), 10u);
  // Without the Foxglove subprotocol the handshake still succeeds, naming no subprotocol.
  WsClient plain(server_->port(), "/", /*subprotocol=*/false);
  EXPECT_EQ(plain.accepted_protocol(), "");
}

TEST_F(ConsoleServerTest, AStalledClientDropsItsOldestStatesAndOthersKeepUp) {
  pivot::console::ConsoleOptions options;
  options.client_queue_messages = 8;
  options.client_queue_bytes = 64 * 1024;
  StartServer(options);
  StartWriting(200us);
  WsClient stalled(server_->port(), "/");
  // A tiny receive buffer so the kernel fills up fast and the server has to queue and drop.
  int small = 4096;
  setsockopt(stalled.socket().native_handle(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  SubscribeState(stalled, 1);
  WsClient live(server_->port(), "/");
  SubscribeState(live, 2);
  ASSERT_TRUE(live.ReadUntil([](const Frame& f) { return IsData(f, 2); }));
  // The stalled client reads nothing while the mesh keeps writing; its queue overflows.
  ASSERT_TRUE(WaitFor([&] { return server_->counters().client_dropped.load() > 0; }, 30s))
      << "no drops after " << written_.load() << " samples";
  // The live client still receives fresh samples: one written after the drops began.
  const uint64_t mark = written_.load();
  const auto& type = pivot::idl_codec::ProjectTypes().Get("pivot::robot::RobotState");
  EXPECT_TRUE(live.ReadUntil([&](const Frame& f) {
    if (!IsData(f, 2)) return false;
    const std::string p = f.data.substr(13);
    return pivot::idl_codec::Decode(type, reinterpret_cast<const uint8_t*>(p.data()), p.size())["step"].get<uint64_t>() > mark;
  }, 20s));
  // A client that vanishes mid-stream is noticed and forgotten.
  const uint64_t before = server_->counters().clients.load();
  stalled.CloseAbruptly();
  EXPECT_TRUE(WaitFor([&] { return server_->counters().clients.load() == before - 1; }, 20s));
}

TEST_F(ConsoleServerTest, RefusesClientsBeyondTheLimitAndInvalidOptions) {
  pivot::console::ConsoleOptions options;
  options.max_clients = 1;
  StartServer(options);
  WsClient first(server_->port(), "/");
  ASSERT_TRUE(first.ReadUntil([](const Frame& f) { return f.text; }));
  EXPECT_THROW(WsClient(server_->port(), "/"), boost::system::system_error);
  pivot::console::ConsoleOptions bad;
  bad.bind = "not-an-address";
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("not-an-address"), std::string::npos);
  EXPECT_THROW(pivot::console::ConsoleServer(*view_, watcher_, *publish_, bad), pivot::mesh::MeshError);
}

}  // namespace
