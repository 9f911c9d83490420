// plot_test: PlotRun / Snapshot on a small synthetic recording written with pivot_mcap.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pivot/idl_codec/idl_codec.h"
#include "pivot/mcap/writer.h"
#include "pivot/plot/plot.h"
#include "pivot/robot_model/kinematics.h"
#include "pivot/robot_model/model.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kDt = 0.005;
constexpr int kSteps = 600;  // 3 s
constexpr double kBoxX0 = 0.45;
constexpr double kBoxTravel = 0.07;

json V(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }

struct Options {
  bool state = true;
  bool truth = true;
  std::string box_size_metadata;  // "" = none
  uint64_t chunk_size = 1u << 20;
};

// 3 s of half-sitting states with wrist forces ramping to 25 N in the first second, and ground
// truth with the box sliding kBoxTravel in x and turning 10 degrees.
void WriteRecording(const std::string& path, const Options& o) {
  const auto& types = pivot::idl_codec::ProjectTypes();
  const auto& state_type = types.Get("pivot::robot::RobotState");
  const auto& truth_type = types.Get("pivot::robot::GroundTruth");
  const auto model = pivot::robot_model::Model::FromUrdf(pivot::robot_model::DefaultUrdfPath());
  pivot::robot_model::Data data(model);
  const auto joints = pivot::robot_model::Model::HalfSitting();
  const auto q = pivot::robot_model::StandingConfiguration(model, joints);
  pivot::robot_model::ForwardKinematics(model, q, &data);

  pivot::mcap::WriterOptions wo;
  wo.chunk_size = o.chunk_size;
  pivot::mcap::Writer w(path, wo);
  w.WriteMetadata({"pivot", {{"version", "test"}}});
  if (!o.box_size_metadata.empty()) w.WriteMetadata({"scenario", {{"box.size", o.box_size_metadata}}});
  const uint16_t ss = w.AddSchema("pivot::robot::RobotState", "omgidl",
                                  pivot::idl_codec::OmgIdlSchema(state_type));
  const uint16_t ts = w.AddSchema("pivot::robot::GroundTruth", "omgidl",
                                  pivot::idl_codec::OmgIdlSchema(truth_type));
  // Only the wanted topics get a channel, as a recording without that topic would have.
  const uint16_t sc = o.state ? w.AddChannel(ss, "pivot/robot/state", "cdr") : 0;
  const uint16_t tc = o.truth ? w.AddChannel(ts, "pivot/sim/ground_truth", "cdr") : 0;
  for (int k = 0; k < kSteps; ++k) {
    const double t = 10.0 + k * kDt;  // stamps need not start at 0
    const double f = 25.0 * std::min(1.0, k * kDt / 1.0);
    const uint64_t ns = static_cast<uint64_t>(t * 1e9);
    if (o.state) {
      json s;
      s["step"] = k;
      s["stamp"] = t;
      s["q"] = json::array();
      s["dq"] = json::array();
      s["tau"] = json::array();
      for (int j = 0; j < 30; ++j) {
        s["q"].push_back(joints(j));
        s["dq"].push_back(0.0);
        s["tau"].push_back(0.0);
      }
      s["ft"] = json::array();
      // Right: 3-4-5 triangle so the norm is f; left: along one axis.
      s["ft"].push_back({{"force", V(0.6 * f, 0.0, -0.8 * f)}, {"torque", V(0, 0, 0)}});
      s["ft"].push_back({{"force", V(0.0, f, 0.0)}, {"torque", V(0, 0, 0)}});
      for (int i = 0; i < 2; ++i) s["ft"].push_back({{"force", V(0, 0, 290)}, {"torque", V(0, 0, 0)}});
      s["imu"] = {{"orientation", {{"w", 1.0}, {"x", 0.0}, {"y", 0.0}, {"z", 0.0}}},
                  {"angular_velocity", V(0, 0, 0)},
                  {"linear_acceleration", V(0, 0, 9.81)}};
      s["command_rejects"] = 0;
      s["holding"] = false;
      const auto bytes = pivot::idl_codec::Encode(state_type, s);
      w.Write(sc, ns, ns, bytes.data(), bytes.size());
    }
    if (o.truth) {
      const double a = static_cast<double>(k) / (kSteps - 1);
      const double yaw = 10.0 * M_PI / 180.0 * a;
      json g;
      g["step"] = k;
      g["stamp"] = t;
      g["base"] = {{"position", V(q(0), q(1), q(2))},
                   {"orientation", {{"w", q(3)}, {"x", q(4)}, {"y", q(5)}, {"z", q(6)}}}};
      g["box"] = {{"position", V(kBoxX0 + kBoxTravel * a, 0.0, 0.0)},
                  {"orientation",
                   {{"w", std::cos(yaw / 2)}, {"x", 0.0}, {"y", 0.0}, {"z", std::sin(yaw / 2)}}}};
      g["com"] = V(data.com.x(), data.com.y(), data.com.z());
      g["box_mass"] = 3.0;
      g["box_com"] = V(0.0, 0.0, 0.6);
      g["box_body_contact_force"] = 0.0;
      g["box_body_contact_link"] = "";
      g["box_floor_contacts"] = json::array({V(kBoxX0 - 0.1, -0.175, 0), V(kBoxX0 + 0.1, 0.175, 0)});
      g["fell"] = false;
      const auto bytes = pivot::idl_codec::Encode(truth_type, g);
      w.Write(tc, ns, ns, bytes.data(), bytes.size());
    }
  }
  w.Close();
}

