#include "pivot/pivot_geometry/pivot_planner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Dense>

namespace pivot::pivot_geometry {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Planar resting pose as used inside the solver.
struct P2 {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double yaw = 0.0;
};

Eigen::Vector2d Rot(double a, const Eigen::Vector2d& v) {
  const double c = std::cos(a), s = std::sin(a);
  return Eigen::Vector2d(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

// World position of a body point (box floor frame) of a resting box.
Eigen::Vector2d BodyPoint(const P2& p, const Eigen::Vector2d& b) { return p.c + Rot(p.yaw, b); }

// One primitive: rotation of the resting box by beta about the vertical through vertex `v`
// (body point). Same arithmetic as PredictSequence's rotate step.
P2 Pivot(const P2& p, const Eigen::Vector2d& v, double beta, Eigen::Vector2d* nu_out) {
  const Eigen::Vector2d nu = BodyPoint(p, v);
  if (nu_out != nullptr) *nu_out = nu;
  P2 q;
  q.c = nu + Rot(beta, p.c - nu);
  q.yaw = p.yaw + beta;
  return q;
}

Vertex Other(Vertex v) {
  return v == Vertex::kNearRight ? Vertex::kNearLeft : Vertex::kNearRight;
}

// Vertex of primitive i when the gait starts on `first` and alternates.
Vertex VertexOf(Vertex first, int i) { return (i % 2 == 0) ? first : Other(first); }

class Solver {
 public:
  Solver(const BoxGeometry& box, const P2& start, const P2& target, const PlannerOptions& o)
      : start_(start), target_(target), o_(o) {
    for (Vertex v : {Vertex::kNearRight, Vertex::kNearLeft, Vertex::kFarRight, Vertex::kFarLeft}) {
      const Eigen::Vector3d b = box.BottomVertex(v);
      vertices_[static_cast<size_t>(v)] = Eigen::Vector2d(b.x(), b.y());
    }
    w_ = Eigen::Vector3d(1.0 / o.position_tolerance_m, 1.0 / o.position_tolerance_m,
                         1.0 / o.yaw_tolerance_rad);
  }

  const Eigen::Vector2d& V(Vertex v) const { return vertices_[static_cast<size_t>(v)]; }

  // Weighted residual of the end pose; J (3 x N) if requested.
  Eigen::Vector3d Residual(const std::vector<Vertex>& verts, const std::vector<double>& beta,
                           Eigen::MatrixXd* jac) const {
    const int n = static_cast<int>(beta.size());
    P2 p = start_;
    nus_.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i)
      p = Pivot(p, V(verts[static_cast<size_t>(i)]), beta[static_cast<size_t>(i)],
                &nus_[static_cast<size_t>(i)]);
    const Eigen::Vector3d e(p.c.x() - target_.c.x(), p.c.y() - target_.c.y(),
                            WrapAngle(p.yaw - target_.yaw));
    if (jac != nullptr) {
      // Perturbing beta_i rotates everything after primitive i rigidly about nu_i.
      jac->resize(3, n);
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d d = p.c - nus_[static_cast<size_t>(i)];
        (*jac)(0, i) = -d.y() * w_.x();
        (*jac)(1, i) = d.x() * w_.y();
        (*jac)(2, i) = w_.z();
      }
    }
    return w_.cwiseProduct(e);
  }

  // Bounded Levenberg-Marquardt on the underdetermined system (3 equations, N unknowns): the
  // minimum-norm step keeps the betas near the gait-shaped initial guess. Returns the final
  // weighted residual norm; `iterations` accumulates.
  double Solve(const std::vector<Vertex>& verts, std::vector<double>* beta,
               int* iterations) const {
    const int n = static_cast<int>(beta->size());
    const double bmax = o_.max_rotate_rad;
    for (double& b : *beta) b = std::clamp(b, -bmax, bmax);
    Eigen::MatrixXd J;
    Eigen::Vector3d r = Residual(verts, *beta, &J);
    double cost = r.squaredNorm();
    double lambda = 1e-3;
    std::vector<double> trial(static_cast<size_t>(n));
    std::vector<char> free(static_cast<size_t>(n));
    for (int it = 0; it < o_.max_iterations && cost > kGoal * kGoal; ++it) {
      ++*iterations;
      bool improved = false;
      for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
        std::fill(free.begin(), free.end(), 1);
        Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
        // Active set: drop variables that sit on a bound and the step pushes further out.
        for (int pass = 0; pass < 4; ++pass) {
          Eigen::MatrixXd Jf = J;
          for (int i = 0; i < n; ++i)
            if (!free[static_cast<size_t>(i)]) Jf.col(i).setZero();
          const Eigen::Matrix3d A =
              Jf * Jf.transpose() + lambda * (1.0 + Jf.squaredNorm() / 3.0) *
                                        Eigen::Matrix3d::Identity();
          delta = -Jf.transpose() * A.ldlt().solve(r);
          bool changed = false;
          for (int i = 0; i < n; ++i) {
            const double b = (*beta)[static_cast<size_t>(i)];
            if (free[static_cast<size_t>(i)] &&
                ((b >= bmax - 1e-12 && delta(i) > 0.0) || (b <= -bmax + 1e-12 && delta(i) < 0.0))) {
              free[static_cast<size_t>(i)] = 0;
              changed = true;
            }
          }
          if (!changed) break;
        }
        for (int i = 0; i < n; ++i)
          trial[static_cast<size_t>(i)] =
              std::clamp((*beta)[static_cast<size_t>(i)] + delta(i), -bmax, bmax);
        const Eigen::Vector3d rt = Residual(verts, trial, nullptr);
        if (rt.squaredNorm() < cost) {
          *beta = trial;
          r = Residual(verts, *beta, &J);
          cost = r.squaredNorm();
          lambda = std::max(lambda / 4.0, 1e-12);
          improved = true;
        } else {
          lambda *= 8.0;
        }
      }
      if (!improved) break;
    }
    return std::sqrt(cost);
  }

