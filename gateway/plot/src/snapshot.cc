#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "pivot/plot/plot.h"
#include "pivot/robot_model/kinematics.h"
#include "pivot/robot_model/model.h"
#include "recording.h"

namespace pivot::plot {

namespace fs = std::filesystem;

namespace {

// Kinematic chains drawn as polylines through the frame origins (frames absent from the model
// are left out, so a model with fewer intermediate links still draws).
const std::vector<std::vector<const char*>> kChains = {
    {"waist", "r_hip_yaw", "r_hip_roll", "r_thigh", "r_shank", "r_ankle_pitch", "r_foot", "r_sole"},
    {"waist", "l_hip_yaw", "l_hip_roll", "l_thigh", "l_shank", "l_ankle_pitch", "l_foot", "l_sole"},
    {"waist", "torso_yaw", "chest", "neck_yaw", "head"},
    {"chest", "r_shoulder_pitch", "r_shoulder_roll", "r_upper_arm", "r_forearm", "r_wrist_yaw",
     "r_hand", "r_hand_contact"},
    {"chest", "l_shoulder_pitch", "l_shoulder_roll", "l_upper_arm", "l_forearm", "l_wrist_yaw",
     "l_hand", "l_hand_contact"},
};

// "[0.2, 0.35, 1.2]", "0.2 0.35 1.2" or "0.2,0.35,1.2" -> three positive numbers.
std::optional<std::array<double, 3>> ParseSize(const std::string& text) {
  std::string s = text;
  for (char& ch : s) {
    if (ch == '[' || ch == ']' || ch == ',' || ch == '(' || ch == ')') ch = ' ';
  }
  std::istringstream in(s);
  std::array<double, 3> v{};
  for (double& x : v) {
    if (!(in >> x) || !(x > 0) || !std::isfinite(x)) return std::nullopt;
  }
  std::string rest;
  if (in >> rest) return std::nullopt;
  return v;
}

std::string F(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6f", v);
  return b;
}

struct Drawing {
  std::ostringstream out;
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity()};
  void Point(const Eigen::Vector3d& p) {
    out << F(p.x()) << ' ' << F(p.y()) << ' ' << F(p.z()) << '\n';
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], p[i]);
      hi[i] = std::max(hi[i], p[i]);
    }
  }
  void Segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    Point(a);
    Point(b);
    out << '\n';
  }
  // 12 edges of the box [-h, h] (x, y) x [z0, z1] placed by X.
  void BoxEdges(const Eigen::Isometry3d& X, const Eigen::Vector3d& lo_c, const Eigen::Vector3d& hi_c) {
    auto corner = [&](int i) {
      return Eigen::Vector3d(X * Eigen::Vector3d((i & 1) ? hi_c.x() : lo_c.x(),
                                                 (i & 2) ? hi_c.y() : lo_c.y(),
                                                 (i & 4) ? hi_c.z() : lo_c.z()));
    };
    for (int i = 0; i < 8; ++i) {
      for (int bit = 1; bit < 8; bit <<= 1) {
        if (!(i & bit)) Segment(corner(i), corner(i | bit));
      }
    }
  }
  void EndBlock() { out << "\n\n"; }
};

}  // namespace

