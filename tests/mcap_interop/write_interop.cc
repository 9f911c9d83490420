// Writes a small MCAP file with real project types for the Node.js interop check: channels
// pivot/robot/command (pivot::robot::JointCommand) and pivot/robot/state
// (pivot::robot::RobotState), schema encoding omgidl holding robot.idl, message encoding cdr with
// payloads serialized by the Fast DDS generated types exactly as they go on the wire
// (4-byte encapsulation header, then little-endian CDR). Also writes the expected field values
// as JSON for the checker.
//
// It then cuts a copy of the file at 60 % of its size (as a killed recorder would leave it) and
// repairs it with pivot::mcap::Recover into OUT.recovered.mcap, which must open the same way.
//
// Usage: mcap_interop_write OUT.mcap EXPECTED.json
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "pivot/mcap/recover.h"
#include "pivot/mcap/writer.h"
#include "pivot_idl_text/idl_text.h"
#include "robot.h"
#include "robotPubSubTypes.h"

namespace {

std::string IdlText(std::string_view file) {
  for (const auto& f : pivot::idl::IdlFiles()) {
    if (f.name == file) return std::string(f.text);
  }
  throw std::runtime_error("no embedded IDL file " + std::string(file));
}

template <typename PubSubType, typename T>
std::vector<uint8_t> Serialize(T& msg) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&msg)());
  if (!type.serialize(&msg, &payload)) throw std::runtime_error("serialize failed");
  return std::vector<uint8_t>(payload.data, payload.data + payload.length);
}

nlohmann::json Vec(const pivot::robot::Vector3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s OUT.mcap EXPECTED.json\n", argv[0]);
    return 2;
  }
  try {
    pivot::mcap::WriterOptions opts;
    opts.profile = "x-pivot";
    opts.chunk_size = 4096;  // several chunks even for this small file
    pivot::mcap::Writer w(argv[1], opts);
    const std::string idl = IdlText("robot.idl");
    const uint16_t s_cmd = w.AddSchema("pivot::robot::JointCommand", "omgidl", idl);
    const uint16_t s_state = w.AddSchema("pivot::robot::RobotState", "omgidl", idl);
    const uint16_t c_cmd = w.AddChannel(s_cmd, "pivot/robot/command", "cdr");
    const uint16_t c_state = w.AddChannel(s_state, "pivot/robot/state", "cdr");
    w.WriteMetadata({"pivot", {{"version", "0.1.0"}, {"domain", "0"}}});

    nlohmann::json expected;
    expected["pivot/robot/command"] = nlohmann::json::array();
    expected["pivot/robot/state"] = nlohmann::json::array();
    for (int k = 0; k < 10; ++k) {
      const uint64_t t = 1'000'000'000ull + uint64_t(k) * 5'000'000ull;
      pivot::robot::RobotState st;
      st.step(1000 + uint64_t(k));
      st.stamp(0.5 + 0.005 * k);
      for (int i = 0; i < 30; ++i) {
        st.q()[i] = 0.01 * i - 0.1 * k;
        st.dq()[i] = -0.5 * i;
        st.tau()[i] = 1.25 * i + k;
      }
      for (int j = 0; j < 4; ++j) {
        st.ft()[j].force().x(10.0 * j + k);
        st.ft()[j].force().z(-98.1);
        st.ft()[j].torque().y(0.25 * j);
      }
      st.imu().orientation().w(1.0);
      st.imu().linear_acceleration().z(9.81);
      st.command_rejects(uint64_t(k) * 3);
      st.holding(k % 2 == 1);
      const auto sb = Serialize<pivot::robot::RobotStatePubSubType>(st);
      w.Write(c_state, t, t, sb.data(), sb.size());
      nlohmann::json js;
      js["step"] = st.step();
      js["stamp"] = st.stamp();
      js["q"] = st.q();
      js["tau"] = st.tau();
      js["ft"] = nlohmann::json::array();
      for (int j = 0; j < 4; ++j) {
        js["ft"].push_back({{"force", Vec(st.ft()[j].force())}, {"torque", Vec(st.ft()[j].torque())}});
      }
      js["imu_acc_z"] = st.imu().linear_acceleration().z();
      js["command_rejects"] = st.command_rejects();
      js["holding"] = st.holding();
      expected["pivot/robot/state"].push_back(js);

      pivot::robot::JointCommand cmd;
      cmd.step(1000 + uint64_t(k));
      cmd.stamp(st.stamp());
      for (int i = 0; i < 30; ++i) cmd.q()[i] = 0.02 * i + 0.001 * k;
      const auto cb = Serialize<pivot::robot::JointCommandPubSubType>(cmd);
      w.Write(c_cmd, t + 1000, t + 500, cb.data(), cb.size());
      expected["pivot/robot/command"].push_back(
          {{"step", cmd.step()}, {"stamp", cmd.stamp()}, {"q", cmd.q()}});
    }
    w.Close();
    std::ofstream(argv[2]) << expected.dump(1) << "\n";
    std::printf("wrote %s: %llu messages in %u chunks, %llu bytes\n", argv[1],
                static_cast<unsigned long long>(w.statistics().message_count),
                w.statistics().chunk_count, static_cast<unsigned long long>(w.bytes_written()));

    const std::string out = argv[1];
    std::ifstream in(out, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(out + ".cut", std::ios::binary | std::ios::trunc)
        .write(bytes.data(), std::streamsize(bytes.size() * 6 / 10));
    const auto rs = pivot::mcap::Recover(out + ".cut", out + ".recovered.mcap");
    std::printf("recovered %s: kept %llu messages in %llu chunks, discarded %llu bytes (%s)\n",
                (out + ".recovered.mcap").c_str(),
                static_cast<unsigned long long>(rs.messages_kept),
                static_cast<unsigned long long>(rs.chunks_kept),
                static_cast<unsigned long long>(rs.bytes_discarded), rs.stop_reason.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcap_interop_write: %s\n", e.what());
    return 1;
  }
}
