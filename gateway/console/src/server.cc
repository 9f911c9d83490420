#include "pivot/console/server.h"

#include <algorithm>
#include <cctype>
#include <deque>
#include <cstdlib>
#include <future>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <pivot_idl/operator_apiPubSubTypes.h>
#include <pivot_idl/safetyPubSubTypes.h>

#include "pivot/bag/raw_types.h"
#include "pivot/console/bounded_queue.h"
#include "pivot/console/command_codec.h"
#include "pivot/console/protocol.h"
#include "pivot/console/robot_view.h"
#include "pivot/idl_codec/idl_codec.h"
#include "pivot/mesh/errors.h"
#include "pivot/mesh/latched_topics.h"
#include "pivot/mesh/profiles.h"

#ifndef PIVOT_CONSOLE_WEB_DIR
#define PIVOT_CONSOLE_WEB_DIR ""
#endif

namespace pivot::console {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
namespace codec = pivot::idl_codec;

// Topics whose every sample matters to an operator (a goal's terminal state, a plan); all
// others are state streams where a newer sample replaces an older one.
bool IsEventTopic(const std::string& topic) {
  return topic.rfind("pivot/api/", 0) == 0 || topic.rfind("pivot/safety/", 0) == 0 ||
         topic == "pivot/control/plan" || topic == "pivot/control/plan_result" ||
         topic == "pivot/control/command";
}

// Latched topics (pivot/mesh/latched_topics.h): a transient-local reader gets their history but
// cannot match a volatile writer, so these get both readers, and samples both deliver are passed
// on once.
using pivot::mesh::IsLatchedTopic;

std::string ContentType(const std::string& path) {
  auto ends = [&](const char* ext) {
    const std::string e = ext;
    return path.size() >= e.size() && path.compare(path.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".png")) return "image/png";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".json")) return "application/json";
  return "application/octet-stream";
}

// Only plain relative names of files in web/: no "..", no hidden files, no odd characters.
bool SafeWebPath(const std::string& p) {
  if (p.empty() || p.size() > 200 || p.front() == '/') return false;
  for (char c : p) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '.' || c == '_' || c == '-')) {
      return false;
    }
  }
  return p.find("..") == std::string::npos && p.find("/.") == std::string::npos && p.front() != '.';
}

struct Frame {
  std::shared_ptr<const std::string> data;
  bool binary = false;
};

struct Pending {
  uint32_t channel = 0;
  uint64_t timestamp_ns = 0;
  std::vector<uint8_t> bytes;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

bool ConsoleOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  boost::system::error_code ec;
  net::ip::make_address(bind, ec);
  if (ec) return fail("bind address '" + bind + "' is not an IP address");
  if (max_clients == 0) return fail("max_clients must be > 0");
  if (client_queue_messages == 0) return fail("client_queue_messages must be > 0");
  if (ingress_capacity == 0) return fail("ingress_capacity must be > 0");
  if (max_message_bytes < 1024) return fail("max_message_bytes must be at least 1024");
  if (poll_period_ms <= 0) return fail("poll_period_ms must be > 0");
  return true;
}

std::string DefaultWebDir() {
  if (const char* env = std::getenv("PIVOT_CONSOLE_WEB")) {
    if (*env) return env;
  }
  return PIVOT_CONSOLE_WEB_DIR;
}

class WsSession;

// Everything the DDS callbacks may touch: the ingress queue and a way to wake the I/O thread.
// Readers cannot be removed from a Node, so their callbacks hold this and find it closed after
// Stop() instead of reaching a destroyed server.
struct Ingress {
  std::mutex mutex;
  // Latched channels: (writer GUID, source time) of recent samples, to pass each on once.
  std::map<uint32_t, std::deque<std::pair<std::string, int64_t>>> recent;
  bool open = true;
  bool wake_posted = false;
  BoundedQueue<Pending> queue;
  std::function<void()> wake;  // posts Drain() to the I/O thread
  ConsoleCounters* counters = nullptr;
  explicit Ingress(size_t capacity) : queue(capacity, 0) {}
};

struct Channel {
  ChannelInfo info;  // as advertised with encoding "cdr"
  const codec::Type* type = nullptr;  // null for a synthesized channel
  bool synthetic = false;             // made here (robot view), JSON only, for json-mode clients
  bool expendable = true;
  bool has_last = false;  // last sample, handed to new subscribers (latched topics, slow rates)
  Pending last;
};

