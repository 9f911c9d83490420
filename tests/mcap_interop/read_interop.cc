// Reads the file encode.mjs wrote with @mcap/core (a writer this project did not write) using
// pivot::mcap::Reader with every CRC check on, deserializes each CDR payload with the Fast DDS
// generated pivot::robot::JointCommand and checks the values encode.mjs put in; then runs it
// through Recover() and checks nothing is lost.
//
// Usage: mcap_interop_read FILE.mcap      exit 0 = all checks passed
#include <cmath>
#include <cstdio>
#include <string>

#include "pivot/mcap/reader.h"
#include "pivot/mcap/recover.h"
#include "robot.h"
#include "robotPubSubTypes.h"

namespace {

int failures = 0;
void Check(bool ok, const std::string& what) {
  if (!ok) {
    ++failures;
    std::fprintf(stderr, "FAIL: %s\n", what.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FILE.mcap\n", argv[0]);
    return 2;
  }
  const std::string path = argv[1];
  try {
    pivot::mcap::ReaderOptions ro;
    ro.verify_data_section_crc = true;
    pivot::mcap::Reader r(path, ro);
    Check(r.has_summary(), "file has a summary");
    Check(r.header().library.find("@mcap/core") != std::string::npos, "header library");
    const pivot::mcap::Channel* ch = r.FindChannel("pivot/robot/command");
    Check(ch != nullptr, "channel pivot/robot/command");
    if (ch) {
      Check(ch->message_encoding == "cdr", "message encoding cdr");
      Check(ch->metadata.count("origin") == 1, "channel metadata");
      const auto& s = r.schemas().at(ch->schema_id);
      Check(s.name == "pivot::robot::JointCommand" && s.encoding == "omgidl", "schema");
    }
    Check(r.metadata().size() == 1 && r.metadata()[0].name == "ts", "metadata record");
    Check(r.statistics().message_count == 50, "statistics: 50 messages");
    Check(r.statistics().chunk_count > 1, "several chunks");

    pivot::robot::JointCommandPubSubType type;
    pivot::mcap::MessageCursor cur = r.Messages();
    pivot::mcap::MessageView m;
    int k = 0;
    while (cur.Next(&m)) {
      eprosima::fastrtps::rtps::SerializedPayload_t payload(uint32_t(m.size));
      std::copy(m.data, m.data + m.size, payload.data);
      payload.length = uint32_t(m.size);
      pivot::robot::JointCommand cmd;
      Check(type.deserialize(&payload, &cmd), "deserialize message " + std::to_string(k));
      Check(cmd.step() == uint64_t(2000 + k), "step of message " + std::to_string(k));
      Check(std::fabs(cmd.stamp() - k * 0.01) < 1e-15, "stamp of message " + std::to_string(k));
      for (int i = 0; i < 30; ++i) {
        Check(cmd.q()[i] == i * 0.5 + k, "q[" + std::to_string(i) + "] of " + std::to_string(k));
      }
      Check(m.sequence == uint32_t(k), "sequence");
      Check(m.log_time == 1'000'000'000ull + uint64_t(k) * 1'000'000ull, "log_time");
      Check(m.publish_time == m.log_time - 7, "publish_time");
      ++k;
    }
    Check(k == 50, "read " + std::to_string(k) + " of 50 messages");

    const auto rs = pivot::mcap::Recover(path, path + ".recovered.mcap");
    Check(rs.input_complete && rs.messages_kept == 50 && rs.chunks_discarded == 0,
          "Recover keeps all 50 messages of a complete file");
    pivot::mcap::Reader again(path + ".recovered.mcap");
    Check(again.statistics().message_count == 50, "recovered file has 50 messages");
    std::printf("mcap_interop_read: %s: %d messages in %u chunks read and decoded\n", path.c_str(),
                k, r.statistics().chunk_count);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcap_interop_read: %s\n", e.what());
    return 1;
  }
  if (failures) std::fprintf(stderr, "%d check(s) failed\n", failures);
  return failures ? 1 : 0;
}
