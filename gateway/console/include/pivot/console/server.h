#pragma once
// The operator console server: one TCP port that speaks
//  - the Foxglove WebSocket protocol ("foxglove.websocket.v1", see protocol.h): every topic of a
//    project IDL type on the domain is a channel with encoding "cdr", schema encoding "omgidl"
//    and the same self-contained IDL text the MCAP recordings carry (idl_codec::OmgIdlSchema);
//    clients may publish on pivot/api/goal, pivot/api/cancel and pivot/safety/estop only
//    (command_codec.h), and what they publish is written as typed Fast DDS samples;
//  - HTTP GET of the console page (web/): plain files, nothing fetched from elsewhere. The page
//    connects to the same port with "?encoding=json": its channels carry the same samples as
//    JSON (the idl_codec mapping), so the page needs no CDR decoder.
//
// Threads and back-pressure: DDS listener threads only copy a sample's bytes into a bounded
// ingress queue (drop-oldest for state streams) and wake the server's one I/O thread, which does
// every socket operation, JSON transcoding and publishing. Each client has its own bounded send
// queue (drop-oldest for state streams, events kept), so a slow, stalled or vanished client
// costs the mesh nothing but the copy.
//
// Bad input from a client (malformed JSON, unknown operation, unknown channel or subscription,
// a message over max_message_bytes, a payload that is not a well-formed sample) is answered with
// a status message of level error on that connection; the connection and the server go on.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pivot/mesh/node.h"
#include "pivot/mesh/topic_watcher.h"

namespace pivot::console {

struct ConsoleOptions {
  /// Address to listen on. Loopback unless the operator deliberately opens it up (--bind).
  std::string bind = "127.0.0.1";
  /// TCP port; 0 picks a free one (tests), see ConsoleServer::port().
  uint16_t port = 8765;
  /// Directory of the page's files; empty: DefaultWebDir().
  std::string web_dir;
  /// Name in serverInfo.
  std::string name = "pivot operator console";
  /// WebSocket clients at once; more are refused with HTTP 503.
  size_t max_clients = 16;
  /// Per-client send queue bounds (messages, bytes); overflow drops the oldest stream sample.
  size_t client_queue_messages = 512;
  size_t client_queue_bytes = 8u << 20;
  /// Samples waiting between the DDS threads and the I/O thread.
  size_t ingress_capacity = 8192;
  /// Largest client message handled; a larger one gets an error status (the connection stays).
  /// Frames over 16 times this close the connection (WebSocket code 1009).
  size_t max_message_bytes = 64u << 10;
  /// Glob patterns (fnmatch) of topics to offer; empty = every topic of a project type.
  std::vector<std::string> topics;
  /// Glob patterns of topics never to offer.
  std::vector<std::string> exclude;
  /// How often discovery is checked for new topics [ms].
  int poll_period_ms = 100;

  bool IsValid(std::string* why) const;
};

/// Directory of the console page: env PIVOT_CONSOLE_WEB if set, else the web/ folder of the
/// source tree this was built from.
std::string DefaultWebDir();

struct ConsoleCounters {
  std::atomic<uint64_t> received{0};        ///< samples DDS handed over
  std::atomic<uint64_t> ingress_dropped{0}; ///< dropped before the I/O thread took them
  std::atomic<uint64_t> sent{0};            ///< message data frames queued to clients
  std::atomic<uint64_t> client_dropped{0};  ///< dropped from client send queues
  std::atomic<uint64_t> published{0};       ///< client samples written to DDS
  std::atomic<uint64_t> bad_requests{0};    ///< requests answered with an error status
  std::atomic<uint64_t> connections{0};     ///< WebSocket connections accepted so far
  std::atomic<uint64_t> clients{0};         ///< WebSocket clients connected now
};

class ConsoleServer {
 public:
  /// `subscribe_node` must have `watcher` as its discovery callback and is used for raw readers
  /// only; `publish_node` gets the typed goal, cancel and e-stop writers. All three outlive the
  /// server. Throws MeshError for invalid options.
  ConsoleServer(pivot::mesh::Node& subscribe_node, pivot::mesh::TopicWatcher& watcher,
                pivot::mesh::Node& publish_node, ConsoleOptions options);
  ~ConsoleServer();  // Stop()s
  ConsoleServer(const ConsoleServer&) = delete;
  ConsoleServer& operator=(const ConsoleServer&) = delete;

  /// Listens and starts the I/O thread. Throws MeshError naming the address if it cannot listen.
  void Start();
  /// Closes every connection and joins the I/O thread. Idempotent.
  void Stop();

  /// The port listened on (after Start).
  uint16_t port() const;
  /// "http://<bind>:<port>/".
  std::string Url() const;
  /// Topics offered as channels so far.
  std::vector<std::string> Channels() const;
  const ConsoleCounters& counters() const;
  /// Readers matched by the console's writer of a publishable topic (command_codec.h); -1 for
  /// other topics. A client publishing while this is 0 gets a warning status.
  int MatchedReaders(const std::string& topic) const;

  struct Impl;  ///< opaque (Boost.Beast stays out of this header)

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace pivot::console