struct ConsoleServer::Impl : std::enable_shared_from_this<ConsoleServer::Impl> {
  Impl(pivot::mesh::Node& sub, pivot::mesh::TopicWatcher& w, pivot::mesh::Node& pub, ConsoleOptions o)
      : subscribe_node(sub), watcher(w), publish_node(pub), options(std::move(o)),
        acceptor(ioc), poll_timer(ioc),
        ingress(std::make_shared<Ingress>(options.ingress_capacity)) {}

  pivot::mesh::Node& subscribe_node;
  pivot::mesh::TopicWatcher& watcher;
  pivot::mesh::Node& publish_node;
  ConsoleOptions options;
  ConsoleCounters counters;

  net::io_context ioc;
  tcp::acceptor acceptor;
  net::steady_timer poll_timer;
  std::thread thread;
  uint16_t bound_port = 0;
  std::shared_ptr<std::function<void()>> poll_function;
  bool started = false;
  bool stopped = false;

  std::shared_ptr<Ingress> ingress;

  // I/O thread only, except `topics_mutex` guarded copies for Channels().
  std::vector<std::unique_ptr<Channel>> channels;  // channel id = index + 1
  std::set<std::string> subscribed_topics;
  std::set<std::string> warned_topics;
  mutable std::mutex topics_mutex;
  std::vector<std::string> topic_names;

  std::map<uint64_t, std::weak_ptr<WsSession>> sessions;
  uint64_t next_session = 1;

  // The page's robot view (robot_view.h), made from the latest state and controller status.
  std::unique_ptr<pivot::robot_model::Model> model;
  std::unique_ptr<RobotView> robot_view;
  uint32_t view_channel = 0, state_channel = 0, status_channel = 0;
  std::chrono::steady_clock::time_point last_view{};
  void EmitRobotView(const std::vector<std::shared_ptr<WsSession>>& live);

  pivot::mesh::Writer<pivot::api::MoveBoxGoalPubSubType>* goal_writer = nullptr;
  pivot::mesh::Writer<pivot::api::CancelGoalPubSubType>* cancel_writer = nullptr;
  pivot::mesh::Writer<pivot::safety::EStopPubSubType>* estop_writer = nullptr;

  void Accept();
  void Poll();
  void Drain();
  void Upgrade(beast::tcp_stream stream, http::request<http::string_body> req);
  std::vector<ChannelInfo> ChannelInfos(bool json_mode) const;
  static ChannelInfo ForMode(const ChannelInfo& info, bool json_mode);
  bool Publish(const Command& command, std::string* error);
  int MatchedReaders(const std::string& topic) const {
    if (topic == kGoalTopic) return goal_writer->MatchedReaders();
    if (topic == kCancelTopic) return cancel_writer->MatchedReaders();
    if (topic == kEStopTopic) return estop_writer->MatchedReaders();
    return -1;
  }
  void Broadcast(const std::function<void(WsSession&)>& fn);
};

