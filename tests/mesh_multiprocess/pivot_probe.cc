// pivot_probe: a minimal mesh service for cross-process tests. A talker publishes
// JointCommand at a fixed rate; a listener counts what it receives (counter "received" on
// its heartbeat). Both go through the same lifecycle, heartbeat and signals as every service.
#include <CLI/CLI.hpp>

#include <cstdio>

#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>

#include "pivot/mesh/profiles.h"
#include "pivot/mesh/service.h"

namespace {

using namespace pivot::mesh;

class Probe : public Service {
 public:
  Probe(std::string role, std::string topic, double rate_hz)
      : role_(std::move(role)), topic_(std::move(topic)), rate_hz_(rate_hz) {}

  void OnConfigure(ServiceContext& context) override {
    if (role_ == "talker") {
      writer_ = &context.node.CreateWriter<pivot::robot::JointCommandPubSubType>(topic_, profile::kStream);
    } else if (role_ == "listener") {
      auto& received = context.counters.Get("received");
      context.node.CreateReader<pivot::robot::JointCommandPubSubType>(
          topic_, profile::kStream,
          [&received](const pivot::robot::JointCommand&, const SampleMeta&) { ++received; });
    } else {
      throw MeshError("--role must be talker or listener, not '" + role_ + "'");
    }
  }

  int Run(ServiceContext& context) override {
    const auto period = std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(1.0 / rate_hz_));
    auto& sent = context.counters.Get("sent");
    pivot::robot::JointCommand command;
    while (!context.stop.WaitFor(period)) {
      context.loop.BeginCycle();
      if (writer_ != nullptr) {
        command.step(command.step() + 1);
        writer_->Write(command);
        ++sent;
      }
      context.loop.EndCycle();
    }
    if (writer_ != nullptr) std::printf("sent %lu\n", static_cast<unsigned long>(sent.load()));
    return 0;
  }

 private:
  std::string role_, topic_;
  double rate_hz_;
  Writer<pivot::robot::JointCommandPubSubType>* writer_ = nullptr;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pivot_probe: talker/listener test service"};
  CommonOptions common;
  std::string role = "talker";
  std::string topic = "pivot/test/probe";
  double rate = 50.0;
  AddCommonOptions(app, &common);
  app.add_option("--role", role, "talker or listener");
  app.add_option("--topic", topic, "topic to use");
  app.add_option("--rate", rate, "talker rate, Hz")->check(CLI::Range(0.1, 10000.0));
  CLI11_PARSE(app, argc, argv);
  Probe probe(role, topic, rate);
  return RunService(probe, common, "probe-" + role);
}