  // Aim far inside the tolerance so the prediction error is numerical, not a design margin.
  static constexpr double kGoal = 1e-6;

 private:
  P2 start_, target_;
  PlannerOptions o_;
  std::array<Eigen::Vector2d, 4> vertices_;  // bottom vertices (box frame xy), Vertex order
  Eigen::Vector3d w_;
  mutable std::vector<Eigen::Vector2d> nus_;
};

// Turn in place: n primitives of equal beta (each pair of opposite vertices turns about the
// near edge, leaving a small drift the solver removes).
void AppendTurn(double turn, int n, std::vector<double>* beta) {
  for (int i = 0; i < n; ++i) beta->push_back(turn / n);
}

// Straight walk of m: symmetric waddle (half, k full alternating, half). The first vertex
// decides the signs: CW (negative) about near_right and CCW about near_left move forward.
// Each full primitive advances m by dy sin(b/2), the two halves together by the same.
void AppendWalk(double length, double dy, double bmax, Vertex first, int extra,
                std::vector<double>* beta) {
  const double per = dy * std::sin(0.5 * bmax);
  const int k1 = std::max(1, static_cast<int>(std::ceil(length / per)) + extra);  // k + 1
  const double b = 2.0 * std::asin(std::min(1.0, length / (k1 * dy)));
  double sign = first == Vertex::kNearRight ? -1.0 : 1.0;
  beta->push_back(sign * 0.5 * b);
  for (int i = 0; i < k1 - 1; ++i) {
    sign = -sign;
    beta->push_back(sign * b);
  }
  sign = -sign;
  beta->push_back(sign * 0.5 * b);
}

int TurnCount(double turn, double bmax) {
  return static_cast<int>(std::ceil(std::abs(turn) / bmax - 1e-9));
}

// Removes one negligible primitive. Inside the list, if its neighbours are on the same vertex
// they merge into one rotation about that vertex (exact when the removed beta is 0) as long as
// the sum stays within the bound; otherwise the primitive just goes and the solver re-balances
// the others. Returns false when there is nothing to remove.
bool PruneOnce(double min_beta, double max_beta, std::vector<Vertex>* verts,
               std::vector<double>* beta) {
  std::vector<double>& b = *beta;
  std::vector<Vertex>& v = *verts;
  const int n = static_cast<int>(b.size());
  int k = -1;
  for (int i = 0; i < n; ++i) {
    if (std::abs(b[static_cast<size_t>(i)]) < min_beta &&
        (k < 0 || std::abs(b[static_cast<size_t>(i)]) < std::abs(b[static_cast<size_t>(k)])))
      k = i;
  }
  if (k < 0) return false;
  const size_t u = static_cast<size_t>(k);
  if (k > 0 && k + 1 < n && v[u - 1] == v[u + 1] && std::abs(b[u - 1] + b[u + 1]) <= max_beta) {
    b[u - 1] += b[u + 1];
    b.erase(b.begin() + k, b.begin() + k + 2);
    v.erase(v.begin() + k, v.begin() + k + 2);
  } else {
    b.erase(b.begin() + k);
    v.erase(v.begin() + k);
  }
  return true;
}