// ---------------------------------------------------------------------------------------------
// A WebSocket client.

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(ConsoleServer::Impl& impl, beast::tcp_stream stream, bool json_mode, uint64_t id)
      : impl_(impl), ws_(std::move(stream)), json_mode_(json_mode), id_(id),
        queue_(impl.options.client_queue_messages, impl.options.client_queue_bytes) {}

  bool json_mode() const { return json_mode_; }

  void Start(http::request<http::string_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    // The client asked for the Foxglove subprotocol: say we speak it (a browser refuses a
    // response naming a subprotocol it did not ask for, so only then).
    const std::string offered(req[http::field::sec_websocket_protocol]);
    const bool foxglove = offered.find(kSubprotocol) != std::string::npos;
    ws_.set_option(websocket::stream_base::decorator([foxglove](websocket::response_type& res) {
      if (foxglove) res.set(http::field::sec_websocket_protocol, kSubprotocol);
      res.set(http::field::server, "pivot operator_console");
    }));
    ws_.read_message_max(impl_.options.max_message_bytes * 16);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) { self->OnAccept(ec); });
  }

  void SendText(std::string text) {
    Enqueue(Frame{std::make_shared<const std::string>(std::move(text)), false}, false);
  }

  void SendStatus(StatusLevel level, const std::string& message) {
    if (level == StatusLevel::kError) ++impl_.counters.bad_requests;
    spdlog::debug("console client {}: status {}: {}", id_, static_cast<int>(level), message);
    SendText(StatusJson(level, message));
  }

  // A sample of `channel` to every subscription of it on this connection. `json_text` is the
  // sample as JSON (json-mode connections only; null if it did not decode).
  void Deliver(const Channel& channel, const Pending& sample, const std::string* json_text) {
    for (const auto& [sub, ch] : subscriptions_) {
      if (ch == channel.info.id) SendData(sub, channel, sample, json_text);
    }
  }

  bool Subscribes(uint32_t channel) const {
    for (const auto& [sub, ch] : subscriptions_) {
      if (ch == channel) return true;
    }
    return false;
  }

  void Close() {
    if (closed_) return;
    closed_ = true;
    impl_.sessions.erase(id_);
    impl_.counters.clients = impl_.sessions.size();
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
    spdlog::info("console client {} disconnected", id_);
  }

 private:
  void OnAccept(beast::error_code ec) {
    if (ec) {
      spdlog::warn("console: WebSocket handshake failed: {}", ec.message());
      Close();
      return;
    }
    ++impl_.counters.connections;
    spdlog::info("console client {} connected ({})", id_, json_mode_ ? "json" : "cdr");
    SendText(ServerInfoJson(impl_.options.name, {"clientPublish"}, {"cdr", "json"},
                            std::to_string(id_)));
    const auto infos = impl_.ChannelInfos(json_mode_);
    if (!infos.empty()) SendText(AdvertiseJson(infos));
    Read();
  }

  void Read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, size_t n) {
      self->OnRead(ec, n);
    });
  }

  void OnRead(beast::error_code ec, size_t n) {
    if (ec) {
      if (ec != websocket::error::closed && ec != net::error::operation_aborted) {
        spdlog::info("console client {}: connection ended: {}", id_, ec.message());
      }
      Close();
      return;
    }
    if (n > impl_.options.max_message_bytes) {
      SendStatus(StatusLevel::kError, "message of " + std::to_string(n) + " bytes exceeds the limit of " +
                                          std::to_string(impl_.options.max_message_bytes) + " bytes");
    } else {
      const auto bytes = buffer_.data();
      const auto* data = static_cast<const uint8_t*>(bytes.data());
      try {
        if (ws_.got_text()) {
          HandleText(std::string_view(reinterpret_cast<const char*>(data), n));
        } else {
          HandleBinary(data, n);
        }
      } catch (const ProtocolError& e) {
        SendStatus(StatusLevel::kError, e.what());
      } catch (const CommandError& e) {
        SendStatus(StatusLevel::kError, e.what());
      } catch (const std::exception& e) {
        // Nothing a client sends may end the server: anything unforeseen becomes a status too.
        SendStatus(StatusLevel::kError, std::string("request failed: ") + e.what());
      }
    }
    buffer_.consume(buffer_.size());
    if (!closed_) Read();
  }

  void HandleText(std::string_view text) {
    const ClientRequest request = ParseClientText(text);
    if (const auto* s = std::get_if<SubscribeRequest>(&request)) {
      for (const auto& [sub, ch] : s->subscriptions) {
        if (ch == 0 || ch > impl_.channels.size() || (impl_.channels[ch - 1]->synthetic && !json_mode_)) {
          SendStatus(StatusLevel::kError, "subscribe: unknown channel id " + std::to_string(ch));
          continue;
        }
        if (subscriptions_.count(sub) != 0) {
          SendStatus(StatusLevel::kError, "subscribe: subscription id " + std::to_string(sub) + " is already in use");
          continue;
        }
        subscriptions_[sub] = ch;
        const Channel& channel = *impl_.channels[ch - 1];
        if (channel.has_last && channel.type != nullptr) {
          // The latest sample at once, so latched state (goal state, plan) shows without waiting.
          std::string json_text;
          if (json_mode_) {
            json_text = codec::Decode(*channel.type, channel.last.bytes)
                            .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
          }
          SendData(sub, channel, channel.last, json_mode_ ? &json_text : nullptr);
        }
      }
    } else if (const auto* u = std::get_if<UnsubscribeRequest>(&request)) {
      for (uint32_t sub : u->subscription_ids) {
        if (subscriptions_.erase(sub) == 0) {
          SendStatus(StatusLevel::kWarning, "unsubscribe: unknown subscription id " + std::to_string(sub));
        }
      }
    } else if (const auto* a = std::get_if<ClientAdvertiseRequest>(&request)) {
      for (const auto& c : a->channels) {
        const std::string type_name = PublishTypeName(c.topic);  // throws for other topics
        if (c.encoding != "cdr" && c.encoding != "json") {
          throw ProtocolError("advertise: channel " + std::to_string(c.id) + " on " + c.topic +
                              ": unsupported encoding '" + c.encoding + "' (use cdr or json)");
        }
        std::string slashed = type_name;
        for (size_t p; (p = slashed.find("::")) != std::string::npos;) slashed.replace(p, 2, "/");
        if (!c.schema_name.empty() && c.schema_name != type_name && c.schema_name != slashed) {
          throw ProtocolError("advertise: " + c.topic + " carries " + type_name + ", not '" +
                              c.schema_name + "'");
        }
        if (client_channels_.count(c.id) != 0) {
          throw ProtocolError("advertise: client channel id " + std::to_string(c.id) + " is already in use");
        }
        client_channels_[c.id] = c;
        spdlog::info("console client {} advertises {} ({})", id_, c.topic, c.encoding);
      }
    } else if (const auto* d = std::get_if<ClientUnadvertiseRequest>(&request)) {
      for (uint32_t id : d->channel_ids) {
        if (client_channels_.erase(id) == 0) {
          SendStatus(StatusLevel::kWarning, "unadvertise: unknown client channel id " + std::to_string(id));
        }
      }
    }
  }

  void HandleBinary(const uint8_t* data, size_t size) {
    const ClientMessageData m = ParseClientBinary(data, size);
    auto it = client_channels_.find(m.channel_id);
    if (it == client_channels_.end()) {
      throw ProtocolError("message on unknown client channel id " + std::to_string(m.channel_id) +
                          " (advertise it first)");
    }
    const Command command = DecodeCommand(it->second.topic, it->second.encoding, m.payload, m.size);
    std::string error;
    if (!impl_.Publish(command, &error)) throw CommandError(error);
    spdlog::info("console client {}: published {}", id_, Describe(command));
    if (impl_.MatchedReaders(it->second.topic) == 0) {
      // Written, but nobody listens: say so rather than let the operator wait for an answer.
      SendStatus(StatusLevel::kWarning, "published " + Describe(command) + ", but no reader of " +
                                            it->second.topic + " is on the mesh (is operator_gateway running?)");
    }
  }

  void SendData(uint32_t sub, const Channel& channel, const Pending& sample, const std::string* json_text) {
    const uint8_t* data = sample.bytes.data();
    size_t size = sample.bytes.size();
    if (json_mode_) {
      if (json_text == nullptr) return;
      data = reinterpret_cast<const uint8_t*>(json_text->data());
      size = json_text->size();
    }
    auto frame = std::make_shared<const std::string>(MessageDataFrame(sub, sample.timestamp_ns, data, size));
    ++impl_.counters.sent;
    Enqueue(Frame{std::move(frame), true}, channel.expendable);
  }

  void Enqueue(Frame frame, bool expendable) {
    if (closed_) return;
    const size_t size = frame.data->size();
    const size_t dropped = queue_.Push(std::move(frame), size, expendable);
    if (dropped > 0) impl_.counters.client_dropped += dropped;
    if (!writing_) Write();
  }

  void Write() {
    if (queue_.empty() || closed_) {
      writing_ = false;
      return;
    }
    writing_ = true;
    inflight_ = queue_.Pop();
    ws_.binary(inflight_.binary);
    ws_.async_write(net::buffer(*inflight_.data), [self = shared_from_this()](beast::error_code ec, size_t) {
      if (ec) {
        self->writing_ = false;
        self->Close();
        return;
      }
      self->inflight_ = Frame{};
      self->Write();
    });
  }

  ConsoleServer::Impl& impl_;
  websocket::stream<beast::tcp_stream> ws_;
  bool json_mode_;
  uint64_t id_;
  beast::flat_buffer buffer_;
  BoundedQueue<Frame> queue_;
  Frame inflight_;
  bool writing_ = false;
  bool closed_ = false;
  std::map<uint32_t, uint32_t> subscriptions_;  // subscription id -> channel id
  std::map<uint32_t, ClientChannel> client_channels_;
};

