// pivot bag info | export | recover: inspect and repair MCAP recordings.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <map>

#include "commands.h"
#include "pivot/bag/raw_types.h"
#include "pivot/mcap/reader.h"
#include "pivot/mcap/recover.h"

namespace pivot::cli {
namespace {

int Info(const std::string& path, bool json) {
  pivot::mcap::ReaderOptions options;
  options.allow_truncated = true;  // a recording still being written, or cut off, is shown too
  pivot::mcap::Reader reader(path, options);
  const auto& s = reader.statistics();
  const double duration = s.message_count > 0 ? static_cast<double>(s.message_end_time - s.message_start_time) / 1e9 : 0.0;
  // Sizes per channel need a pass over the messages.
  std::map<uint16_t, uint64_t> bytes, counts;
  auto cursor = reader.Messages();
  pivot::mcap::MessageView m;
  while (cursor.Next(&m)) {
    bytes[m.channel->id] += m.size;
    ++counts[m.channel->id];
  }
  nlohmann::ordered_json out;
  out["file"] = path;
  out["bytes"] = reader.file_size();
  out["complete"] = !reader.truncated();
  out["messages"] = s.message_count;
  out["chunks"] = s.chunk_count;
  out["start_ns"] = s.message_start_time;
  out["end_ns"] = s.message_end_time;
  out["duration_s"] = duration;
  out["topics"] = nlohmann::ordered_json::array();
  for (const auto& [id, channel] : reader.channels()) {
    const auto schema = reader.schemas().find(channel.schema_id);
    const uint64_t n = counts[id];
    out["topics"].push_back({{"topic", channel.topic},
                             {"type", schema == reader.schemas().end() ? "" : schema->second.name},
                             {"messages", n},
                             {"rate_hz", duration > 0 ? static_cast<double>(n) / duration : 0.0},
                             {"mean_bytes", n > 0 ? static_cast<double>(bytes[id]) / static_cast<double>(n) : 0.0}});
  }
  out["metadata"] = nlohmann::ordered_json::array();
  for (const auto& md : reader.metadata()) out["metadata"].push_back({{"name", md.name}, {"values", md.metadata}});
  if (json) {
    std::printf("%s\n", out.dump().c_str());
    return 0;
  }
  std::printf("file:      %s (%lu bytes%s)\n", path.c_str(), reader.file_size(),
              reader.truncated() ? ", INCOMPLETE: run `pivot bag recover`" : "");
  std::printf("duration:  %.3f s, %lu messages in %lu chunks\n", duration, static_cast<unsigned long>(s.message_count), static_cast<unsigned long>(s.chunk_count));
  for (const auto& md : reader.metadata()) {
    std::printf("metadata:  %s:", md.name.c_str());
    for (const auto& [k, v] : md.metadata) std::printf(" %s=%s", k.c_str(), v.c_str());
    std::printf("\n");
  }
  std::printf("%-32s %-32s %9s %9s %9s\n", "TOPIC", "TYPE", "MESSAGES", "RATE_HZ", "BYTES");
  for (const auto& t : out["topics"]) {
    std::printf("%-32s %-32s %9lu %9.1f %9.0f\n", t["topic"].get<std::string>().c_str(),
                t["type"].get<std::string>().c_str(), t["messages"].get<uint64_t>(),
                t["rate_hz"].get<double>(), t["mean_bytes"].get<double>());
  }
  return 0;
}

int Export(const std::string& path, const std::string& topic, const std::string& out_path) {
  pivot::mcap::ReaderOptions options;
  options.allow_truncated = true;
  pivot::mcap::Reader reader(path, options);
  const auto* channel = reader.FindChannel(topic);
  if (channel == nullptr) {
    std::string topics;
    for (const auto& [id, c] : reader.channels()) topics += " " + c.topic;
    throw std::runtime_error(path + ": no topic '" + topic + "'; it has:" + topics);
  }
  const auto& schema = reader.schemas().at(channel->schema_id);
  const auto* type = pivot::bag::ProjectTypes().Find(schema.name);
  if (type == nullptr) throw std::runtime_error("type '" + schema.name + "' is not a project IDL type");
  pivot::idl_codec::CsvFlattener flattener(*type);
  std::ofstream file;
  if (!out_path.empty()) {
    file.open(out_path);
    if (!file) throw std::runtime_error("cannot write " + out_path);
  }
  std::ostream& out = out_path.empty() ? std::cout : file;
  out << "log_time_s,publish_time_s," << flattener.Header() << "\n";
  pivot::mcap::ReadFilter filter;
  filter.topics = {topic};
  auto cursor = reader.Messages(filter);
  pivot::mcap::MessageView m;
  uint64_t rows = 0;
  char times[64];
  while (cursor.Next(&m)) {
    const auto value = pivot::idl_codec::Decode(*type, m.data, m.size);
    std::snprintf(times, sizeof(times), "%.9f,%.9f,", static_cast<double>(m.log_time) / 1e9,
                  static_cast<double>(m.publish_time) / 1e9);
    out << times << flattener.Row(value) << "\n";
    ++rows;
  }
  if (!out_path.empty()) std::fprintf(stderr, "wrote %lu rows to %s\n", rows, out_path.c_str());
  return 0;
}

}  // namespace

void AddBagCommand(CLI::App& app, CliContext& context) {
  auto* bag = app.add_subcommand("bag", "inspect, export and repair MCAP recordings");
  bag->require_subcommand(1);

  auto* info = bag->add_subcommand("info", "duration, topics, types, counts and rates of a recording");
  auto info_file = std::make_shared<std::string>();
  auto info_json = std::make_shared<bool>(false);
  info->add_option("file", *info_file, "MCAP file")->required();
  info->add_flag("--json", *info_json, "print JSON");
  info->callback([&context, info_file, info_json] {
    context.run = [info_file, info_json] { return Info(*info_file, *info_json); };
  });

  auto* exp = bag->add_subcommand("export", "decoded fields of one topic as CSV columns");
  auto exp_file = std::make_shared<std::string>();
  auto exp_topic = std::make_shared<std::string>();
  auto exp_out = std::make_shared<std::string>();
  auto exp_csv = std::make_shared<bool>(true);
  exp->add_option("file", *exp_file, "MCAP file")->required();
  exp->add_option("--topic", *exp_topic, "topic to export")->required();
  exp->add_flag("--csv", *exp_csv, "CSV output (the only format)");
  exp->add_option("-o,--output", *exp_out, "output file (default stdout)");
  exp->callback([&context, exp_file, exp_topic, exp_out] {
    context.run = [exp_file, exp_topic, exp_out] { return Export(*exp_file, *exp_topic, *exp_out); };
  });

  auto* rec = bag->add_subcommand("recover", "rewrite a cut-off recording (e.g. a killed recorder) with a summary");
  auto rec_in = std::make_shared<std::string>();
  auto rec_out = std::make_shared<std::string>();
  rec->add_option("input", *rec_in, "damaged MCAP file")->required();
  rec->add_option("output", *rec_out, "repaired file to write")->required();
  rec->callback([&context, rec_in, rec_out] {
    context.run = [rec_in, rec_out] {
      const auto s = pivot::mcap::Recover(*rec_in, *rec_out);
      std::printf("recovered %lu messages in %lu chunks to %s; discarded %lu chunk(s), %lu bytes (%s)\n",
                  s.messages_kept, s.chunks_kept, rec_out->c_str(), s.chunks_discarded,
                  s.bytes_discarded, s.stop_reason.c_str());
      return 0;
    };
  });
}

}  // namespace pivot::cli