void Snapshot(const std::string& mcap_path, const std::string& out_png,
              const SnapshotOptions& options) {
  if (out_png.empty()) throw std::runtime_error("pivot snapshot: empty output file name");
  if (!std::isfinite(options.time_s)) throw std::runtime_error("pivot snapshot: time is not finite");
  if (options.width < 100 || options.height < 100 || options.width > 10000 ||
      options.height > 10000) {
    throw std::runtime_error("pivot snapshot: width and height must be in [100, 10000] pixels");
  }
  std::array<double, 3> box_size = {options.box_size[0], options.box_size[1], options.box_size[2]};
  for (double v : box_size) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw std::runtime_error("pivot snapshot: box_size must be three positive numbers");
    }
  }
  if (FindGnuplot(options.gnuplot).empty()) {
    throw std::runtime_error("pivot snapshot: gnuplot ('" + options.gnuplot +
                             "') not found; install Debian's gnuplot-nox");
  }
  const internal::Recording rec = internal::LoadRecording(mcap_path);
  if (rec.states.empty()) {
    throw std::runtime_error("pivot snapshot: " + mcap_path + ": topic " + internal::kStateTopic +
                             (rec.has_state_topic ? " has no messages" : " is not in the recording"));
  }
  std::string size_source = "default";
  if (options.box_size_from_metadata) {
    for (const auto& [name, kv] : rec.metadata) {
      if (name != "scenario" && name != "box") continue;
      for (const char* key : {"box.size", "box_size", "size"}) {
        auto it = kv.find(key);
        if (it == kv.end()) continue;
        const auto parsed = ParseSize(it->second);
        if (!parsed) {
          throw std::runtime_error("pivot snapshot: " + mcap_path + ": metadata '" + name + "' key '" +
                                   key + "' is not three positive numbers: '" + it->second + "'");
        }
        box_size = *parsed;
        size_source = "metadata " + name;
      }
    }
  }

  const int si = internal::NearestState(rec, rec.t0 + options.time_s);
  const internal::StateSample& s = rec.states[si];
  const int ti = internal::NearestTruth(rec, s.stamp, std::numeric_limits<double>::infinity());

  const std::string urdf =
      options.urdf_path.empty() ? robot_model::DefaultUrdfPath() : options.urdf_path;
  const robot_model::Model model = robot_model::Model::FromUrdf(urdf);
  robot_model::Data data(model);
  robot_model::JointVector joints;
  for (int j = 0; j < robot_model::kNumJoints; ++j) joints(j) = s.q[j];
  robot_model::ConfigVector q;
  if (ti >= 0) {
    const auto& t = rec.truth[ti];
    q.head<3>() = t.base_position;
    q(3) = t.base_orientation.w();
    q(4) = t.base_orientation.x();
    q(5) = t.base_orientation.y();
    q(6) = t.base_orientation.z();
    q.tail<robot_model::kNumJoints>() = joints;
  } else {
    q = robot_model::StandingConfiguration(model, joints);
  }
  robot_model::ForwardKinematics(model, q, &data);
  auto origin = [&](int frame) {
    return Eigen::Vector3d(robot_model::FramePose(model, data, frame).translation());
  };

  Drawing d;
  d.out << "# pivot snapshot of " << mcap_path << " at t = " << F(s.stamp - rec.t0)
        << " s; x y z [m] world; blocks: 0 links, 1 joints, 2 soles, 3 head, 4 box, 5 CoM\n";
  // 0: links.
  for (const auto& chain : kChains) {
    std::vector<int> frames;
    for (const char* name : chain) {
      const int f = model.FindFrame(name);
      if (f >= 0) frames.push_back(f);
    }
    for (size_t k = 0; k + 1 < frames.size(); ++k) d.Segment(origin(frames[k]), origin(frames[k + 1]));
  }
  d.EndBlock();
  // 1: frame origins (joints).
  for (const auto& chain : kChains) {
    for (const char* name : chain) {
      const int f = model.FindFrame(name);
      if (f >= 0) d.Point(origin(f));
    }
  }
  d.EndBlock();
  // 2: soles as rectangles in the sole frames (size from the model's sole collision box).
  for (const char* sole : {"r_sole", "l_sole"}) {
    const int f = model.FindFrame(sole);
    if (f < 0) continue;
    Eigen::Vector2d half(0.2172 / 2, 0.138 / 2);
    for (const auto& shape : model.collision_shapes()) {
      if (shape.name == sole && shape.type == robot_model::CollisionShape::Type::kBox) {
        half = shape.size.head<2>() / 2;
      }
    }
    const Eigen::Isometry3d& X = robot_model::FramePose(model, data, f);
    const Eigen::Vector3d c[4] = {X * Eigen::Vector3d(-half.x(), -half.y(), 0),
                                  X * Eigen::Vector3d(half.x(), -half.y(), 0),
                                  X * Eigen::Vector3d(half.x(), half.y(), 0),
                                  X * Eigen::Vector3d(-half.x(), half.y(), 0)};
    for (int k = 0; k < 4; ++k) d.Segment(c[k], c[(k + 1) % 4]);
  }
  d.EndBlock();
  // 3: head outline (its collision boxes).
  const int head = model.FindFrame("head");
  bool head_drawn = false;
  if (head >= 0) {
    const int body = model.frames()[head].body;
    for (const auto& shape : model.collision_shapes()) {
      if (shape.body != body || shape.type != robot_model::CollisionShape::Type::kBox) continue;
      const Eigen::Isometry3d X = data.body_pose[body] * shape.placement;
      d.BoxEdges(X, -shape.size / 2, shape.size / 2);
      head_drawn = true;
    }
  }
  if (!head_drawn) d.Point(origin(model.FindFrame("waist")));  // keeps the block non-empty
  d.EndBlock();
  // 4: box.
  if (ti >= 0) {
    const auto& t = rec.truth[ti];
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = t.box_orientation.toRotationMatrix();
    X.translation() = t.box_position;
    d.BoxEdges(X, Eigen::Vector3d(-box_size[0] / 2, -box_size[1] / 2, 0),
               Eigen::Vector3d(box_size[0] / 2, box_size[1] / 2, box_size[2]));
  } else {
    d.Point(origin(model.FindFrame("waist")));
  }
  d.EndBlock();
  // 5: robot CoM and its floor projection.
  const Eigen::Vector3d com = ti >= 0 ? rec.truth[ti].com : data.com;
  d.Point(com);
  d.Point(Eigen::Vector3d(com.x(), com.y(), 0));
  d.EndBlock();

  const fs::path png = fs::absolute(out_png);
  std::error_code ec;
  if (png.has_parent_path()) fs::create_directories(png.parent_path(), ec);
  const fs::path stem = png.parent_path() / png.stem();
  const std::string dat = stem.string() + ".dat", gp = stem.string() + ".gp",
                    log = stem.string() + ".log";
  internal::WriteTextFile(dat, d.out.str());

  const double pad = 0.1;
  const double x0 = d.lo[0] - pad, x1 = d.hi[0] + pad;
  const double y0 = d.lo[1] - pad, y1 = d.hi[1] + pad;
  const double z0 = std::min(0.0, d.lo[2]) - 0.05, z1 = d.hi[2] + pad;
  char title[256];
  std::snprintf(title, sizeof title, "Snapshot at t = %.3f s (requested %.3f s)%s", s.stamp - rec.t0,
                options.time_s,
                ti >= 0 ? "" : " - no ground truth: base placed on the origin, box not drawn");
  std::ostringstream g;
  g << "# snapshot from " << mcap_path << " (pivot snapshot); box " << F(box_size[0]) << " x "
    << F(box_size[1]) << " x " << F(box_size[2]) << " m (" << size_source << ")\n"
    << internal::GpTerminal(png.string(), options.width, options.height)
    << "data = " << internal::GpQuote(dat) << "\n"
    << "set multiplot layout 1,2 title " << internal::GpQuote(title) << " noenhanced\n"
    << "set grid\nset size ratio -1\nset key below horizontal\n"
    << "set xrange [" << F(x0) << ":" << F(x1) << "]\n"
    << "set title 'side view (x-z)'\nset xlabel 'x [m]'\nset ylabel 'z [m]'\n"
    << "set yrange [" << F(z0) << ":" << F(z1) << "]\n"
    << "plot 0 with lines lw 2 lc rgb '#8c564b' title 'ground', \\\n"
    << "     data index 0 using 1:3 with lines lw 3 lc rgb '#1f77b4' title 'robot links', \\\n"
    << "     data index 1 using 1:3 with points pt 7 ps 0.6 lc rgb '#08306b' notitle, \\\n"
    << "     data index 2 using 1:3 with lines lw 2 lc rgb '#2ca02c' title 'soles', \\\n"
    << "     data index 3 using 1:3 with lines lw 1.5 lc rgb '#1f77b4' notitle, \\\n";
  if (ti >= 0) {
    g << "     data index 4 using 1:3 with lines lw 2 lc rgb '#d62728' title 'box', \\\n";
  }
  g << "     data index 5 using 1:3 with linespoints dt 3 pt 6 ps 1.2 lc rgb 'black' title 'CoM'\n"
    << "set title 'top view (x-y)'\nset ylabel 'y [m]'\n"
    << "set yrange [" << F(y0) << ":" << F(y1) << "]\n"
    << "plot data index 0 using 1:2 with lines lw 3 lc rgb '#1f77b4' title 'robot links', \\\n"
    << "     data index 1 using 1:2 with points pt 7 ps 0.6 lc rgb '#08306b' notitle, \\\n"
    << "     data index 2 using 1:2 with lines lw 2 lc rgb '#2ca02c' title 'soles', \\\n"
    << "     data index 3 using 1:2 with lines lw 1.5 lc rgb '#1f77b4' notitle, \\\n";
  if (ti >= 0) {
    g << "     data index 4 using 1:2 with lines lw 2 lc rgb '#d62728' title 'box', \\\n";
  }
  g << "     data index 5 using 1:2 with points pt 6 ps 1.2 lc rgb 'black' title 'CoM'\n"
    << "unset multiplot\n";
  internal::WriteTextFile(gp, g.str());
  internal::RunGnuplot(options.gnuplot, gp, log, png.string());
}

}  // namespace pivot::plot