// ---------------------------------------------------------------------------------------------
// Plain HTTP: the page's files, and the WebSocket upgrade.

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(ConsoleServer::Impl& impl, tcp::socket socket) : impl_(impl), stream_(std::move(socket)) {}

  void Read() {
    parser_.emplace();
    parser_->body_limit(16 * 1024);
    parser_->header_limit(16 * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, size_t) {
      self->OnRead(ec);
    });
  }

 private:
  void OnRead(beast::error_code ec) {
    if (ec) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
      return;
    }
    http::request<http::string_body> req = parser_->release();
    if (websocket::is_upgrade(req)) {
      if (impl_.sessions.size() >= impl_.options.max_clients) {
        Respond(req, http::status::service_unavailable, "text/plain",
                "too many console clients (" + std::to_string(impl_.options.max_clients) + ")\n");
        return;
      }
      stream_.expires_never();
      impl_.Upgrade(std::move(stream_), std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      Respond(req, http::status::method_not_allowed, "text/plain", "only GET\n");
      return;
    }
    std::string target(req.target());
    const auto q = target.find('?');
    if (q != std::string::npos) target.resize(q);
    std::string rel = target.size() > 1 ? target.substr(1) : "index.html";
    if (!rel.empty() && rel.back() == '/') rel += "index.html";
    if (!SafeWebPath(rel)) {
      Respond(req, http::status::bad_request, "text/plain", "bad path\n");
      return;
    }
    const std::string web = impl_.options.web_dir.empty() ? DefaultWebDir() : impl_.options.web_dir;
    std::ifstream in(web + "/" + rel, std::ios::binary);
    if (!in) {
      Respond(req, http::status::not_found, "text/plain", "not found: /" + rel + "\n");
      return;
    }
    std::ostringstream body;
    body << in.rdbuf();
    Respond(req, http::status::ok, ContentType(rel), body.str());
  }

  void Respond(const http::request<http::string_body>& req, http::status status, const std::string& type,
               std::string body) {
    auto res = std::make_shared<http::response<http::string_body>>(status, req.version());
    res->set(http::field::server, "pivot operator_console");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    res->keep_alive(req.keep_alive());
    const bool head = req.method() == http::verb::head;
    res->body() = std::move(body);
    res->prepare_payload();
    if (head) res->body().clear();
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, size_t) {
      if (ec || !res->keep_alive()) {
        beast::error_code ignored;
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        return;
      }
      self->Read();
    });
  }

  ConsoleServer::Impl& impl_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

