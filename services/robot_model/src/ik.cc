#include "pivot/robot_model/ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace pivot::robot_model {

namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

struct TargetError {
  double position = 0.0;
  double orientation = 0.0;
};

// Errors of every target at ws->data (ForwardKinematics already run). When `accumulate`, also adds
// the target's weighted normal equations to ws->H and ws->g.
TargetError Linearise(const Model& model, const std::vector<IkTarget>& targets, bool accumulate,
                      IkWorkspace* ws) {
  TargetError worst;
  for (const IkTarget& t : targets) {
    const Eigen::Isometry3d& x = FramePose(model, ws->data, t.frame);
    const Eigen::Vector3d ep = t.position - x.translation();
    worst.position = std::max(worst.position, ep.norm());
    Eigen::Vector3d eo = Eigen::Vector3d::Zero();
    if (t.orientation == IkTarget::Orientation::kFull) {
      eo = RotationError(t.rotation, x.linear());
      worst.orientation = std::max(worst.orientation, eo.norm());
    } else if (t.orientation == IkTarget::Orientation::kAxis) {
      eo = t.world_axis - x.linear() * t.local_axis;
      worst.orientation = std::max(worst.orientation, eo.norm());
    }
    if (!accumulate) continue;
    FrameJacobian(model, ws->data, t.frame, &ws->J);
    const auto Jl = ws->J.topRows<3>();
    ws->H.noalias() += t.position_weight * Jl.transpose() * Jl;
    ws->g.noalias() += t.position_weight * Jl.transpose() * ep;
    if (t.orientation == IkTarget::Orientation::kFull) {
      const auto Ja = ws->J.bottomRows<3>();
      ws->H.noalias() += t.orientation_weight * Ja.transpose() * Ja;
      ws->g.noalias() += t.orientation_weight * Ja.transpose() * eo;
    } else if (t.orientation == IkTarget::Orientation::kAxis) {
      // d(R a)/dt = omega x (R a) = -[R a]x omega.
      ws->J.topRows<3>() = -Skew(x.linear() * t.local_axis) * ws->J.bottomRows<3>();
      const auto Ja = ws->J.topRows<3>();
      ws->H.noalias() += t.orientation_weight * Ja.transpose() * Ja;
      ws->g.noalias() += t.orientation_weight * Ja.transpose() * eo;
    }
  }
  return worst;
}

bool ColumnFree(const IkOptions& o, int col) {
  if (col < 6) return !o.fixed_base;
  return !o.locked[col - 6];
}

}  // namespace

IkTarget IkTarget::Position(int frame, const Eigen::Vector3d& p) {
  IkTarget t;
  t.frame = frame;
  t.position = p;
  return t;
}

IkTarget IkTarget::Pose(int frame, const Eigen::Isometry3d& pose) {
  IkTarget t;
  t.frame = frame;
  t.position = pose.translation();
  t.orientation = Orientation::kFull;
  t.rotation = pose.linear();
  return t;
}

IkTarget IkTarget::PositionAxis(int frame, const Eigen::Vector3d& p, const Eigen::Vector3d& local,
                                const Eigen::Vector3d& world) {
  IkTarget t;
  t.frame = frame;
  t.position = p;
  t.orientation = Orientation::kAxis;
  t.local_axis = local.normalized();
  t.world_axis = world.normalized();
  return t;
}

bool IkOptions::IsValid(std::string* why) const {
  std::ostringstream err;
  if (max_iterations <= 0) err << "max_iterations must be > 0; ";
  if (!(damping >= 0.0)) err << "damping must be >= 0; ";
  if (!(position_tolerance > 0.0)) err << "position_tolerance must be > 0; ";
  if (!(orientation_tolerance > 0.0)) err << "orientation_tolerance must be > 0; ";
  if (!(max_step > 0.0)) err << "max_step must be > 0; ";
  if (why != nullptr) *why = err.str();
  return err.str().empty();
}

IkWorkspace::IkWorkspace(const Model& model)
    : data(model),
      J(Matrix6x36::Zero()),
      H(Eigen::Matrix<double, kNv, kNv>::Zero()),
      H_work(Eigen::Matrix<double, kNv, kNv>::Zero()),
      q_best(ConfigVector::Zero()),
      g(VelocityVector::Zero()),
      dv(VelocityVector::Zero()),
      llt(kNv) {}