// Rows of a .dat file (comment lines skipped).
std::vector<std::vector<double>> ReadDat(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::vector<double> row;
    std::string tok;
    while (in >> tok) row.push_back(tok == "NaN" ? std::nan("") : std::stod(tok));
    rows.push_back(row);
  }
  return rows;
}

bool IsPng(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  const unsigned char expect[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return f.gcount() == 8 && std::equal(magic, magic + 8, reinterpret_cast<const char*>(expect)) &&
         fs::file_size(path) > 1000;
}

class PlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pivot_plot_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    have_gnuplot_ = !pivot::plot::FindGnuplot().empty();
  }
  void TearDown() override {
    // PIVOT_PLOT_KEEP=1 keeps the figures for a look.
    if (!HasFailure() && !std::getenv("PIVOT_PLOT_KEEP")) fs::remove_all(dir_);
  }
  fs::path dir_;
  bool have_gnuplot_ = false;
};

TEST_F(PlotTest, DrawsEveryFigureWithTheExpectedData) {
  const std::string mcap = (dir_ / "run.mcap").string();
  WriteRecording(mcap, {});
  pivot::plot::PlotOptions options;
  options.render = have_gnuplot_;
  const auto summary = pivot::plot::PlotRun(mcap, (dir_ / "fig").string(), options);
  EXPECT_TRUE(summary.skipped.empty()) << summary.skipped.front();
  EXPECT_EQ(summary.state_samples, static_cast<size_t>(kSteps));
  EXPECT_EQ(summary.truth_samples, static_cast<size_t>(kSteps));
  ASSERT_EQ(summary.data_files.size(), 5u);

  // Fig. 9: box CoM = box position + R(yaw) * (0, 0, 0.6): x moves by kBoxTravel, time from 0.
  const auto box = ReadDat((dir_ / "fig" / "fig9_box_com.dat").string());
  ASSERT_EQ(box.size(), static_cast<size_t>(kSteps));
  EXPECT_NEAR(box.front()[0], 0.0, 1e-9);
  EXPECT_NEAR(box.back()[0], (kSteps - 1) * kDt, 1e-6);
  EXPECT_NEAR(box.front()[1], kBoxX0, 1e-9);
  EXPECT_NEAR(box.back()[1] - box.front()[1], kBoxTravel, 1e-9);
  EXPECT_NEAR(box.back()[3], 0.6, 1e-9);  // z: bottom centre + 0.6 m up
  EXPECT_NEAR(box.back()[4], kBoxTravel, 1e-9);

  // Fig. 10: both magnitudes ramp to 25 N; the 20-sample mean lags the ramp and then settles.
  const auto forces = ReadDat((dir_ / "fig" / "fig10_contact_forces.dat").string());
  ASSERT_EQ(forces.size(), static_cast<size_t>(kSteps));
  EXPECT_NEAR(forces.front()[1], 0.0, 1e-9);
  EXPECT_NEAR(forces.back()[1], 25.0, 1e-6);
  EXPECT_NEAR(forces.back()[2], 25.0, 1e-6);
  EXPECT_NEAR(forces.back()[3], 25.0, 1e-6);
  // At k = 100 (t = 0.5 s) the raw force is 12.5 N, the mean of k = 81..100 is 25*(90.5*0.005).
  EXPECT_NEAR(forces[100][1], 12.5, 1e-6);
  EXPECT_NEAR(forces[100][3], 25.0 * 90.5 * kDt, 1e-6);

  // Fig. 11: no force at t = 0, so x_s = CoM x; then the forces move x_s but not the CoM.
  const auto bal = ReadDat((dir_ / "fig" / "fig11_balance.dat").string());
  ASSERT_EQ(bal.size(), static_cast<size_t>(kSteps));
  ASSERT_EQ(bal.front().size(), 9u);
  EXPECT_NEAR(bal.front()[2], bal.front()[1], 1e-9);
  EXPECT_NEAR(bal.front()[3], bal.front()[1], 1e-9);
  EXPECT_NEAR(bal.front()[4], 0.0, 1e-9);  // StandingConfiguration centres the feet on x = 0
  EXPECT_NEAR(bal.back()[1], bal.front()[1], 1e-12);
  EXPECT_GT(std::abs(bal.back()[2] - bal.back()[1]), 1e-3);
  EXPECT_NEAR(bal.back()[3], bal.back()[2], 1e-9);  // forces constant over the last window

  // Joints: half-sitting right elbow -0.5236 rad = -30 deg (4th default joint, column 5).
  const auto jt = ReadDat((dir_ / "fig" / "joints.dat").string());
  ASSERT_EQ(jt.front().size(), 7u);
  EXPECT_NEAR(jt.back()[4], -30.0, 1e-3);

  // Box yaw ramps to 10 degrees, no tilt.
  const auto yaw = ReadDat((dir_ / "fig" / "box_yaw.dat").string());
  EXPECT_NEAR(yaw.back()[1], 10.0, 1e-6);
  EXPECT_NEAR(yaw.back()[2], 0.0, 1e-4);
  EXPECT_EQ(yaw.back()[3], 2.0);  // the recording's two box-floor contact points

  if (!have_gnuplot_) GTEST_SKIP() << "gnuplot not installed: PNG rendering not checked";
  ASSERT_EQ(summary.files.size(), 5u);
  for (const char* name : {"fig9_box_com.png", "fig10_contact_forces.png", "fig11_balance.png",
                           "joints.png", "box_yaw.png"}) {
    const std::string png = (dir_ / "fig" / name).string();
    EXPECT_NE(std::find(summary.files.begin(), summary.files.end(), png), summary.files.end())
        << name;
    EXPECT_TRUE(IsPng(png)) << png;
  }
}

