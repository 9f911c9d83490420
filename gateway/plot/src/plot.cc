#include "pivot/plot/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "pivot/control/static_balance.h"
#include "pivot/robot_model/kinematics.h"
#include "pivot/robot_model/model.h"
#include "recording.h"

namespace pivot::plot {

namespace fs = std::filesystem;
using internal::Recording;

bool PlotOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (average_window < 1) return fail("average_window must be >= 1");
  if (!(robot_mass_kg > 0)) return fail("robot_mass_kg must be > 0");
  if (!(max_pair_gap_s >= 0)) return fail("max_pair_gap_s must be >= 0");
  if (!std::isfinite(reference_force_n)) return fail("reference_force_n must be finite");
  if (width < 100 || height < 100 || width > 10000 || height > 10000) {
    return fail("width and height must be in [100, 10000] pixels");
  }
  if (render && gnuplot.empty()) return fail("gnuplot must name an executable");
  if (joints.empty()) return fail("joints must name at least one joint");
  for (const auto& name : joints) {
    if (std::find_if(robot_model::kJointNames.begin(), robot_model::kJointNames.end(),
                     [&](const char* n) { return name == n; }) == robot_model::kJointNames.end()) {
      return fail("joints: unknown joint '" + name + "' (expected HRP-2 names, e.g. rsp, re)");
    }
  }
  return true;
}

namespace {

// Trailing mean over the last `window` values pushed.
class MovingAverage {
 public:
  explicit MovingAverage(int window) : window_(static_cast<size_t>(window)) {}
  Eigen::Vector3d Push(const Eigen::Vector3d& v) {
    buf_.push_back(v);
    if (buf_.size() > window_) buf_.pop_front();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& x : buf_) sum = sum + x;
    return sum / static_cast<double>(buf_.size());
  }

 private:
  size_t window_;
  std::deque<Eigen::Vector3d> buf_;
};

std::string Fmt(double v) {
  if (!std::isfinite(v)) return "NaN";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// "set yrange [a:b]" around the finite values, padded by 8 %, at least min_span tall (gnuplot's
// autoscale makes a constant series an unreadable [-1:1] axis).
std::string YRange(const std::vector<double>& values, double min_span, double floor_at = NAN) {
  double lo = INFINITY, hi = -INFINITY;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!std::isfinite(lo)) return "set autoscale y\n";
  const double pad = 0.08 * (hi - lo);
  lo -= pad;
  hi += pad;
  if (hi - lo < min_span) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5 * min_span;
    hi = mid + 0.5 * min_span;
  }
  if (std::isfinite(floor_at) && lo < floor_at) {
    hi += floor_at - lo;
    lo = floor_at;
  }
  return "set yrange [" + Fmt(lo) + ":" + Fmt(hi) + "]\n";
}