// Strictly alternating vertex list starting on `first`.
std::vector<Vertex> Alternating(Vertex first, size_t n) {
  std::vector<Vertex> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = VertexOf(first, static_cast<int>(i));
  return v;
}

double RotateDuration(double beta, const PlannerOptions& o) {
  return std::max(o.min_rotate_duration_s, std::abs(beta) / o.rotate_rate_rad_s);
}

// The items of a plan: incline - rotate - incline back per primitive, robot steps after a
// primitive whenever the box centre has moved more than D since the robot's last step or the
// box yaw is more than the yaw trigger off the robot's heading; the steps put the robot back at
// its offset behind the box centre. `no_steps`: primitives only (the controller's follow
// step moves the robot).
std::vector<PivotStep> EmitItems(const BoxGeometry& box, const P2& s0,
                                 const std::vector<Vertex>& verts,
                                 const std::vector<double>& betas, const PlannerOptions& o,
                                 bool no_steps = false) {
  std::vector<PivotStep> steps;
  steps.reserve(betas.size() * 4);
  const Eigen::Vector2d robot_body(o.robot_offset_x_m, o.robot_offset_y_m);
  P2 p = s0;
  Eigen::Vector2d c_at_last_step = s0.c;
  // Robot stance: mid-feet point and heading. The heading follows the box only when the box
  // has turned away from it by more than half the yaw trigger, so the +-beta/2 sway of a
  // straight waddle gives straight steps instead of a zig-zag of turning steps.
  Eigen::Vector2d robot_pos = BodyPoint(s0, robot_body);
  double robot_yaw = s0.yaw;
  auto emit_steps = [&](const P2& box_now) {
    const double yaw1 = std::abs(box_now.yaw - robot_yaw) > 0.5 * o.step_trigger_yaw_rad
                            ? box_now.yaw : robot_yaw;
    P2 stance;
    stance.c = box_now.c;
    stance.yaw = yaw1;
    const Eigen::Vector2d r1 = BodyPoint(stance, robot_body);
    AppendRobotSteps({robot_pos.x(), robot_pos.y(), robot_yaw}, {r1.x(), r1.y(), yaw1}, o, &steps);
    robot_pos = r1;
    robot_yaw = yaw1;
  };
  for (size_t i = 0; i < betas.size(); ++i) {
    const Vertex v = verts[i];
    const double beta = betas[i];
    const bool far = v == Vertex::kFarRight || v == Vertex::kFarLeft;
    const Eigen::Vector3d axis = PaperInclineAxis(v);
    const double alpha =
        LiftingSign(box, v, axis) * (far ? o.far_incline_angle_rad : o.incline_angle_rad);
    steps.push_back(PivotStep::Incline(v, axis, alpha, o.incline_duration_s));
    steps.push_back(PivotStep::Rotate(v, beta, RotateDuration(beta, o)));
    steps.push_back(PivotStep::Incline(v, axis, -alpha, o.incline_duration_s));
    const Eigen::Vector3d vb = box.BottomVertex(v);
    p = Pivot(p, Eigen::Vector2d(vb.x(), vb.y()), beta, nullptr);
    const double moved = (p.c - c_at_last_step).norm();
    const double turned = std::abs(p.yaw - robot_yaw);
    if ((moved > o.step_trigger_distance_m || turned > o.step_trigger_yaw_rad) &&
        !no_steps) {
      emit_steps(p);
      c_at_last_step = p.c;
    }
  }
  return steps;
}

double TotalDuration(const std::vector<PivotStep>& steps) {
  double t = 0.0;
  for (const PivotStep& s : steps) t += s.duration_s;
  return t;
}

}  // namespace

const char* PlanStatusName(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kInvalidInput: return "invalid_input";
    case PlanStatus::kInvalidOptions: return "invalid_options";
    case PlanStatus::kBehind: return "behind";
    case PlanStatus::kTooFar: return "too_far";
    case PlanStatus::kNoSolution: return "no_solution";
  }
  return "unknown";
}