// ---------------------------------------------------------------------------------------------

ChannelInfo ConsoleServer::Impl::ForMode(const ChannelInfo& info, bool json_mode) {
  ChannelInfo out = info;
  if (json_mode) out.encoding = "json";
  return out;
}

std::vector<ChannelInfo> ConsoleServer::Impl::ChannelInfos(bool json_mode) const {
  std::vector<ChannelInfo> out;
  for (const auto& c : channels) {
    if (c->synthetic && !json_mode) continue;
    out.push_back(ForMode(c->info, json_mode));
  }
  return out;
}

void ConsoleServer::Impl::Broadcast(const std::function<void(WsSession&)>& fn) {
  std::vector<std::shared_ptr<WsSession>> live;
  for (auto& [id, weak] : sessions) {
    if (auto s = weak.lock()) live.push_back(std::move(s));
  }
  for (auto& s : live) fn(*s);
}

void ConsoleServer::Impl::Upgrade(beast::tcp_stream stream, http::request<http::string_body> req) {
  const std::string target(req.target());
  const bool json_mode = target.find("encoding=json") != std::string::npos;
  const uint64_t id = next_session++;
  auto session = std::make_shared<WsSession>(*this, std::move(stream), json_mode, id);
  sessions[id] = session;
  counters.clients = sessions.size();
  session->Start(std::move(req));
}

void ConsoleServer::Impl::Accept() {
  // Handlers live in this->ioc, which they never outlive: a plain `this` is safe here.
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec) {
      if (ec == net::error::operation_aborted) return;
      spdlog::warn("console: accept failed: {}", ec.message());
    } else {
      std::make_shared<HttpSession>(*this, std::move(socket))->Read();
    }
    if (acceptor.is_open()) Accept();
  });
}

