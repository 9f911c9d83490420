// operator_console: the operator's live view and command line into the mesh, in Foxglove
// (Foxglove WebSocket protocol, "Open connection" -> ws://127.0.0.1:8765) or in a browser
// (http://127.0.0.1:8765/), both on one port. See gateway/console/README.md.
//
//   reads  every topic of a project IDL type (raw CDR, pivot.stream readers)
//   writes pivot/api/goal      MoveBoxGoal  pivot.event  (from clients)
//          pivot/api/cancel    CancelGoal   pivot.event  (from clients)
//          pivot/safety/estop  EStop        pivot.event  (from clients)
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "pivot/console/server.h"
#include "pivot/mesh/service.h"
#include "pivot/mesh/topic_watcher.h"

namespace {

using namespace pivot::mesh;
using pivot::console::ConsoleOptions;
using pivot::console::ConsoleServer;

class ConsoleService : public Service {
 public:
  explicit ConsoleService(ConsoleOptions options) : options_(std::move(options)) {}

  void OnConfigure(ServiceContext& c) override {
    // Raw readers of every type live in a Node of their own: a Node cannot use a type both
    // typed (the goal writers in the service's Node) and raw.
    Node::Options o;
    o.name = c.node.options().name + "_view";
    o.domain = c.node.options().domain;
    o.robot = c.node.options().robot;
    o.profile_path = c.node.options().profile_path;
    o.on_discovery = [this](const DiscoveredEndpoint& e) { watcher_.OnDiscovery(e); };
    view_node_ = std::make_unique<Node>(o);
    server_ = std::make_unique<ConsoleServer>(*view_node_, watcher_, c.node, options_);
  }

  void OnActivate(ServiceContext&) override {
    server_->Start();
    const std::string url = server_->Url();
    std::string ws = url;
    ws.replace(0, 4, "ws");
    std::printf("operator console: %s  (Foxglove: open connection %s)\n", url.c_str(), ws.c_str());
    std::fflush(stdout);
  }

  int Run(ServiceContext& c) override {
    const auto& k = server_->counters();
    while (!c.stop.WaitFor(std::chrono::milliseconds(250))) {
      c.counters.Get("clients") = k.clients.load();
      c.counters.Get("received") = k.received.load();
      c.counters.Get("sent") = k.sent.load();
      c.counters.Get("ingress_dropped") = k.ingress_dropped.load();
      c.counters.Get("client_dropped") = k.client_dropped.load();
      c.counters.Get("published") = k.published.load();
      c.counters.Get("bad_requests") = k.bad_requests.load();
      c.set_detail(std::to_string(k.clients.load()) + " client(s) at " + server_->Url());
    }
    return 0;
  }

  void OnDeactivate(ServiceContext&) override { server_->Stop(); }
  void OnShutdown(ServiceContext&) override {
    server_.reset();
    view_node_.reset();
  }

 private:
  ConsoleOptions options_;
  TopicWatcher watcher_;
  std::unique_ptr<Node> view_node_;
  std::unique_ptr<ConsoleServer> server_;
};

}  // namespace

int main(int argc, char** argv) {
  InstallStopSignals();
  CLI::App app{"operator_console: Foxglove WebSocket bridge and browser console of the pivot mesh"};
  CommonOptions common;
  AddCommonOptions(app, &common);
  ConsoleOptions options;
  app.add_option("--bind", options.bind,
                 "address to listen on (default 127.0.0.1: loopback only; another address exposes "
                 "goal and e-stop commands to that network)");
  app.add_option("--port", options.port, "TCP port for WebSocket and HTTP (0: any free port)");
  app.add_option("--web-dir", options.web_dir, "directory of the console page (default: the source tree's)");
  app.add_option("--max-clients", options.max_clients, "WebSocket clients at once");
  app.add_option("--client-queue", options.client_queue_messages,
                 "messages queued per client before the oldest stream sample is dropped");
  app.add_option("--max-message-bytes", options.max_message_bytes, "largest client message handled");
  app.add_option("--topics", options.topics, "glob patterns of topics to offer (default: all)");
  app.add_option("--exclude", options.exclude, "glob patterns of topics never to offer");
  CLI11_PARSE(app, argc, argv);
  std::string why;
  if (!options.IsValid(&why)) {
    std::fprintf(stderr, "operator_console: %s\n", why.c_str());
    return 2;
  }
  ConsoleService service(options);
  return RunService(service, common, "operator_console");
}
