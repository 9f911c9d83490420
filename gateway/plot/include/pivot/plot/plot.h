// pivot_plot: figures of a recorded run (paper Figs. 8-11) drawn with gnuplot.
//
// Input: an MCAP file written by `pivot record` (services/mcap), payloads CDR-decoded with
// pivot_idl_codec. Topics used: pivot/robot/state (pivot::robot::RobotState) and
// pivot/sim/ground_truth (pivot::robot::GroundTruth). Time axis: the sim `stamp` of the messages,
// in seconds from the earliest stamp of those two topics.
//
// Rendering: for every figure a whitespace-separated data file (NAME.dat, '#' header lines naming
// the columns and units) and a gnuplot script (NAME.gp) are written to the output folder, then
// gnuplot runs as a child process on the script (pngcairo terminal when the gnuplot build has it,
// else png); its output goes to NAME.log. The data files stay, so the numbers behind every figure
// can be checked or re-plotted.
#pragma once

#include <string>
#include <vector>

namespace pivot::plot {

struct PlotOptions {
  /// gnuplot executable: a name looked up in PATH, or a path. Default "gnuplot".
  std::string gnuplot = "gnuplot";
  /// When false only the data files and scripts are written (no PNG, gnuplot not needed).
  bool render = true;
  /// Trailing moving-average window of the contact forces (paper: the last 20 samples), also
  /// used for the averaged p_s curve of Fig. 11.
  int average_window = 20;
  /// Reference line of Fig. 10: the desired grasp force f_xd [N].
  double reference_force_n = 25.0;
  /// Robot mass M_R in eqs. (5)-(6) [kg] (DESIGN §4: 58 kg).
  double robot_mass_kg = 58.0;
  /// A state sample is paired with the ground-truth sample nearest in stamp if they are at most
  /// this far apart [s] (both are published every 5 ms control step with the same stamp).
  double max_pair_gap_s = 0.0025;
  /// Joints drawn in joints.png (names of kJointNames). Default: the right arm.
  std::vector<std::string> joints = {"rsp", "rsr", "rsy", "re", "rwy", "rwp"};
  /// URDF of the robot model; "" = pivot::robot_model::DefaultUrdfPath().
  std::string urdf_path;
  /// PNG size in pixels.
  int width = 1000;
  int height = 650;
  /// False (with the reason in *why) for a non-positive window, mass, gap or size.
  bool IsValid(std::string* why) const;
};

struct PlotSummary {
  /// PNG files written (absolute or as given by out_dir), in the order drawn.
  std::vector<std::string> files;
  /// One line per figure that could not be drawn: "<file>: <why>" (e.g. a topic is absent).
  std::vector<std::string> skipped;
  /// Data files (.dat) written, one per drawn figure.
  std::vector<std::string> data_files;
  size_t state_samples = 0;  ///< RobotState messages decoded
  size_t truth_samples = 0;  ///< GroundTruth messages decoded
};

/// Draws the run's figures into out_dir (created if missing):
///   fig9_box_com.png        box CoM x and y (world) vs time            [ground truth]
///   fig10_contact_forces.png |force| of the right/left wrist sensors, 20-sample moving
///                            averages and the 25 N reference            [state]
///   fig11_balance.png        x of the robot CoM, of p_s (eqs. 5-6, raw and averaged forces)
///                            and of the feet centre vs time             [state + ground truth]
///   joints.png               the options' joint angles vs time          [state]
///   box_yaw.png              box yaw and tilt (inclination) vs time     [ground truth]
/// A figure whose topic is absent (or that has no usable samples) is listed in `skipped`.
/// Throws std::runtime_error with a message naming the file and the problem for: invalid options,
/// a missing / empty / non-MCAP / corrupt file, a topic with an unexpected type, a payload that
/// does not decode, an unwritable out_dir, gnuplot missing (render = true) or failing.
/// A recording without Footer (a killed recorder) is read up to its last complete chunk.
PlotSummary PlotRun(const std::string& mcap_path, const std::string& out_dir,
                    const PlotOptions& options = {});

struct SnapshotOptions {
  /// Sim time [s from the first sample] of the snapshot; the state sample nearest to it is drawn
  /// (and the ground-truth sample nearest to that one).
  double time_s = 0;
  /// Box size (x depth, y width, z height) [m] used when the recording has no metadata giving it.
  /// Default: the paper's box 0.2 x 0.35 x 1.2 m.
  double box_size[3] = {0.2, 0.35, 1.2};
  /// Read the box size from a metadata record named "scenario" or "box" (keys "box.size",
  /// "box_size" or "size": "[dx, dy, dz]", "dx dy dz" or "dx,dy,dz") when present.
  bool box_size_from_metadata = true;
  std::string gnuplot = "gnuplot";
  std::string urdf_path;  ///< "" = DefaultUrdfPath()
  int width = 1400;
  int height = 700;
};

/// Side view (x-z) and top view (x-y), equal axis scales, of the robot (links as segments between
/// consecutive frame origins of each chain from forward kinematics: legs, torso, arms; the head
/// and soles as outlines) and the box (12 edges) at SnapshotOptions::time_s, like the paper's
/// Fig. 8. Writes out_png, plus out_png's stem + ".dat"/".gp"/".log" beside it.
/// Needs pivot/robot/state; without pivot/sim/ground_truth the base is placed with the soles
/// centred on the origin (StandingConfiguration) and no box is drawn (the title says so).
/// Throws std::runtime_error (clear message) as PlotRun does, and when the state topic is absent.
void Snapshot(const std::string& mcap_path, const std::string& out_png,
              const SnapshotOptions& options);

/// Full path of the gnuplot executable `name` (a PATH look-up unless it contains '/'), or "" if
/// there is none. Tests use it to skip rendering checks on machines without gnuplot.
std::string FindGnuplot(const std::string& name = "gnuplot");

}  // namespace pivot::plot