void ConsoleServer::Impl::Poll() {
  for (const auto& t : watcher.Topics()) {
    if (t.writers == 0 || subscribed_topics.count(t.name) != 0) continue;
    if (pivot::bag::MatchesAny(options.exclude, t.name, false) ||
        !pivot::bag::MatchesAny(options.topics, t.name, true)) {
      continue;
    }
    const codec::Type* type = codec::ProjectTypes().Find(t.type_name);
    if (type == nullptr) {
      if (warned_topics.insert(t.name).second) {
        spdlog::warn("console: not offering '{}': type '{}' is not a project IDL type", t.name, t.type_name);
      }
      continue;
    }
    subscribed_topics.insert(t.name);
    auto channel = std::make_unique<Channel>();
    channel->info.id = static_cast<uint32_t>(channels.size() + 1);
    channel->info.topic = t.name;
    channel->info.encoding = "cdr";
    channel->info.schema_name = t.type_name;
    channel->info.schema = codec::OmgIdlSchema(*type);
    channel->info.schema_encoding = "omgidl";
    channel->type = type;
    channel->expendable = !IsEventTopic(t.name);
    const uint32_t id = channel->info.id;
    const bool latched = IsLatchedTopic(t.name);
    try {
      std::weak_ptr<Ingress> weak = ingress;
      auto on_sample = [weak, id, latched, expendable = channel->expendable](const pivot::mesh::RawSample& sample,
                                                                               const pivot::mesh::SampleMeta& meta) {
            auto in = weak.lock();
            if (!in) return;
            std::lock_guard<std::mutex> lock(in->mutex);
            if (!in->open) return;
            if (latched) {
              auto& recent = in->recent[id];
              const std::pair<std::string, int64_t> key(std::string(meta.publisher_guid), meta.source_timestamp_ns);
              if (std::find(recent.begin(), recent.end(), key) != recent.end()) return;
              recent.push_back(key);
              if (recent.size() > 256) recent.pop_front();
            }
            ++in->counters->received;
            const int64_t ts = meta.source_timestamp_ns > 0 ? meta.source_timestamp_ns : meta.reception_timestamp_ns;
            const size_t dropped = in->queue.Push(Pending{id, static_cast<uint64_t>(ts), sample.bytes},
                                                  sample.bytes.size(), expendable);
            in->counters->ingress_dropped += dropped;
            if (!in->wake_posted) {
              in->wake_posted = true;
              in->wake();
            }
          };
      const auto raw_type = pivot::bag::RawTypeFor(*type);
      // The record profile: every instance of a keyed topic (goals, plans), not the 10 of
      // Fast DDS's default limits that pivot.stream has.
      subscribe_node.CreateRawReader(t.name, raw_type, pivot::mesh::profile::kRecord, on_sample);
      if (latched) subscribe_node.CreateRawReader(t.name, raw_type, pivot::mesh::profile::kLatched, on_sample);
    } catch (const std::exception& e) {
      spdlog::warn("console: cannot subscribe to '{}': {}", t.name, e.what());
      continue;
    }
    spdlog::info("console: channel {} = {} [{}]", id, t.name, t.type_name);
    if (t.name == "pivot/robot/state" && t.type_name == "pivot::robot::RobotState") state_channel = id;
    if (t.name == "pivot/control/status" && t.type_name == "pivot::control::ControlStatus") status_channel = id;
    const ChannelInfo info = channel->info;
    channels.push_back(std::move(channel));
    {
      std::lock_guard<std::mutex> lock(topics_mutex);
      topic_names.push_back(t.name);
    }
    Broadcast([&info](WsSession& s) { s.SendText(AdvertiseJson({ForMode(info, s.json_mode())})); });
  }
}