TEST_F(PlotTest, MissingTopicIsSkippedWithTheReason) {
  const std::string mcap = (dir_ / "state_only.mcap").string();
  Options o;
  o.truth = false;
  WriteRecording(mcap, o);
  pivot::plot::PlotOptions options;
  options.render = have_gnuplot_;
  const auto summary = pivot::plot::PlotRun(mcap, (dir_ / "fig").string(), options);
  ASSERT_EQ(summary.skipped.size(), 3u);
  for (const auto& line : summary.skipped) {
    EXPECT_NE(line.find("pivot/sim/ground_truth"), std::string::npos) << line;
  }
  EXPECT_EQ(summary.skipped[0].rfind("fig9_box_com.png:", 0), 0u) << summary.skipped[0];
  EXPECT_EQ(summary.skipped[1].rfind("fig11_balance.png:", 0), 0u) << summary.skipped[1];
  EXPECT_EQ(summary.skipped[2].rfind("box_yaw.png:", 0), 0u) << summary.skipped[2];
  EXPECT_EQ(summary.data_files.size(), 2u);
  EXPECT_FALSE(fs::exists(dir_ / "fig" / "fig9_box_com.dat"));
  if (have_gnuplot_) {
    EXPECT_EQ(summary.files.size(), 2u);
    EXPECT_TRUE(IsPng((dir_ / "fig" / "fig10_contact_forces.png").string()));
  }
}