double IkIteration(const Model& model, const std::vector<IkTarget>& targets,
                   const IkOptions& options, ConfigVector* q_io, IkWorkspace* ws) {
  ConfigVector& q = *q_io;
  ForwardKinematics(model, q, &ws->data);
  ws->H.setZero();
  ws->g.setZero();
  const TargetError err = Linearise(model, targets, true, ws);
  ws->H.diagonal().array() += options.damping * options.damping;

  // Pinned: locked, base when fixed, or a joint sitting on a limit that the step pushes through.
  // Re-solve after pinning; each pass pins at least one more joint or stops.
  bool pinned[kNv];
  for (int c = 0; c < kNv; ++c) pinned[c] = !ColumnFree(options, c);
  const JointVector& lo = model.lower_limits();
  const JointVector& hi = model.upper_limits();
  for (int pass = 0; pass <= kNumJoints; ++pass) {
    ws->H_work = ws->H;
    for (int c = 0; c < kNv; ++c) {
      if (!pinned[c]) continue;
      ws->H_work.row(c).setZero();
      ws->H_work.col(c).setZero();
      ws->H_work(c, c) = 1.0;
    }
    ws->llt.compute(ws->H_work);
    ws->dv = ws->llt.solve(ws->g);
    for (int c = 0; c < kNv; ++c) {
      if (pinned[c]) ws->dv[c] = 0.0;
    }
    if (!options.clamp_to_limits) break;
    bool changed = false;
    for (int j = 0; j < kNumJoints; ++j) {
      const int c = 6 + j;
      if (pinned[c]) continue;
      const double qj = q[7 + j];
      const double tol = 1e-9;
      if ((qj >= hi[j] - tol && ws->dv[c] > 0.0) || (qj <= lo[j] + tol && ws->dv[c] < 0.0)) {
        pinned[c] = true;
        changed = true;
      }
    }
    if (!changed) break;
  }

  const double largest = ws->dv.cwiseAbs().maxCoeff();
  if (largest > options.max_step) ws->dv *= options.max_step / largest;
  Integrate(q, ws->dv, 1.0, &q);
  if (options.clamp_to_limits) {
    for (int j = 0; j < kNumJoints; ++j) {
      if (!options.locked[j]) q[7 + j] = std::min(hi[j], std::max(lo[j], q[7 + j]));
    }
  }
  return std::max(err.position, err.orientation);
}

IkSummary SolveIk(const Model& model, const std::vector<IkTarget>& targets,
                  const IkOptions& options, ConfigVector* q_inout, IkWorkspace* ws) {
  IkSummary summary;
  if (!options.IsValid(nullptr)) {
    summary.message = "invalid IkOptions (see IkOptions::IsValid)";
    return summary;
  }
  for (const IkTarget& t : targets) {
    if (t.frame < 0 || t.frame >= model.num_frames()) {
      summary.message = "IkTarget.frame out of range";
      return summary;
    }
    if (!(t.position_weight >= 0.0) || !(t.orientation_weight >= 0.0)) {
      summary.message = "IkTarget weights must be >= 0";
      return summary;
    }
    if (t.orientation == IkTarget::Orientation::kAxis &&
        (std::abs(t.local_axis.norm() - 1.0) > 1e-6 || std::abs(t.world_axis.norm() - 1.0) > 1e-6)) {
      summary.message = "IkTarget axes must be unit vectors";
      return summary;
    }
  }
  ConfigVector& q = *q_inout;
  double best = std::numeric_limits<double>::infinity();
  TargetError best_err;
  ws->q_best = q;
  for (int it = 0; it <= options.max_iterations; ++it) {
    ForwardKinematics(model, q, &ws->data);
    const TargetError e = Linearise(model, targets, false, ws);
    const double score = std::max(e.position / options.position_tolerance,
                                  e.orientation / options.orientation_tolerance);
    if (score < best) {
      best = score;
      best_err = e;
      ws->q_best = q;
    }
    summary.iterations = it;
    if (score <= 1.0) {
      summary.converged = true;
      break;
    }
    if (it == options.max_iterations) break;
    IkIteration(model, targets, options, &q, ws);
  }
  q = ws->q_best;
  summary.max_position_error = best_err.position;
  summary.max_orientation_error = best_err.orientation;
  if (!summary.converged) summary.message = "max_iterations reached before the tolerances";
  return summary;
}

}  // namespace pivot::robot_model