double Yaw(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

double TiltDeg(const Eigen::Quaterniond& q) {
  const double c = std::clamp(q.toRotationMatrix()(2, 2), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

struct Context {
  const Recording& rec;
  const PlotOptions& options;
  fs::path dir;
  PlotSummary* summary;

  // Writes NAME.dat and NAME.gp, runs gnuplot for NAME.png.
  void Emit(const std::string& name, const std::string& data, const std::string& body) {
    const fs::path dat = dir / (name + ".dat");
    const fs::path gp = dir / (name + ".gp");
    const fs::path png = dir / (name + ".png");
    internal::WriteTextFile(dat.string(), data);
    std::ostringstream s;
    s << "# " << name << ".png from " << rec.path << " (pivot plot)\n"
      << internal::GpTerminal(png.string(), options.width, options.height)
      << "data = " << internal::GpQuote(dat.string()) << "\n"
      << "set grid\nset key outside bottom center horizontal\nset xlabel 'time [s]'\nset autoscale xfix\n"
      << body;
    internal::WriteTextFile(gp.string(), s.str());
    summary->data_files.push_back(dat.string());
    if (options.render) {
      internal::RunGnuplot(options.gnuplot, gp.string(), (dir / (name + ".log")).string(),
                           png.string());
      summary->files.push_back(png.string());
    }
  }
  double T(double stamp) const { return stamp - rec.t0; }
};

void Fig9(Context& c) {
  const auto& tr = c.rec.truth;
  auto com_world = [](const internal::TruthSample& t) {
    return Eigen::Vector3d(t.box_position + t.box_orientation * t.box_com);
  };
  const Eigen::Vector3d p0 = com_world(tr.front());
  std::vector<double> xs, ys;
  std::ostringstream d;
  d << "# box CoM in the world frame (box pose from ground truth composed with box_com)\n"
    << "# t[s] x[m] y[m] z[m] dx[m] dy[m]  (d = displacement from the first sample)\n";
  for (const auto& t : tr) {
    const Eigen::Vector3d p = com_world(t);
    xs.push_back(p.x());
    ys.push_back(p.y());
    d << Fmt(c.T(t.stamp)) << ' ' << Fmt(p.x()) << ' ' << Fmt(p.y()) << ' ' << Fmt(p.z()) << ' '
      << Fmt(p.x() - p0.x()) << ' ' << Fmt(p.y() - p0.y()) << '\n';
  }
  const Eigen::Vector3d p1 = com_world(tr.back());
  char title[160];
  std::snprintf(title, sizeof title,
                "Box centre of mass (world, cf. paper Fig. 9): {/Symbol D}x = %.3f m, "
                "{/Symbol D}y = %.3f m",
                p1.x() - p0.x(), p1.y() - p0.y());
  std::ostringstream s;
  s << "set multiplot layout 2,1 title " << internal::GpQuote(title) << "\n"
    << "set key inside top left\nset ylabel 'box CoM x [m]'\n" << YRange(xs, 0.02)
    << "plot data using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'x'\n"
    << "set ylabel 'box CoM y [m]'\n" << YRange(ys, 0.02)
    << "plot data using 1:3 with lines lw 2 lc rgb '#d62728' title 'y'\n"
    << "unset multiplot\n";
  c.Emit("fig9_box_com", d.str(), s.str());
}

void Fig10(Context& c) {
  MovingAverage avg_r(c.options.average_window), avg_l(c.options.average_window);
  std::vector<double> mags = {0.0, c.options.reference_force_n};
  std::ostringstream d;
  d << "# contact force magnitudes |ft[0].force| (right wrist), |ft[1].force| (left wrist)\n"
    << "# t[s] right[N] left[N] right_avg[N] left_avg[N]  (avg: trailing mean of the last "
    << c.options.average_window << " samples)\n";
  for (const auto& s : c.rec.states) {
    const double fr = s.force_right.norm(), fl = s.force_left.norm();
    mags.push_back(fr);
    mags.push_back(fl);
    const Eigen::Vector3d ar = avg_r.Push(Eigen::Vector3d(fr, 0, 0));
    const Eigen::Vector3d al = avg_l.Push(Eigen::Vector3d(fl, 0, 0));
    d << Fmt(c.T(s.stamp)) << ' ' << Fmt(fr) << ' ' << Fmt(fl) << ' ' << Fmt(ar.x()) << ' '
      << Fmt(al.x()) << '\n';
  }
  const std::string n = std::to_string(c.options.average_window);
  std::ostringstream s;
  s << "set title 'Contact forces of the hands (wrist sensors, cf. paper Fig. 10)'\n"
    << "set ylabel 'force magnitude [N]'\n"
    << YRange(mags, 1.0, 0.0)
    << "plot data using 1:2 with lines lw 0.5 lc rgb '#9ecae1' title 'right (raw)', \\\n"
    << "     data using 1:3 with lines lw 0.5 lc rgb '#fdae6b' title 'left (raw)', \\\n"
    << "     data using 1:4 with lines lw 2 lc rgb '#1f77b4' title 'right, mean of " << n
    << "', \\\n"
    << "     data using 1:5 with lines lw 2 lc rgb '#e6550d' title 'left, mean of " << n
    << "', \\\n"
    << "     " << Fmt(c.options.reference_force_n)
    << " with lines dt 2 lw 1.5 lc rgb 'black' title 'f_{xd} = "
    << Fmt(c.options.reference_force_n) << " N'\n";
  c.Emit("fig10_contact_forces", d.str(), s.str());
}

// Returns false (with the reason) when no state sample pairs with a ground-truth sample.
bool Fig11(Context& c, std::string* why) {
  const std::string urdf =
      c.options.urdf_path.empty() ? robot_model::DefaultUrdfPath() : c.options.urdf_path;
  const robot_model::Model model = robot_model::Model::FromUrdf(urdf);
  robot_model::Data data(model);
  const int f_rw = model.FrameIndex("r_wrist_ft"), f_lw = model.FrameIndex("l_wrist_ft");
  const int f_rh = model.FrameIndex("r_hand_contact"), f_lh = model.FrameIndex("l_hand_contact");
  const int f_rs = model.FrameIndex("r_sole"), f_ls = model.FrameIndex("l_sole");
  MovingAverage avg_r(c.options.average_window), avg_l(c.options.average_window);
  std::ostringstream d;
  d << "# static balancing point p_s (paper eqs. 5-6, pivot::control::ComputeStaticBalancePoint)\n"
    << "# CoM = ground-truth robot CoM; M_R = " << Fmt(c.options.robot_mass_kg) << " kg;\n"
    << "# hand i at its *_hand_contact frame (FK of ground-truth base pose + state joints),\n"
    << "# force applied TO THE BOX f_pi = -R_wrist_ft * ft[i].force (the sensor reads the force\n"
    << "# on the robot). avg: forces averaged over the last " << c.options.average_window
    << " samples.\n"
    << "# t[s] com_x[m] ps_x[m] ps_avg_x[m] feet_centre_x[m] com_y[m] ps_y[m] ps_avg_y[m] "
       "feet_centre_y[m]\n";
  size_t paired = 0;
  std::vector<double> xs;
  robot_model::ConfigVector q;
  for (const auto& s : c.rec.states) {
    const int ti = internal::NearestTruth(c.rec, s.stamp, c.options.max_pair_gap_s);
    if (ti < 0) continue;
    const auto& t = c.rec.truth[ti];
    q.head<3>() = t.base_position;
    q(3) = t.base_orientation.w();
    q(4) = t.base_orientation.x();
    q(5) = t.base_orientation.y();
    q(6) = t.base_orientation.z();
    for (int j = 0; j < robot_model::kNumJoints; ++j) q(7 + j) = s.q[j];
    robot_model::ForwardKinematics(model, q, &data);
    const Eigen::Vector3d f_r = -(robot_model::FramePose(model, data, f_rw).linear() * s.force_right);
    const Eigen::Vector3d f_l = -(robot_model::FramePose(model, data, f_lw).linear() * s.force_left);
    control::HandForce hands[2];
    hands[0].position = robot_model::FramePose(model, data, f_rh).translation();
    hands[1].position = robot_model::FramePose(model, data, f_lh).translation();
    hands[0].force = f_r;
    hands[1].force = f_l;
    const auto raw = control::ComputeStaticBalancePoint(t.com, c.options.robot_mass_kg, hands, 2);
    hands[0].force = avg_r.Push(f_r);
    hands[1].force = avg_l.Push(f_l);
    const auto avg = control::ComputeStaticBalancePoint(t.com, c.options.robot_mass_kg, hands, 2);
    const Eigen::Vector3d feet = 0.5 * (robot_model::FramePose(model, data, f_rs).translation() +
                                        robot_model::FramePose(model, data, f_ls).translation());
    const double nan = std::nan("");
    for (double v : {t.com.x(), raw.valid ? raw.p_s.x() : nan, feet.x()}) xs.push_back(v);
    d << Fmt(c.T(s.stamp)) << ' ' << Fmt(t.com.x()) << ' ' << Fmt(raw.valid ? raw.p_s.x() : nan)
      << ' ' << Fmt(avg.valid ? avg.p_s.x() : nan) << ' ' << Fmt(feet.x()) << ' '
      << Fmt(t.com.y()) << ' ' << Fmt(raw.valid ? raw.p_s.y() : nan) << ' '
      << Fmt(avg.valid ? avg.p_s.y() : nan) << ' ' << Fmt(feet.y()) << '\n';
    ++paired;
  }
  if (paired == 0) {
    *why = "no " + std::string(internal::kStateTopic) + " sample has a " +
           internal::kTruthTopic + " sample within " + Fmt(c.options.max_pair_gap_s) + " s";
    return false;
  }
  std::ostringstream s;
  s << "set title 'Static balancing point and CoM, x (cf. paper Fig. 11)'\n"
    << "set ylabel 'x (world) [m]'\n" << YRange(xs, 0.02)
    << "plot data using 1:3 with lines lw 0.5 lc rgb '#bbbbbb' title 'x_s (raw forces)', \\\n"
    << "     data using 1:4 with lines lw 2 lc rgb '#d62728' title 'x_s (mean of "
    << c.options.average_window << ")', \\\n"
    << "     data using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'CoM x', \\\n"
    << "     data using 1:5 with lines dt 2 lw 1.5 lc rgb 'black' title 'feet centre x'\n";
  c.Emit("fig11_balance", d.str(), s.str());
  return true;
}

void Joints(Context& c) {
  std::vector<int> idx;
  for (const auto& name : c.options.joints) {
    for (int j = 0; j < robot_model::kNumJoints; ++j) {
      if (name == robot_model::kJointNames[j]) idx.push_back(j);
    }
  }
  std::vector<double> angles;
  std::ostringstream d;
  d << "# joint encoder angles [deg] from " << internal::kStateTopic << "\n# t[s]";
  for (const auto& name : c.options.joints) d << ' ' << name << "[deg]";
  d << '\n';
  for (const auto& s : c.rec.states) {
    d << Fmt(c.T(s.stamp));
    for (int j : idx) {
      angles.push_back(s.q[j] * 180.0 / M_PI);
      d << ' ' << Fmt(angles.back());
    }
    d << '\n';
  }
  std::ostringstream s;
  s << "set title 'Joint angles (encoders)'\nset ylabel 'angle [deg]'\n" << YRange(angles, 5.0) << "plot ";
  for (size_t k = 0; k < idx.size(); ++k) {
    if (k) s << ", \\\n     ";
    s << "data using 1:" << k + 2 << " with lines lw 2 title " << internal::GpQuote(c.options.joints[k]);
  }
  s << "\n";
  c.Emit("joints", d.str(), s.str());
}

void BoxYaw(Context& c) {
  std::ostringstream d;
  d << "# box orientation from ground truth: yaw about world z (unwrapped) and tilt (angle of the\n"
    << "# box z axis from vertical, the pivot inclination); box-floor contact points (0: the box is\n"
    << "# off the floor, 1: on a vertex, 2: on an edge, 4: on its face)\n"
    << "# t[s] yaw[deg] tilt[deg] floor_contacts\n";
  std::vector<double> yaws, tilts;
  double prev = 0, offset = 0;
  bool first = true;
  for (const auto& t : c.rec.truth) {
    double yaw = Yaw(t.box_orientation);
    if (!first) {
      while (yaw + offset - prev > M_PI) offset -= 2 * M_PI;
      while (yaw + offset - prev < -M_PI) offset += 2 * M_PI;
    }
    first = false;
    prev = yaw + offset;
    yaws.push_back(prev * 180.0 / M_PI);
    tilts.push_back(TiltDeg(t.box_orientation));
    d << Fmt(c.T(t.stamp)) << ' ' << Fmt(prev * 180.0 / M_PI) << ' '
      << Fmt(TiltDeg(t.box_orientation)) << ' ' << t.box_floor_contacts << '\n';
  }
  std::ostringstream s;
  s << "set multiplot layout 3,1 title 'Box orientation and floor contact (ground truth)'\n"
    << "set key inside top left\nset ylabel 'yaw [deg]'\n" << YRange(yaws, 2.0)
    << "plot data using 1:2 with lines lw 2 lc rgb '#2ca02c' title 'box yaw'\n"
    << "set ylabel 'tilt [deg]'\n" << YRange(tilts, 2.0)
    << "plot data using 1:3 with lines lw 2 lc rgb '#9467bd' title 'box tilt from vertical'\n"
    << "set ylabel 'floor contacts'\nset yrange [-0.5:8.5]\nset ytics 0,1,8\n"
    << "plot data using 1:4 with steps lw 2 lc rgb '#d62728' title 'box-floor contact points'\n"
    << "unset multiplot\n";
  c.Emit("box_yaw", d.str(), s.str());
}

}  // namespace

PlotSummary PlotRun(const std::string& mcap_path, const std::string& out_dir,
                    const PlotOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::runtime_error("pivot plot: invalid options: " + why);
  if (out_dir.empty()) throw std::runtime_error("pivot plot: empty output folder");
  const Recording rec = internal::LoadRecording(mcap_path);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw std::runtime_error("pivot plot: cannot create output folder " + out_dir + ": " +
                             (ec ? ec.message() : "not a directory"));
  }
  if (options.render && FindGnuplot(options.gnuplot).empty()) {
    throw std::runtime_error("pivot plot: gnuplot ('" + options.gnuplot +
                             "') not found; install Debian's gnuplot-nox");
  }
  PlotSummary summary;
  summary.state_samples = rec.states.size();
  summary.truth_samples = rec.truth.size();
  Context c{rec, options, fs::absolute(out_dir), &summary};

  auto missing = [&](const char* topic, bool present) {
    return present ? std::string("topic ") + topic + " has no messages"
                   : std::string("topic ") + topic + " is not in the recording";
  };
  const bool have_state = !rec.states.empty(), have_truth = !rec.truth.empty();
  const std::string no_state = missing(internal::kStateTopic, rec.has_state_topic);
  const std::string no_truth = missing(internal::kTruthTopic, rec.has_truth_topic);

  if (have_truth) Fig9(c);
  else summary.skipped.push_back("fig9_box_com.png: " + no_truth);
  if (have_state) Fig10(c);
  else summary.skipped.push_back("fig10_contact_forces.png: " + no_state);
  if (have_state && have_truth) {
    if (!Fig11(c, &why)) summary.skipped.push_back("fig11_balance.png: " + why);
  } else {
    summary.skipped.push_back("fig11_balance.png: " + (have_state ? no_truth : no_state));
  }
  if (have_state) Joints(c);
  else summary.skipped.push_back("joints.png: " + no_state);
  if (have_truth) BoxYaw(c);
  else summary.skipped.push_back("box_yaw.png: " + no_truth);
  return summary;
}

}  // namespace pivot::plot
