#include "recording.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "pivot/idl_codec/idl_codec.h"
#include "pivot/mcap/reader.h"
#include "pivot/plot/plot.h"

extern char** environ;

namespace pivot::plot {

std::string FindGnuplot(const std::string& name) {
  if (name.empty()) return "";
  auto executable = [](const std::string& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
  };
  if (name.find('/') != std::string::npos) return executable(name) ? name : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + name;
    if (executable(candidate)) return candidate;
  }
  return "";
}

namespace internal {
namespace {

// JSON number, or NaN for the codec's "NaN"/"Infinity" strings (non-finite doubles).
double Num(const nlohmann::json& j) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string& s = j.get_ref<const std::string&>();
    if (s == "Infinity") return std::numeric_limits<double>::infinity();
    if (s == "-Infinity") return -std::numeric_limits<double>::infinity();
    return std::numeric_limits<double>::quiet_NaN();
  }
  throw std::runtime_error("expected a number, got " + j.dump());
}

Eigen::Vector3d Vec(const nlohmann::json& j) {
  return {Num(j.at("x")), Num(j.at("y")), Num(j.at("z"))};
}

Eigen::Quaterniond Quat(const nlohmann::json& j) {
  Eigen::Quaterniond q(Num(j.at("w")), Num(j.at("x")), Num(j.at("y")), Num(j.at("z")));
  if (q.norm() > 1e-9) q.normalize();
  return q;
}

}  // namespace

Recording LoadRecording(const std::string& path) {
  Recording rec;
  rec.path = path;
  std::unique_ptr<pivot::mcap::Reader> reader;
  pivot::mcap::ReaderOptions ro;
  ro.allow_truncated = true;  // a killed recorder's file is still worth plotting
  try {
    reader = std::make_unique<pivot::mcap::Reader>(path, ro);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read recording (not a readable MCAP file): " +
                             std::string(e.what()));
  }
  for (const auto& m : reader->metadata()) rec.metadata.emplace_back(m.name, m.metadata);

  const auto& types = pivot::idl_codec::ProjectTypes();
  const pivot::idl_codec::Type* state_type = types.Find(kStateType);
  const pivot::idl_codec::Type* truth_type = types.Find(kTruthType);
  if (!state_type || !truth_type) throw std::runtime_error("project IDL lacks the robot types");

  auto check_channel = [&](const char* topic, const char* type) {
    const pivot::mcap::Channel* ch = reader->FindChannel(topic);
    if (!ch) return false;
    auto it = reader->schemas().find(ch->schema_id);
    if (it != reader->schemas().end() && it->second.name != type) {
      throw std::runtime_error(path + ": topic " + topic + " has type '" + it->second.name +
                               "', expected '" + type + "'");
    }
    if (ch->message_encoding != "cdr") {
      throw std::runtime_error(path + ": topic " + topic + " has message encoding '" +
                               ch->message_encoding + "', expected 'cdr'");
    }
    return true;
  };
  rec.has_state_topic = check_channel(kStateTopic, kStateType);
  rec.has_truth_topic = check_channel(kTruthTopic, kTruthType);

  pivot::mcap::ReadFilter filter;
  if (rec.has_state_topic) filter.topics.push_back(kStateTopic);
  if (rec.has_truth_topic) filter.topics.push_back(kTruthTopic);
  if (filter.topics.empty()) return rec;

  size_t index = 0;
  try {
    auto cursor = reader->Messages(filter);
    pivot::mcap::MessageView m;
    while (cursor.Next(&m)) {
      const bool is_state = m.channel->topic == kStateTopic;
      nlohmann::json j;
      try {
        j = pivot::idl_codec::Decode(is_state ? *state_type : *truth_type, m.data, m.size);
        if (is_state) {
          StateSample s;
          s.stamp = Num(j.at("stamp"));
          s.step = j.at("step").get<uint64_t>();
          const auto& q = j.at("q");
          for (int i = 0; i < 30; ++i) s.q[i] = Num(q.at(i));
          s.force_right = Vec(j.at("ft").at(0).at("force"));
          s.force_left = Vec(j.at("ft").at(1).at("force"));
          // A sample without a usable time cannot be placed on the axis (and NaN would break
          // the sort below).
          if (std::isfinite(s.stamp)) rec.states.push_back(s);
        } else {
          TruthSample t;
          t.stamp = Num(j.at("stamp"));
          t.step = j.at("step").get<uint64_t>();
          t.base_position = Vec(j.at("base").at("position"));
          t.base_orientation = Quat(j.at("base").at("orientation"));
          t.box_position = Vec(j.at("box").at("position"));
          t.box_orientation = Quat(j.at("box").at("orientation"));
          t.com = Vec(j.at("com"));
          t.box_com = Vec(j.at("box_com"));
          t.box_floor_contacts = static_cast<int>(j.at("box_floor_contacts").size());
          t.fell = j.at("fell").get<bool>();
          if (std::isfinite(t.stamp)) rec.truth.push_back(t);
        }
      } catch (const pivot::mcap::Error&) {
        throw;
      } catch (const std::exception& e) {
        throw std::runtime_error(path + ": message " + std::to_string(index) + " on " +
                                 m.channel->topic + " (log time " + std::to_string(m.log_time) +
                                 " ns) does not decode: " + e.what());
      }
      ++index;
    }
  } catch (const pivot::mcap::Error& e) {
    throw std::runtime_error("cannot read recording: " + std::string(e.what()));
  }
  auto by_stamp = [](const auto& a, const auto& b) { return a.stamp < b.stamp; };
  std::stable_sort(rec.states.begin(), rec.states.end(), by_stamp);
  std::stable_sort(rec.truth.begin(), rec.truth.end(), by_stamp);
  double t0 = std::numeric_limits<double>::infinity();
  if (!rec.states.empty()) t0 = std::min(t0, rec.states.front().stamp);
  if (!rec.truth.empty()) t0 = std::min(t0, rec.truth.front().stamp);
  rec.t0 = std::isfinite(t0) ? t0 : 0.0;
  return rec;
}

