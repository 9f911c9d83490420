#include "pivot/pivot_geometry/pivot_motion.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

namespace pivot::pivot_geometry {
namespace {

constexpr double kDeg = M_PI / 180.0;

bool AllFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Horizontal distance of the other bottom vertices from the axis line through v, signed so
// that a positive rotation about axis_box raises a vertex with positive distance.
void LeverArms(const BoxGeometry& box, Vertex v, const Eigen::Vector3d& u, double out[3]) {
  const Eigen::Vector3d nu = box.BottomVertex(v);
  const Vertex all[] = {Vertex::kNearRight, Vertex::kNearLeft, Vertex::kFarRight,
                        Vertex::kFarLeft};
  int k = 0;
  for (Vertex w : all) {
    if (w == v) continue;
    const Eigen::Vector3d p = box.BottomVertex(w) - nu;
    out[k++] = u.x() * p.y() - u.y() * p.x();
  }
}

std::string StepLabel(int index, const PivotStep& s) {
  std::ostringstream os;
  os << "step " << index << " (" << StepTypeName(s.type) << ")";
  return os.str();
}

}  // namespace

const char* StepTypeName(StepType t) {
  switch (t) {
    case StepType::kIncline: return "incline";
    case StepType::kRotate: return "rotate";
    case StepType::kStep: return "step";
  }
  return "unknown";
}

bool ParseStepType(std::string_view name, StepType* t) {
  for (StepType c : {StepType::kIncline, StepType::kRotate, StepType::kStep}) {
    if (name == StepTypeName(c)) {
      if (t != nullptr) *t = c;
      return true;
    }
  }
  return false;
}

PivotStep PivotStep::Incline(Vertex v, const Eigen::Vector3d& axis_box, double angle_rad,
                             double duration_s) {
  PivotStep s;
  s.type = StepType::kIncline;
  s.vertex = v;
  s.axis = axis_box;
  s.angle_rad = angle_rad;
  s.duration_s = duration_s;
  return s;
}

PivotStep PivotStep::Rotate(Vertex v, double angle_rad, double duration_s) {
  PivotStep s;
  s.type = StepType::kRotate;
  s.vertex = v;
  s.axis = Eigen::Vector3d::UnitZ();
  s.angle_rad = angle_rad;
  s.duration_s = duration_s;
  return s;
}

PivotStep PivotStep::RobotStep(double distance_m, double duration_s, double lateral_m,
                               double turn_rad) {
  PivotStep s;
  s.type = StepType::kStep;
  s.distance_m = distance_m;
  s.lateral_m = lateral_m;
  s.turn_rad = turn_rad;
  s.duration_s = duration_s;
  return s;
}

Eigen::Vector3d PaperInclineAxis(Vertex v) {
  switch (v) {
    case Vertex::kNearRight: return Eigen::Vector3d(3.0, -1.0, 0.0);
    case Vertex::kNearLeft: return Eigen::Vector3d(3.0, 1.0, 0.0);
    case Vertex::kFarRight: return Eigen::Vector3d(3.0, 1.0, 0.0);
    case Vertex::kFarLeft: return Eigen::Vector3d(3.0, -1.0, 0.0);
  }
  return Eigen::Vector3d::UnitX();
}

int LiftingSign(const BoxGeometry& box, Vertex v, const Eigen::Vector3d& axis_box) {
  const Eigen::Vector2d h(axis_box.x(), axis_box.y());
  if (!axis_box.allFinite() || h.norm() <= 0.0) return 0;
  const Eigen::Vector3d u(h.x() / h.norm(), h.y() / h.norm(), 0.0);
  double d[3];
  LeverArms(box, v, u, d);
  // A vertex closer than this to the axis line would stay (numerically) on the floor.
  const double eps = 1e-9 * std::max({box.dx(), box.dy(), 1.0});
  bool all_pos = true, all_neg = true;
  for (double di : d) {
    all_pos = all_pos && di > eps;
    all_neg = all_neg && di < -eps;
  }
  return all_pos ? 1 : (all_neg ? -1 : 0);
}

std::vector<PivotStep> PaperTable2Sequence() {
  const Vertex nr = Vertex::kNearRight, nl = Vertex::kNearLeft;
  return {
      PivotStep::Incline(nr, Eigen::Vector3d(3, -1, 0), 5.0 * kDeg, 1.0),
      PivotStep::Rotate(nr, -15.0 * kDeg, 3.0),
      PivotStep::Incline(nr, Eigen::Vector3d(3, -1, 0), -5.0 * kDeg, 1.0),
      PivotStep::Incline(nl, Eigen::Vector3d(3, 1, 0), -5.0 * kDeg, 1.0),
      PivotStep::Rotate(nl, 15.0 * kDeg, 3.0),
      PivotStep::Incline(nl, Eigen::Vector3d(3, 1, 0), 5.0 * kDeg, 1.0),
  };
}

BoxPose3 PoseOf(const BoxGeometry& box, const PivotState& state) {
  const BoxPose3 rest = BoxPose3::FromFloor(state.rest);
  if (!state.inclined || state.alpha_rad == 0.0) return rest;
  const Eigen::Vector3d nu = rest * box.BottomVertex(state.vertex);
  const Eigen::Vector3d axis_w = rest.rotation * state.axis_box;
  const Eigen::Matrix3d q = Eigen::AngleAxisd(state.alpha_rad, axis_w).toRotationMatrix();
  BoxPose3 p;
  p.rotation = q * rest.rotation;
  p.translation = nu + q * (rest.translation - nu);
  return p;
}

double MinJerk(double tau, double* ds_dtau, double* d2s_dtau2) {
  const double t = std::clamp(tau, 0.0, 1.0);
  const double t2 = t * t, t3 = t2 * t;
  if (ds_dtau != nullptr) *ds_dtau = 30.0 * t2 * (1.0 - t) * (1.0 - t);
  if (d2s_dtau2 != nullptr) *d2s_dtau2 = 60.0 * t * (1.0 - t) * (1.0 - 2.0 * t);
  return t3 * (10.0 - 15.0 * t + 6.0 * t2);
}

BoxMotion BoxMotionAt(const Segment& seg, double t_local) {
  BoxMotion m;
  m.pivot_world = seg.pivot_world;
  const double T = seg.t_end - seg.t_start;
  if (seg.angle_rad == 0.0 || T <= 0.0) {
    m.pose = (T <= 0.0 || t_local >= T) ? seg.end_pose : seg.start_pose;
    return m;
  }
  double ds = 0.0, dds = 0.0;
  const double s = MinJerk(t_local / T, &ds, &dds);
  const Eigen::Matrix3d q =
      Eigen::AngleAxisd(s * seg.angle_rad, seg.axis_world).toRotationMatrix();
  m.pose.rotation = q * seg.start_pose.rotation;
  m.pose.translation = seg.pivot_world + q * (seg.start_pose.translation - seg.pivot_world);
  if (t_local > 0.0 && t_local < T) {
    m.angular_velocity = seg.axis_world * (seg.angle_rad * ds / T);
    m.angular_acceleration = seg.axis_world * (seg.angle_rad * dds / (T * T));
  }
  return m;
}

BoxPose3 BoxPoseAt(const Segment& seg, double t_local) { return BoxMotionAt(seg, t_local).pose; }

BoxTrajectory::BoxTrajectory(std::vector<Segment> segments) : segments_(std::move(segments)) {}

int BoxTrajectory::SegmentIndexAt(double t) const {
  if (segments_.empty()) return -1;
  // Binary search on t_end: the first segment ending after t.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double v, const Segment& s) { return v < s.t_end; });
  if (it == segments_.end()) return static_cast<int>(segments_.size()) - 1;
  return static_cast<int>(it - segments_.begin());
}

BoxMotion BoxTrajectory::MotionAt(double t) const {
  const int i = SegmentIndexAt(t);
  if (i < 0) return BoxMotion();
  const Segment& s = segments_[static_cast<size_t>(i)];
  return BoxMotionAt(s, t - s.t_start);
}

BoxPose3 BoxTrajectory::PoseAt(double t) const { return MotionAt(t).pose; }

bool SequenceOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!std::isfinite(default_step_duration_s) || default_step_duration_s < 0.0)
    return fail("default_step_duration_s must be finite and >= 0");
  if (!std::isfinite(max_incline_rad) || max_incline_rad <= 0.0 || max_incline_rad >= M_PI / 2)
    return fail("max_incline_rad must be in (0, pi/2)");
  if (!std::isfinite(flat_tolerance_rad) || flat_tolerance_rad <= 0.0 ||
      flat_tolerance_rad > 1e-2)
    return fail("flat_tolerance_rad must be in (0, 0.01]");
  if (!std::isfinite(axis_tolerance) || axis_tolerance <= 0.0 || axis_tolerance > 1e-2)
    return fail("axis_tolerance must be in (0, 0.01]");
  return true;
}