void ConsoleServer::Impl::Drain() {
  std::deque<Pending> batch;
  {
    std::lock_guard<std::mutex> lock(ingress->mutex);
    ingress->wake_posted = false;
    batch = ingress->queue.TakeAll();
  }
  std::vector<std::shared_ptr<WsSession>> live;
  for (auto& [id, weak] : sessions) {
    if (auto s = weak.lock()) live.push_back(std::move(s));
  }
  for (auto& sample : batch) {
    Channel& channel = *channels[sample.channel - 1];
    std::optional<std::string> json_text;
    for (auto& s : live) {
      if (!s->Subscribes(channel.info.id)) continue;
      if (s->json_mode() && !json_text) {
        try {
          json_text = codec::Decode(*channel.type, sample.bytes).dump(-1, ' ', false,
                                                                     nlohmann::json::error_handler_t::replace);
        } catch (const std::exception& e) {
          spdlog::warn("console: {}: sample does not decode: {}", channel.info.topic, e.what());
          json_text = std::string();
        }
      }
      s->Deliver(channel, sample, json_text && !json_text->empty() ? &*json_text : nullptr);
    }
    channel.last = std::move(sample);
    channel.has_last = true;
  }
  if (!batch.empty()) EmitRobotView(live);
}

void ConsoleServer::Impl::EmitRobotView(const std::vector<std::shared_ptr<WsSession>>& live) {
  if (!robot_view || state_channel == 0 || status_channel == 0) return;
  const Channel& state = *channels[state_channel - 1];
  const Channel& status = *channels[status_channel - 1];
  if (!state.has_last || !status.has_last) return;
  // At most 20 Hz: a view for eyes, not for control.
  const auto now = std::chrono::steady_clock::now();
  if (now - last_view < std::chrono::milliseconds(50)) return;
  bool wanted = false;
  for (const auto& s : live) wanted = wanted || (s->json_mode() && s->Subscribes(view_channel));
  if (!wanted) return;
  last_view = now;
  std::string text;
  try {
    const nlohmann::json q = codec::Decode(*state.type, state.last.bytes)["q"];
    const nlohmann::json st = codec::Decode(*status.type, status.last.bytes);
    std::array<double, 30> joints{};
    std::array<double, 3> base{};
    std::array<double, 4> orientation{};
    for (size_t i = 0; i < joints.size(); ++i) joints[i] = q.at(i).get<double>();
    for (size_t i = 0; i < base.size(); ++i) base[i] = st.at("base_position").at(i).get<double>();
    for (size_t i = 0; i < orientation.size(); ++i) orientation[i] = st.at("base_orientation").at(i).get<double>();
    if (orientation[0] == 0 && orientation[1] == 0 && orientation[2] == 0 && orientation[3] == 0) return;
    text = robot_view->Json(joints, base, orientation, st.at("stamp").get<double>());
  } catch (const std::exception& e) {
    spdlog::debug("console: no robot view: {}", e.what());  // e.g. NaN in a status: skip this one
    return;
  }
  const Channel& view = *channels[view_channel - 1];
  Pending p;
  p.channel = view_channel;
  p.timestamp_ns = state.last.timestamp_ns;
  for (const auto& s : live) {
    if (s->json_mode()) s->Deliver(view, p, &text);
  }
}

bool ConsoleServer::Impl::Publish(const Command& command, std::string* error) {
  bool ok = false;
  if (const auto* g = std::get_if<pivot::api::MoveBoxGoal>(&command)) {
    ok = goal_writer->Write(*g);
  } else if (const auto* c = std::get_if<pivot::api::CancelGoal>(&command)) {
    ok = cancel_writer->Write(*c);
  } else {
    ok = estop_writer->Write(std::get<pivot::safety::EStop>(command));
  }
  if (!ok) {
    *error = "DDS refused to write " + Describe(command);
    return false;
  }
  ++counters.published;
  return true;
}

// ---------------------------------------------------------------------------------------------

ConsoleServer::ConsoleServer(pivot::mesh::Node& subscribe_node, pivot::mesh::TopicWatcher& watcher,
                             pivot::mesh::Node& publish_node, ConsoleOptions options) {
  std::string why;
  if (!options.IsValid(&why)) throw pivot::mesh::MeshError("operator console: " + why);
  impl_ = std::make_shared<Impl>(subscribe_node, watcher, publish_node, std::move(options));
  impl_->ingress->counters = &impl_->counters;
  // Called only while the ingress is open, which Stop() ends before the Impl can go.
  impl_->ingress->wake = [p = impl_.get()] { net::post(p->ioc, [p] { p->Drain(); }); };
  // The page's robot view needs the robot model; without it the page still works, less drawn.
  try {
    impl_->model = std::make_unique<pivot::robot_model::Model>(
        pivot::robot_model::LoadModel(pivot::robot_model::DefaultUrdfPath()));
    impl_->robot_view = std::make_unique<RobotView>(*impl_->model);
    auto view = std::make_unique<Channel>();
    view->info = ChannelInfo{1, kRobotViewTopic, "json", "pivot.console.RobotView", RobotViewJsonSchema(), "jsonschema"};
    view->synthetic = true;
    view->expendable = true;
    impl_->channels.push_back(std::move(view));
    impl_->view_channel = 1;
  } catch (const std::exception& e) {
    spdlog::warn("console: no robot view on the page: {}", e.what());
  }
  using namespace pivot::mesh;
  impl_->goal_writer = &publish_node.CreateWriter<pivot::api::MoveBoxGoalPubSubType>(kGoalTopic, profile::kEvent);
  impl_->cancel_writer = &publish_node.CreateWriter<pivot::api::CancelGoalPubSubType>(kCancelTopic, profile::kEvent);
  impl_->estop_writer = &publish_node.CreateWriter<pivot::safety::EStopPubSubType>(kEStopTopic, profile::kEvent);
}