template <typename Vec>
static int Nearest(const Vec& v, double stamp) {
  if (v.empty()) return -1;
  auto it = std::lower_bound(v.begin(), v.end(), stamp,
                             [](const auto& s, double t) { return s.stamp < t; });
  if (it == v.end()) return static_cast<int>(v.size()) - 1;
  int i = static_cast<int>(it - v.begin());
  if (i > 0 && std::abs(v[i - 1].stamp - stamp) <= std::abs(v[i].stamp - stamp)) --i;
  return i;
}

int NearestTruth(const Recording& rec, double stamp, double max_gap) {
  const int i = Nearest(rec.truth, stamp);
  if (i < 0 || std::abs(rec.truth[i].stamp - stamp) > max_gap) return -1;
  return i;
}

int NearestState(const Recording& rec, double stamp) { return Nearest(rec.states, stamp); }

std::string GpQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out + "'";
}

std::string GpTerminal(const std::string& png_path, int width, int height) {
  std::ostringstream o;
  o << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
    << "  set terminal pngcairo size " << width << "," << height
    << " enhanced font 'sans,11' linewidth 1.5\n"
    << "} else {\n"
    << "  set terminal png size " << width << "," << height << "\n"
    << "}\n"
    << "set output " << GpQuote(png_path) << "\n"
    << "set encoding utf8\n";
  return o.str();
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
}

void RunGnuplot(const std::string& gnuplot, const std::string& script_path,
                const std::string& log_path, const std::string& png_path) {
  const std::string exe = FindGnuplot(gnuplot);
  if (exe.empty()) {
    throw std::runtime_error("gnuplot ('" + gnuplot +
                             "') not found; install Debian's gnuplot-nox (deploy/install_deps.sh)");
  }
  ::unlink(png_path.c_str());
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::string arg0 = exe, arg1 = script_path;
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    throw std::runtime_error("cannot start " + exe + ": " + std::strerror(rc));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid for gnuplot: " + std::string(std::strerror(errno)));
  }
  auto log_tail = [&]() {
    std::ifstream f(log_path);
    std::stringstream ss;
    ss << f.rdbuf();
    std::string s = ss.str();
    if (s.size() > 800) s = "..." + s.substr(s.size() - 800);
    return s;
  };
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("gnuplot failed on " + script_path + " (status " +
                             std::to_string(status) + "): " + log_tail());
  }
  struct stat st;
  if (::stat(png_path.c_str(), &st) != 0 || st.st_size == 0) {
    throw std::runtime_error("gnuplot wrote no image " + png_path + " from " + script_path + ": " +
                             log_tail());
  }
}

}  // namespace internal
}  // namespace pivot::plot