SequencePrediction PredictSequence(const BoxGeometry& box, const FloorPose& initial,
                                   const std::vector<PivotStep>& steps,
                                   const SequenceOptions& options) {
  SequencePrediction out;
  out.initial = initial;
  std::string why;
  if (!options.IsValid(&why)) {
    out.error = "invalid SequenceOptions: " + why;
    return out;
  }
  if (!std::isfinite(initial.x) || !std::isfinite(initial.y) || !std::isfinite(initial.yaw)) {
    out.error = "initial box pose must be finite";
    return out;
  }

  std::vector<Segment> segs;
  segs.reserve(steps.size());
  PivotState state;
  state.rest = initial;
  state.rest.yaw = WrapAngle(initial.yaw);
  double t = 0.0;

  auto fail = [&](int i, const std::string& msg) {
    out.error = StepLabel(i, steps[static_cast<size_t>(i)]) + ": " + msg;
    out.failed_step = i;
    out.trajectory = BoxTrajectory(std::move(segs));
    return out;
  };

  for (int i = 0; i < static_cast<int>(steps.size()); ++i) {
    const PivotStep& s = steps[static_cast<size_t>(i)];
    Segment seg;
    seg.step = s;
    seg.index = i;
    seg.t_start = t;
    seg.start = state;
    seg.start_pose = PoseOf(box, state);

    if (!std::isfinite(s.angle_rad) || !std::isfinite(s.duration_s) || !AllFinite(s.axis) ||
        !std::isfinite(s.distance_m) || !std::isfinite(s.lateral_m) ||
        !std::isfinite(s.turn_rad))
      return fail(i, "non-finite number");

    PivotState next = state;
    double duration = s.duration_s;
    const BoxPose3 rest3 = BoxPose3::FromFloor(state.rest);

    switch (s.type) {
      case StepType::kStep: {
        if (duration < 0.0) return fail(i, "duration must be >= 0");
        if (duration == 0.0) duration = options.default_step_duration_s;
        if (state.inclined)
          return fail(i, std::string("the robot cannot step while the box is inclined on ") +
                             VertexName(state.vertex) + "; incline it back first");
        seg.pivot_world = seg.start_pose.translation;
        seg.angle_rad = 0.0;
        ++out.robot_steps;
        break;
      }
      case StepType::kIncline: {
        if (!(duration > 0.0)) return fail(i, "duration must be > 0");
        const double n = s.axis.norm();
        if (n <= 0.0) return fail(i, "axis is zero");
        Eigen::Vector3d u = s.axis / n;
        if (s.axis_frame == AxisFrame::kWorld) u = rest3.rotation.transpose() * u;
        if (std::abs(u.z()) > options.axis_tolerance)
          return fail(i, "incline axis must be horizontal (z component 0)");
        u.z() = 0.0;
        u.normalize();
        double alpha = s.angle_rad;
        if (state.inclined) {
          if (s.vertex != state.vertex)
            return fail(i, std::string("box is inclined on ") + VertexName(state.vertex) +
                               ", cannot incline about " + VertexName(s.vertex) +
                               "; incline it back first");
          const double c = u.dot(state.axis_box);
          if (std::abs(u.cross(state.axis_box).z()) > options.axis_tolerance)
            return fail(i, "box is inclined about another axis; incline back about the same "
                           "axis (in the box frame) first");
          // Express the increment about the stored axis direction.
          const double delta = c > 0.0 ? alpha : -alpha;
          const double a0 = state.alpha_rad;
          const double a1 = a0 + delta;
          if (std::abs(a1) <= options.flat_tolerance_rad) {
            next.inclined = false;
            next.alpha_rad = 0.0;
          } else if (a1 * a0 < 0.0) {
            std::ostringstream os;
            os << "inclining back by " << -delta / kDeg << " deg overshoots flat (box inclined "
               << a0 / kDeg << " deg): the box would be pushed into the floor";
            return fail(i, os.str());
          } else {
            if (std::abs(a1) > options.max_incline_rad)
              return fail(i, "incline exceeds max_incline_rad");
            next.alpha_rad = a1;
          }
          seg.axis_world = rest3.rotation * state.axis_box;
          seg.angle_rad = delta;
        } else {
          if (std::abs(alpha) <= options.flat_tolerance_rad)
            return fail(i, "incline angle is zero");
          if (std::abs(alpha) > options.max_incline_rad) {
            std::ostringstream os;
            os << "|angle| " << std::abs(alpha) / kDeg << " deg exceeds max_incline_rad ("
               << options.max_incline_rad / kDeg << " deg)";
            return fail(i, os.str());
          }
          const int sign = LiftingSign(box, s.vertex, u);
          if (sign == 0)
            return fail(i, std::string("axis line through ") + VertexName(s.vertex) +
                               " runs along or into the footprint: the box cannot rest on the "
                               "vertex alone");
          if ((alpha > 0.0 ? 1 : -1) != sign)
            return fail(i, std::string("this angle sign would push the box into the floor; "
                                       "about this axis at ") +
                               VertexName(s.vertex) + " the lifting sign is " +
                               (sign > 0 ? "+" : "-"));
          next.inclined = true;
          next.vertex = s.vertex;
          next.axis_box = u;
          next.alpha_rad = alpha;
          seg.axis_world = rest3.rotation * u;
          seg.angle_rad = alpha;
        }
        seg.pivot_world = rest3 * box.BottomVertex(s.vertex);
        out.max_abs_incline_rad = std::max(out.max_abs_incline_rad, std::abs(next.alpha_rad));
        break;
      }
      case StepType::kRotate: {
        if (!(duration > 0.0)) return fail(i, "duration must be > 0");
        const double n = s.axis.norm();
        if (n <= 0.0) return fail(i, "axis is zero");
        const Eigen::Vector3d u = s.axis / n;
        if (std::hypot(u.x(), u.y()) > options.axis_tolerance)
          return fail(i, "rotate axis must be vertical ([0, 0, 1] or [0, 0, -1])");
        if (!state.inclined)
          return fail(i, std::string("box is resting flat: rotating about the vertical through ") +
                             VertexName(s.vertex) +
                             " would drag its bottom face; incline it on that vertex first");
        if (s.vertex != state.vertex)
          return fail(i, std::string("box is inclined on ") + VertexName(state.vertex) +
                             ", not on " + VertexName(s.vertex));
        const double beta = u.z() > 0.0 ? s.angle_rad : -s.angle_rad;
        const Eigen::Vector3d nu = rest3 * box.BottomVertex(s.vertex);
        // The resting pose turns about the vertical through nu; the tilt (axis in the resting
        // frame, angle) is unchanged, which is the paper's a' = Rz(beta) a.
        const Eigen::Vector2d c(state.rest.x - nu.x(), state.rest.y - nu.y());
        const Eigen::Vector2d c2 = Eigen::Rotation2Dd(beta) * c;
        next.rest.x = nu.x() + c2.x();
        next.rest.y = nu.y() + c2.y();
        next.rest.yaw = WrapAngle(state.rest.yaw + beta);
        seg.pivot_world = nu;
        seg.axis_world = Eigen::Vector3d::UnitZ();
        seg.angle_rad = beta;
        ++out.pivots;
        break;
      }
    }
    t += duration;
    seg.t_end = t;
    seg.end = next;
    seg.end_pose = PoseOf(box, next);
    segs.push_back(seg);
    state = next;
  }
  if (state.inclined) {
    out.error = std::string("sequence ends with the box inclined on ") +
                VertexName(state.vertex) + "; add an incline back";
    out.failed_step = static_cast<int>(steps.size()) - 1;
    out.trajectory = BoxTrajectory(std::move(segs));
    return out;
  }
  out.ok = true;
  out.final_pose = state.rest;
  out.trajectory = BoxTrajectory(std::move(segs));
  return out;
}

}  // namespace pivot::pivot_geometry
