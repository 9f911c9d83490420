#include "pivot/operator_gateway/plan_cycle.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pivot::operator_gateway {

namespace {

Eigen::Vector2d Rot(double a, const Eigen::Vector2d& v) {
  const double c = std::cos(a), s = std::sin(a);
  return Eigen::Vector2d(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

// Planar pivot of a resting box about the vertical through bottom vertex v (pivot_motion.h:
// the incline angle does not change the end pose).
pg::FloorPose PivotAbout(const pg::BoxGeometry& box, const pg::FloorPose& p, pg::Vertex v,
                         double beta) {
  const Eigen::Vector3d vb = box.BottomVertex(v);
  const Eigen::Vector2d c(p.x, p.y);
  const Eigen::Vector2d nu = c + Rot(p.yaw, Eigen::Vector2d(vb.x(), vb.y()));
  const Eigen::Vector2d c1 = nu + Rot(beta, c - nu);
  return pg::FloorPose{c1.x(), c1.y(), p.yaw + beta};
}

}  // namespace

std::vector<Primitive> PrimitivesOf(const std::vector<pg::PivotStep>& items) {
  std::vector<Primitive> out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].type != pg::StepType::kRotate) continue;
    Primitive p;
    p.vertex = items[i].vertex;
    p.beta_rad = items[i].axis.z() >= 0.0 ? items[i].angle_rad : -items[i].angle_rad;
    p.first_item = i > 0 && items[i - 1].type == pg::StepType::kIncline ? static_cast<int>(i) - 1
                                                                         : static_cast<int>(i);
    out.push_back(p);
  }
  return out;
}

double YawExcursion(const pg::Plan& plan, double yaw_a, double yaw_b) {
  const double span = pg::WrapAngle(yaw_b - yaw_a);
  const double lo = std::min(0.0, span), hi = std::max(0.0, span);
  double yaw = pg::WrapAngle(plan.initial.yaw - yaw_a);
  double out = 0.0;
  for (const Primitive& p : PrimitivesOf(plan.steps)) {
    const double mid = yaw + 0.5 * p.beta_rad;
    out = std::max({out, mid - hi, lo - mid});
    yaw += p.beta_rad;
  }
  return out;
}

int CyclePrimitives(const pg::Plan& plan, double goal_start_yaw, double target_yaw, int primitives,
                    double off_axis_yaw_rad) {
  return YawExcursion(plan, goal_start_yaw, target_yaw) > off_axis_yaw_rad ? 1 : primitives;
}

std::size_t FirstCycleLength(const std::vector<pg::PivotStep>& items, int max_primitives) {
  int rotates = 0;
  double inclined = 0.0;  // running sum of incline angles: 0 whenever the box is flat
  std::size_t i = 0;
  for (; i < items.size(); ++i) {
    if (items[i].type == pg::StepType::kIncline) inclined += items[i].angle_rad;
    if (items[i].type != pg::StepType::kRotate || ++rotates < max_primitives) continue;
    // Through the inclines that bring the box flat again; the next primitive's first incline
    // is not part of this cycle.
    ++i;
    while (i < items.size() && items[i].type == pg::StepType::kIncline && std::abs(inclined) > 1e-9) {
      inclined += items[i].angle_rad;
      ++i;
    }
    break;
  }
  while (i < items.size() && items[i].type == pg::StepType::kStep) ++i;
  return i;
}

pg::FloorPose BoxInStance(const pg::FloorPose& box, const Stance& robot) {
  const Eigen::Vector2d d = Rot(-robot.yaw, Eigen::Vector2d(box.x - robot.x, box.y - robot.y));
  return pg::FloorPose{d.x(), d.y(), pg::WrapAngle(box.yaw - robot.yaw)};
}

std::vector<pg::PivotStep> CycleManipulation(const pg::Plan& plan, int max_primitives) {
  std::vector<pg::PivotStep> out;
  const std::size_t n = FirstCycleLength(plan.steps, max_primitives);
  for (std::size_t i = 0; i < n; ++i)
    if (plan.steps[i].type != pg::StepType::kStep) out.push_back(plan.steps[i]);
  return out;
}

