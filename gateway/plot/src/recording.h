// Internal: decoded series of a recording, and the gnuplot runner.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pivot::plot::internal {

inline constexpr char kStateTopic[] = "pivot/robot/state";
inline constexpr char kTruthTopic[] = "pivot/sim/ground_truth";
inline constexpr char kStateType[] = "pivot::robot::RobotState";
inline constexpr char kTruthType[] = "pivot::robot::GroundTruth";

struct StateSample {
  double stamp = 0;  // raw sim stamp [s]
  uint64_t step = 0;
  std::array<double, 30> q{};
  Eigen::Vector3d force_right = Eigen::Vector3d::Zero();  // ft[0].force, sensor frame, on robot
  Eigen::Vector3d force_left = Eigen::Vector3d::Zero();   // ft[1].force
};

struct TruthSample {
  double stamp = 0;
  uint64_t step = 0;
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d box_position = Eigen::Vector3d::Zero();  // bottom-face centre
  Eigen::Quaterniond box_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // robot CoM, world
  Eigen::Vector3d box_com = Eigen::Vector3d::Zero();  // box frame
  int box_floor_contacts = 0;                          // box-floor contact points
  bool fell = false;
};

struct Recording {
  std::string path;
  bool has_state_topic = false;
  bool has_truth_topic = false;
  std::vector<StateSample> states;  // sorted by stamp; samples with a non-finite stamp dropped
  std::vector<TruthSample> truth;   // sorted by stamp
  double t0 = 0;                    // earliest stamp of both series
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> metadata;
};

// Reads and decodes the two topics. Throws std::runtime_error naming the file and the problem.
Recording LoadRecording(const std::string& path);

// Index of the truth sample nearest in stamp to `stamp`, or -1 if farther than max_gap (or none).
int NearestTruth(const Recording& rec, double stamp, double max_gap);
// Index of the state sample nearest in stamp to `stamp` (-1 if there are none).
int NearestState(const Recording& rec, double stamp);

// gnuplot string literal (single quotes, '' for a quote).
std::string GpQuote(const std::string& s);
// Preamble selecting pngcairo (else png) of the given size, writing to png_path.
std::string GpTerminal(const std::string& png_path, int width, int height);
// Runs `gnuplot script_path`, output to log_path. Throws std::runtime_error with the log's tail
// when gnuplot is missing, fails, or leaves no non-empty png_path.
void RunGnuplot(const std::string& gnuplot, const std::string& script_path,
                const std::string& log_path, const std::string& png_path);
// Writes text to path or throws naming it.
void WriteTextFile(const std::string& path, const std::string& text);

}  // namespace pivot::plot::internal