TEST_F(PlotTest, BadInputGivesAClearError) {
  const std::string text = (dir_ / "notes.txt").string();
  std::ofstream(text) << "this is not an MCAP file, just some text that is long enough\n";
  try {
    pivot::plot::PlotRun(text, (dir_ / "fig").string());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("MCAP"), std::string::npos) << what;
    EXPECT_NE(what.find("notes.txt"), std::string::npos) << what;
  }
  EXPECT_THROW(pivot::plot::PlotRun((dir_ / "absent.mcap").string(), (dir_ / "fig").string()),
               std::runtime_error);
  const std::string empty = (dir_ / "empty.mcap").string();
  std::ofstream(empty).close();
  EXPECT_THROW(pivot::plot::PlotRun(empty, (dir_ / "fig").string()), std::runtime_error);
  pivot::plot::PlotOptions bad;
  bad.joints = {"elbow"};
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("elbow"), std::string::npos);
  EXPECT_THROW(pivot::plot::PlotRun(text, (dir_ / "fig").string(), bad), std::runtime_error);
}

TEST_F(PlotTest, TruncatedRecordingIsReadUpToItsLastCompleteChunk) {
  const std::string full = (dir_ / "full.mcap").string();
  Options o;
  o.chunk_size = 16 * 1024;
  WriteRecording(full, o);
  // A killed recorder leaves no summary or footer: keep the first half of the bytes.
  const std::string cut = (dir_ / "cut.mcap").string();
  {
    std::ifstream in(full, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  pivot::plot::PlotOptions options;
  options.render = false;
  const auto summary = pivot::plot::PlotRun(cut, (dir_ / "fig").string(), options);
  EXPECT_GT(summary.state_samples, 100u);
  EXPECT_LT(summary.state_samples, static_cast<size_t>(kSteps));
  EXPECT_TRUE(summary.skipped.empty());
  EXPECT_TRUE(summary.files.empty());  // render = false: data and scripts only
  EXPECT_EQ(summary.data_files.size(), 5u);
  EXPECT_TRUE(fs::exists(dir_ / "fig" / "fig11_balance.gp"));
}

TEST_F(PlotTest, SnapshotDrawsRobotAndBox) {
  if (!have_gnuplot_) GTEST_SKIP() << "gnuplot not installed";
  const std::string mcap = (dir_ / "run.mcap").string();
  Options o;
  o.box_size_metadata = "[0.3, 0.4, 1.0]";
  WriteRecording(mcap, o);
  pivot::plot::SnapshotOptions options;
  options.time_s = 2.0;
  const std::string png = (dir_ / "snap" / "t2.png").string();
  pivot::plot::Snapshot(mcap, png, options);
  EXPECT_TRUE(IsPng(png));
  std::ifstream gp((dir_ / "snap" / "t2.gp").string());
  std::stringstream script;
  script << gp.rdbuf();
  EXPECT_NE(script.str().find("0.300000 x 0.400000 x 1.000000 m (metadata scenario)"),
            std::string::npos);
  EXPECT_NE(script.str().find("t = 2.000 s"), std::string::npos);
  // The box block holds 12 edges; its top corners are 1.0 m up; the robot reaches ~1.5 m.
  std::ifstream dat((dir_ / "snap" / "t2.dat").string());
  std::string line;
  int block = 0, box_points = 0, blank = 0;
  double box_z_max = 0, robot_z_max = 0;
  while (std::getline(dat, line)) {
    if (line.empty()) {
      if (++blank == 2) ++block;
      continue;
    }
    blank = 0;
    if (line[0] == '#') continue;
    std::istringstream in(line);
    double x, y, z;
    in >> x >> y >> z;
    if (block == 4) {
      ++box_points;
      box_z_max = std::max(box_z_max, z);
    }
    if (block == 3) robot_z_max = std::max(robot_z_max, z);
  }
  EXPECT_EQ(box_points, 24);
  EXPECT_NEAR(box_z_max, 1.0, 1e-6);
  EXPECT_GT(robot_z_max, 1.2);
  EXPECT_LT(robot_z_max, 1.6);

  // Without the state topic there is nothing to draw: a clear error.
  const std::string truth_only = (dir_ / "truth_only.mcap").string();
  Options t;
  t.state = false;
  WriteRecording(truth_only, t);
  try {
    pivot::plot::Snapshot(truth_only, (dir_ / "x.png").string(), options);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("pivot/robot/state"), std::string::npos) << e.what();
  }
}

}  // namespace