std::vector<Stance> ReachStances(const pg::FloorPose& box, const Stance& robot, double turn_rad) {
  const double behind = BoxInStance(box, robot).x;
  std::vector<Stance> out;
  for (double k : {0.0, -1.0, 1.0, -2.0, 2.0}) {
    const double yaw = robot.yaw + k * turn_rad;
    const Eigen::Vector2d p = Eigen::Vector2d(box.x, box.y) - Rot(yaw, Eigen::Vector2d(behind, 0.0));
    out.push_back(Stance{p.x(), p.y(), yaw});
  }
  return out;
}

Cycle MakeCycle(const pg::BoxGeometry& box, const pg::Plan& plan, const Stance& robot,
                const pg::PlannerOptions& o, int max_primitives, bool step_each,
                const Stance* pre_stance) {
  if (!plan.ok) throw std::invalid_argument("MakeCycle: the plan is not ok: " + plan.reason);
  if (max_primitives < 1) throw std::invalid_argument("MakeCycle: max_primitives must be >= 1");
  const std::size_t n = FirstCycleLength(plan.steps, max_primitives);
  int slice_primitives = 0;
  for (std::size_t i = 0; i < n; ++i) slice_primitives += plan.steps[i].type == pg::StepType::kRotate;
  Cycle cycle;
  const Eigen::Vector2d body(o.robot_offset_x_m, o.robot_offset_y_m);
  Eigen::Vector2d r(robot.x, robot.y);
  double r_yaw = robot.yaw;
  pg::FloorPose p = plan.initial;
  int plan_primitives = 0;
  for (const pg::PivotStep& s : plan.steps) plan_primitives += s.type == pg::StepType::kRotate;
  const bool ends_plan = slice_primitives == plan_primitives;
  auto emit_steps = [&](const pg::FloorPose& b) {
    // The planner's stance rule: heading turns to the box only when it is more than half the
    // yaw trigger off, so the sway of a straight waddle gives straight steps. The cycle that
    // ends the plan squares the robot up to the box whatever the difference: no sway follows,
    // and a robot left 7 deg off a turned box (a turn in place, 25 Dec) shifted its weight onto
    // the left sole in that last step with its right arm out of reach, the left pad at 80-98 N
    // and p_s out of the support (the four aborts of seeds 1-10 became one).
    const double dyaw_box = pg::WrapAngle(b.yaw - r_yaw);
    const double yaw1 =
        ends_plan || std::abs(dyaw_box) > 0.5 * o.step_trigger_yaw_rad ? r_yaw + dyaw_box : r_yaw;
    const Eigen::Vector2d r1 = Eigen::Vector2d(b.x, b.y) + Rot(yaw1, body);
    const double turned = std::abs(dyaw_box);
    if ((r1 - r).norm() <= o.step_trigger_distance_m && turned <= o.step_trigger_yaw_rad) return;
    cycle.robot_steps +=
        pg::AppendRobotSteps({r.x(), r.y(), r_yaw}, {r1.x(), r1.y(), yaw1}, o, &cycle.items);
    r = r1;
    r_yaw = yaw1;
  };
  if (pre_stance != nullptr) {
    cycle.robot_steps += pg::AppendRobotSteps({r.x(), r.y(), r_yaw},
                                              {pre_stance->x, pre_stance->y, pre_stance->yaw}, o, &cycle.items);
    r = Eigen::Vector2d(pre_stance->x, pre_stance->y);
    r_yaw = pre_stance->yaw;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const pg::PivotStep& s = plan.steps[i];
    if (s.type == pg::StepType::kStep) continue;  // re-derived below from the measured stance
    cycle.items.push_back(s);
    if (s.type == pg::StepType::kRotate) {
      const double beta = s.axis.z() >= 0.0 ? s.angle_rad : -s.angle_rad;
      p = PivotAbout(box, p, s.vertex, beta);
      ++cycle.primitives;
    }
    const bool primitive_ends = s.type == pg::StepType::kIncline && i > 0 &&
                                plan.steps[i - 1].type == pg::StepType::kRotate;
    // Steps after the cycle's last primitive only (as Table 2 steps after its two primitives):
    // mid-waddle the box yaw is halfway through its sway, and a step there would turn the robot
    // towards a heading the next primitive takes back.
    if (primitive_ends && (cycle.primitives == slice_primitives || step_each)) emit_steps(p);
  }
  cycle.predicted_final = p;
  cycle.robot_after = Stance{r.x(), r.y(), r_yaw};
  return cycle;
}

}  // namespace pivot::operator_gateway