bool PlannerOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v > lo && v <= hi; };
  if (!in(incline_angle_rad, 0.0, 15.0 * kDeg))
    return fail("incline_angle_rad must be in (0, 15 deg]");
  if (!in(far_incline_angle_rad, 0.0, 15.0 * kDeg))
    return fail("far_incline_angle_rad must be in (0, 15 deg]");
  if (!in(max_rotate_rad, 0.0, 30.0 * kDeg)) return fail("max_rotate_rad must be in (0, 30 deg]");
  if (!std::isfinite(min_rotate_rad) || min_rotate_rad < 0.0 || min_rotate_rad >= max_rotate_rad)
    return fail("min_rotate_rad must be in [0, max_rotate_rad)");
  if (!in(incline_duration_s, 0.0, 60.0)) return fail("incline_duration_s must be in (0, 60]");
  if (!in(rotate_rate_rad_s, 0.0, 10.0)) return fail("rotate_rate_rad_s must be in (0, 10]");
  if (!in(min_rotate_duration_s, 0.0, 60.0))
    return fail("min_rotate_duration_s must be in (0, 60]");
  if (!in(step_trigger_distance_m, 0.0, 1.0))
    return fail("step_trigger_distance_m must be in (0, 1]");
  if (!in(step_trigger_yaw_rad, 0.0, M_PI)) return fail("step_trigger_yaw_rad must be in (0, pi]");
  if (!in(max_step_length_m, 0.0, 1.0)) return fail("max_step_length_m must be in (0, 1]");
  if (!in(max_step_turn_rad, 0.0, M_PI / 2)) return fail("max_step_turn_rad must be in (0, pi/2]");
  if (!in(step_duration_s, 0.0, 60.0)) return fail("step_duration_s must be in (0, 60]");
  if (!std::isfinite(robot_offset_x_m) || !std::isfinite(robot_offset_y_m))
    return fail("robot_offset must be finite");
  if (!in(position_tolerance_m, 0.0, 10.0)) return fail("position_tolerance_m must be in (0, 10]");
  if (!in(yaw_tolerance_rad, 0.0, M_PI)) return fail("yaw_tolerance_rad must be in (0, pi]");
  if (!in(max_goal_distance_m, 0.0, 1000.0))
    return fail("max_goal_distance_m must be in (0, 1000]");
  if (!in(max_goal_bearing_rad, 0.0, M_PI)) return fail("max_goal_bearing_rad must be in (0, pi]");
  if (max_primitives < 1 || max_primitives > 100000)
    return fail("max_primitives must be in [1, 100000]");
  if (max_iterations < 1 || max_iterations > 100000)
    return fail("max_iterations must be in [1, 100000]");
  return true;
}

int AppendRobotSteps(const FloorPose& from, const FloorPose& to, const PlannerOptions& o,
                     std::vector<PivotStep>* out) {
  const Eigen::Vector2d r0(from.x, from.y), r1(to.x, to.y);
  const double dyaw = to.yaw - from.yaw;
  const Eigen::Vector2d d_local = Rot(-from.yaw, r1 - r0);
  const int n = std::max(
      {1, static_cast<int>(std::ceil(std::abs(d_local.x()) / o.max_step_length_m)),
       static_cast<int>(std::ceil(std::abs(d_local.y()) / o.max_step_length_m)),
       static_cast<int>(std::ceil(std::abs(dyaw) / o.max_step_turn_rad))});
  Eigen::Vector2d prev_pos = r0;
  double prev_yaw = from.yaw;
  for (int j = 1; j <= n; ++j) {
    const double f = static_cast<double>(j) / n;
    const Eigen::Vector2d pos = r0 + f * (r1 - r0);
    const double yaw = from.yaw + f * dyaw;
    const Eigen::Vector2d d = Rot(-prev_yaw, pos - prev_pos);
    out->push_back(PivotStep::RobotStep(d.x(), o.step_duration_s, d.y(), yaw - prev_yaw));
    prev_pos = pos;
    prev_yaw = yaw;
  }
  return n;
}