ConsoleServer::~ConsoleServer() { Stop(); }

void ConsoleServer::Start() {
  Impl& m = *impl_;
  if (m.started) return;
  const auto address = net::ip::make_address(m.options.bind);
  const tcp::endpoint endpoint(address, m.options.port);
  beast::error_code ec;
  const std::string where = m.options.bind + ":" + std::to_string(m.options.port);
  m.acceptor.open(endpoint.protocol(), ec);
  if (!ec) m.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) m.acceptor.bind(endpoint, ec);
  if (!ec) m.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw pivot::mesh::MeshError("operator console: cannot listen on " + where + ": " + ec.message());
  m.bound_port = m.acceptor.local_endpoint().port();
  m.started = true;
  m.Accept();
  // Discovery is polled on the I/O thread, so channels change only there.
  auto poll = std::make_shared<std::function<void()>>();
  *poll = [p = impl_.get(), poll_weak = std::weak_ptr<std::function<void()>>(poll)] {
    Impl* impl = p;
    if (impl->stopped) return;
    impl->Poll();
    impl->poll_timer.expires_after(std::chrono::milliseconds(impl->options.poll_period_ms));
    impl->poll_timer.async_wait([poll_weak](beast::error_code wait_error) {
      if (wait_error) return;
      if (auto next = poll_weak.lock()) (*next)();
    });
  };
  m.poll_function = poll;
  net::post(m.ioc, [p = poll.get()] { (*p)(); });
  m.thread = std::thread([impl = impl_.get()] {
    for (;;) {
      try {
        impl->ioc.run();
        return;
      } catch (const std::exception& e) {
        // A handler that threw (a bug, not client input: that is caught per request) must not
        // take the console down with it.
        spdlog::error("console: I/O handler failed: {}", e.what());
      }
    }
  });
}

void ConsoleServer::Stop() {
  if (!impl_) return;
  Impl& m = *impl_;
  if (m.stopped) return;
  {
    std::lock_guard<std::mutex> lock(m.ingress->mutex);
    m.ingress->open = false;
  }
  if (!m.started) {
    m.stopped = true;
    return;
  }
  std::promise<void> done;
  auto finished = done.get_future();
  net::post(m.ioc, [&m, &done] {
    m.stopped = true;
    beast::error_code ec;
    m.acceptor.close(ec);
    m.poll_timer.cancel();
    m.Broadcast([](WsSession& s) { s.Close(); });
    done.set_value();
  });
  finished.wait_for(std::chrono::seconds(5));
  m.ioc.stop();
  if (m.thread.joinable()) m.thread.join();
  m.stopped = true;
}

uint16_t ConsoleServer::port() const { return impl_->bound_port; }

std::string ConsoleServer::Url() const {
  const std::string host = impl_->options.bind.find(':') != std::string::npos ? "[" + impl_->options.bind + "]"
                                                                              : impl_->options.bind;
  return "http://" + host + ":" + std::to_string(port()) + "/";
}

std::vector<std::string> ConsoleServer::Channels() const {
  std::lock_guard<std::mutex> lock(impl_->topics_mutex);
  return impl_->topic_names;
}

const ConsoleCounters& ConsoleServer::counters() const { return impl_->counters; }

int ConsoleServer::MatchedReaders(const std::string& topic) const { return impl_->MatchedReaders(topic); }

}  // namespace pivot::console