Plan PlanPivotSequence(const BoxGeometry& box, const FloorPose& initial, const FloorPose& target,
                       const PlannerOptions& o) {
  Plan plan;
  plan.initial = initial;
  plan.target = target;
  auto reject = [&plan](PlanStatus s, const std::string& why) {
    plan.ok = false;
    plan.status = s;
    plan.reason = why;
    return plan;
  };
  std::string why;
  if (!o.IsValid(&why))
    return reject(PlanStatus::kInvalidOptions, "invalid planner options: " + why);
  if (!std::isfinite(initial.x) || !std::isfinite(initial.y) || !std::isfinite(initial.yaw))
    return reject(PlanStatus::kInvalidInput, "initial box pose has a non-finite number");
  if (!std::isfinite(target.x) || !std::isfinite(target.y) || !std::isfinite(target.yaw))
    return reject(PlanStatus::kInvalidInput, "target pose has a non-finite number");

  P2 s0, st;
  s0.c = Eigen::Vector2d(initial.x, initial.y);
  s0.yaw = WrapAngle(initial.yaw);
  st.c = Eigen::Vector2d(target.x, target.y);
  st.yaw = s0.yaw + WrapAngle(target.yaw - s0.yaw);

  const double dist = (st.c - s0.c).norm();
  if (dist > o.max_goal_distance_m) {
    std::ostringstream os;
    os << "target is " << dist << " m away, more than max_goal_distance_m ("
       << o.max_goal_distance_m << " m)";
    return reject(PlanStatus::kTooFar, os.str());
  }
  const double yaw_change = st.yaw - s0.yaw;
  if (dist <= 0.5 * o.position_tolerance_m && std::abs(yaw_change) <= 0.5 * o.yaw_tolerance_rad) {
    plan.ok = true;
    plan.status = PlanStatus::kOk;
    plan.predicted_final = initial;
    plan.summary.position_error_m = dist;
    plan.summary.yaw_error_rad = std::abs(yaw_change);
    return plan;
  }

  // Near-edge midpoint m: the "axle" of the near-vertex gait.
  const Eigen::Vector2d m_body(-0.5 * box.dx(), 0.0);
  const Eigen::Vector2d m0 = BodyPoint(s0, m_body), mt = BodyPoint(st, m_body);
  const Eigen::Vector2d dm = mt - m0;
  const Eigen::Vector2d dm_box = Rot(-s0.yaw, dm);
  const double walk = dm.norm();
  // A turn about the trailing near vertex takes the near edge's midpoint back by up to
  // dy/2 sin|turn| (the vertex stays, the other one swings back): a target that far behind is a
  // turn, not a backward walk.
  const double turn_back = 0.5 * box.dy() * std::sin(std::min(std::abs(WrapAngle(yaw_change)), o.max_rotate_rad));
  if (dm_box.x() < -o.position_tolerance_m - turn_back) {
    std::ostringstream os;
    os << "target puts the box's near face " << -dm_box.x()
       << " m behind where it is now; pivoting on the near vertices walks the box forward "
          "only (have the robot walk around or turn the box first)";
    return reject(PlanStatus::kBehind, os.str());
  }
  const double bearing = std::atan2(dm_box.y(), dm_box.x());
  if (walk > o.position_tolerance_m + turn_back && std::abs(bearing) > o.max_goal_bearing_rad) {
    std::ostringstream os;
    os << "target lies " << std::abs(bearing) / kDeg << " deg off the box's forward direction, "
       << "more than max_goal_bearing_rad (" << o.max_goal_bearing_rad / kDeg << " deg)";
    return reject(PlanStatus::kBehind, os.str());
  }

  // Candidate generation and solve.
  const Solver solver(box, s0, st, o);
  struct Best {
    bool found = false;
    double time = std::numeric_limits<double>::infinity();
    std::vector<Vertex> verts;
    std::vector<double> beta;
    bool no_steps = false;
  } best;
  // Accept a solution whose weighted end-pose error (1 = at the tolerance) is below this: a
  // tenth of the tolerance, or, for a tolerance wider than 2 cm, all but 18 mm of it (the
  // closed loop's execution error is a few millimetres; a goal that asks for less precision
  // lets the planner use plans that are exact only within it, e.g. a turn in place below).
  const double kAccept = std::max(0.1, 1.0 - 0.018 / o.position_tolerance_m);
  auto consider_on = [&](std::vector<Vertex> verts, std::vector<double> beta, bool no_steps,
                         double accept) {
    if (accept < 0.0) accept = kAccept;
    if (beta.empty() || static_cast<int>(beta.size()) > o.max_primitives) return;
    ++plan.summary.candidates_tried;
    const double res = solver.Solve(verts, &beta, &plan.summary.solver_iterations);
    if (res > accept) return;
    // Drop negligible primitives (each costs seconds of robot motion) and re-solve.
    for (int round = 0; round < 16 && o.min_rotate_rad > 0.0; ++round) {
      std::vector<Vertex> kv = verts;
      std::vector<double> kb = beta;
      if (!PruneOnce(o.min_rotate_rad, o.max_rotate_rad, &kv, &kb) || kb.empty()) break;
      if (solver.Solve(kv, &kb, &plan.summary.solver_iterations) > accept) break;
      verts = std::move(kv);
      beta = std::move(kb);
    }
    // Execution time including the robot steps the solution needs.
    const double t = TotalDuration(EmitItems(box, s0, verts, beta, o, no_steps));
    if (!best.found || t < best.time - 1e-9) {
      best.found = true;
      best.time = t;
      best.verts = std::move(verts);
      best.beta = std::move(beta);
      best.no_steps = no_steps;
    }
  };
  auto consider = [&](Vertex first, std::vector<double> beta, bool no_steps = false,
                      double accept = -1.0) {
    std::vector<Vertex> verts = Alternating(first, beta.size());
    consider_on(std::move(verts), std::move(beta), no_steps, accept);
  };

  // Turn in place with two primitives. To first order a primitive of beta about a near vertex
  // moves the box centre by beta * (-+dy/2, dx/2) in the box frame, so any such turn drifts the
  // box sideways by dx/2 times the turn, however it is split (30 deg of a 0.2 m deep box:
  // 5 cm; second order brings it to 4 cm); only a goal whose tolerance is that wide accepts it.
  // The first primitive is the one that moves the box away from the robot (CCW about
  // near_left, CW about near_right): the other order swings the other near corner back towards
  // the robot's leg (in Bullet the robot fell at 16 s when a +30 deg turn began about
  // near_right, and it turned when the turn began about near_left). The plan has no step items:
  // the controller's follow step (ControllerOptions::auto_step) moves the robot after the turn.
  // With the planner's two wide turning steps (9 cm sideways, 15 deg each) the box turned 2 deg
  // back in the hands; with a step between the primitives, 4 deg. This candidate goes first, so
  // that the same primitives with steps do not replace it on a tie.
  if (std::abs(yaw_change) >= 10.0 * kDeg &&
      std::abs(yaw_change) <= 2.0 * o.max_rotate_rad + o.yaw_tolerance_rad) {
    consider(yaw_change > 0.0 ? Vertex::kNearLeft : Vertex::kNearRight,
             {0.5 * yaw_change, 0.5 * yaw_change}, true);
  }
  // Turn in place within the default 2 cm (far_vertex_turns): a turn about the far vertex
  // diagonal to a near one drifts the box by the opposite amount, so near - far - near with a
  // quarter, a half and a quarter of the turn stays in place (30 deg of the paper's box: 0.9 mm
  // before the solve) and the solve makes it exact. The near vertex is the one whose turn moves
  // the box away from the robot, as above; the far incline is only far_incline_angle_rad (it
  // tilts the box away from the robot, which takes the grasp points out of the arms' reach at
  // 5 deg). No step items either: the controller's follow step turns the robot after it.
  // Only for goals in place (the box centre within the tolerance of where it is): the closed
  // loop's replans of a walk keep to the near-vertex gait until the box is there. Any turn beyond
  // the yaw tolerance, not only from 10 deg as the two-primitive turn above: goal-lateral on noise
  // seed 3 ended a walk 1.6 cm from the target and 8 deg off its yaw, the near vertices walked it
  // 3.4 cm on past the target, and the next replan was refused as behind the box (ABORTED).
  if (o.far_vertex_turns && (st.c - s0.c).norm() <= o.position_tolerance_m &&
      std::abs(yaw_change) > o.yaw_tolerance_rad &&
      std::abs(yaw_change) <= 2.0 * o.max_rotate_rad + o.yaw_tolerance_rad) {
    const bool ccw = yaw_change > 0.0;
    const Vertex near = ccw ? Vertex::kNearLeft : Vertex::kNearRight;
    const Vertex far = ccw ? Vertex::kFarRight : Vertex::kFarLeft;
    consider_on({near, far, near}, {0.25 * yaw_change, 0.5 * yaw_change, 0.25 * yaw_change}, true,
                -1.0);
  }
  // Finishing turn: one primitive about either near vertex, when what is left is about what a
  // turn about it gives (the closed loop's last cycle: a few degrees to turn back, the box a
  // centimetre or two off). The general guesses below start at three primitives, whose first
  // one, run alone by the closed loop, could walk the box past the target. Accepted within half
  // the tolerance: it has one unknown for three end-pose equations.
  if (std::abs(yaw_change) <= o.max_rotate_rad && walk <= o.position_tolerance_m + turn_back) {
    for (Vertex v : {Vertex::kNearRight, Vertex::kNearLeft}) consider(v, {yaw_change}, false, 0.5);
  }
  const double heading = s0.yaw + bearing;
  const double turn1 = WrapAngle(heading - s0.yaw);
  const double turn2 = st.yaw - heading;
  // Guesses at the full bound give the fewest primitives when the solver needs no slack;
  // guesses at 80 % leave it room to correct the drift of turns.
  for (double scale : {1.0, 0.8})
  for (Vertex first : {Vertex::kNearRight, Vertex::kNearLeft}) {
    for (int extra : {0, 1, 2, 4}) {
      const double bmax_guess = scale * o.max_rotate_rad;
      // Turn - walk - turn.
      if (walk > 0.25 * o.position_tolerance_m) {
        std::vector<double> b;
        const int n1 = TurnCount(turn1, bmax_guess);
        AppendTurn(turn1, n1, &b);
        AppendWalk(walk, box.dy(), bmax_guess, VertexOf(first, n1), extra, &b);
        AppendTurn(turn2, TurnCount(turn2, bmax_guess), &b);
        consider(first, std::move(b));
      }
      // Turn only (the solver absorbs a short walk).
      {
        std::vector<double> b;
        AppendTurn(yaw_change, std::max(3, TurnCount(yaw_change, bmax_guess)) + 2 * extra, &b);
        consider(first, std::move(b));
      }
    }
  }
  if (!best.found) {
    const double bmax = o.max_rotate_rad;
    const int estimate = TurnCount(turn1, bmax) + TurnCount(turn2, bmax) +
                         static_cast<int>(walk / (box.dy() * std::sin(0.5 * bmax))) + 2;
    if (estimate > o.max_primitives) {
      std::ostringstream os;
      os << "the goal needs about " << estimate << " pivot primitives, more than max_primitives ("
         << o.max_primitives << ")";
      return reject(PlanStatus::kTooFar, os.str());
    }
    std::ostringstream os;
    os << "no pivot sequence with |beta| <= " << o.max_rotate_rad / kDeg
       << " deg reaches the target within " << o.position_tolerance_m << " m / "
       << o.yaw_tolerance_rad << " rad";
    return reject(PlanStatus::kNoSolution, os.str());
  }

  plan.steps = EmitItems(box, s0, best.verts, best.beta, o, best.no_steps);

  // The plan's own prediction is the reference (what scoring calls box.planned_final).
  const SequencePrediction pred = PredictSequence(box, initial, plan.steps);
  if (!pred.ok)
    return reject(PlanStatus::kNoSolution,
                  "internal error: planned sequence invalid: " + pred.error);
  plan.predicted_final = pred.final_pose;
  PlanSummary& sm = plan.summary;
  sm.position_error_m = std::hypot(pred.final_pose.x - target.x, pred.final_pose.y - target.y);
  sm.yaw_error_rad = std::abs(WrapAngle(pred.final_pose.yaw - target.yaw));
  sm.primitives = static_cast<int>(best.beta.size());
  sm.robot_steps = pred.robot_steps;
  sm.duration_s = pred.trajectory.duration();
  for (double b : best.beta) {
    sm.total_abs_rotation_rad += std::abs(b);
    sm.max_abs_rotation_rad = std::max(sm.max_abs_rotation_rad, std::abs(b));
  }
  if (sm.position_error_m > o.position_tolerance_m || sm.yaw_error_rad > o.yaw_tolerance_rad)
    return reject(PlanStatus::kNoSolution, "internal error: prediction misses the target");
  plan.ok = true;
  plan.status = PlanStatus::kOk;
  plan.reason.clear();
  return plan;
}

}  // namespace pivot::pivot_geometry
