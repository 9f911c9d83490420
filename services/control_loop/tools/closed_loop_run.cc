// closed_loop_run: the pivoting loop against the Bullet simulation in one process (no DDS).
// For tuning and for the physics closed-loop benchmark: prints the phase, forces, balance and
// the true box pose against the plan every --print seconds, and a final line.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "pivot/control_loop/control_loop.h"
#include "pivot/operator_gateway/executive.h"
#include "pivot/operator_gateway/plan_cycle.h"
#include "pivot/pivot_geometry/pivot_planner.h"
#include "pivot/robot_model/model.h"
#include "pivot/sim/bullet_backend.h"

int main(int argc, char** argv) {
  CLI::App app("pivoting loop vs Bullet, in one process");
  double seconds = 25.0, print = 0.25, step_distance = 0.05;
  int steps_after = 1;
  pivot::sim::BulletOptions bullet;
  pivot::control_loop::ControlLoopOptions options;
  app.add_option("--seconds", seconds, "sim seconds");
  app.add_option("--print", print, "print period, s");
  app.add_option("--steps-after", steps_after, "step pairs after Table 2");
  app.add_option("--step-distance", step_distance, "m");
  double step_lateral = 0.0, step_turn = 0.0;
  app.add_option("--step-lateral", step_lateral, "m, of each step pair after Table 2");
  app.add_option("--step-turn", step_turn, "rad, of each step pair after Table 2");
  app.add_option("--force-std", bullet.noise.force_std, "N");
  app.add_option("--seed", bullet.noise.seed, "noise seed");
  app.add_option("--box-x", bullet.box.pose[0], "m");
  app.add_option("--box-mass", bullet.box.mass, "kg");
  app.add_option("--box-size", bullet.box.size, "m");
  app.add_option("--grasp-height", options.controller.grasp_height, "m");
  app.add_option("--box-friction", bullet.box.friction, "");
  app.add_option("--pad-stiffness", bullet.pad_stiffness, "N/m");
  app.add_option("--pad-damping", bullet.pad_damping, "N s/m");
  app.add_option("--foot-stiffness", bullet.foot_stiffness, "N/m per sole");
  app.add_option("--foot-damping", bullet.foot_damping, "N s/m per sole");
  app.add_option("--pad-friction", bullet.pad_friction, "");
  app.add_option("--left-press", options.controller.left_press_depth, "m");
  app.add_option("--load-share", options.controller.vertical_load_share, "");
  app.add_option("--load-gain", options.controller.vertical_load_gain, "m/(N s)");
  app.add_option("--iters", bullet.solver_iterations, "");
  bool hybrid = false;
  app.add_flag("--hybrid", hybrid, "PD torque servos on chest, neck and arms (BulletOptions kHybrid)");
  app.add_option("--balance-gain", options.controller.balance.gain, "1/s");
  app.add_option("--balance-rate", options.controller.balance.max_rate, "m/s");
  app.add_option("--left-trim", options.controller.left_trim_gain, "m/(N s)");
  app.add_option("--max-left-trim", options.controller.max_left_trim, "m");
  app.add_option("--hand-rot", options.controller.ik.hand_orientation_weight, "");
  app.add_option("--hand-normal", options.controller.ik.hand_normal_weight, "");
  app.add_option("--ff-lead", options.controller.balance_feedforward_lead, "s");
  app.add_option("--load-ramp", options.controller.load_ramp_duration, "s (0: off)");
  app.add_flag("!--no-ff", options.controller.balance_feedforward, "");
  app.add_flag("!--balance-measured-y", options.controller.balance_lateral_on_reference_com,
               "waist law on the measured CoM sideways too (ControllerOptions::balance_lateral_on_reference_com off)");
  app.add_option("--waist-height-weight", options.controller.ik.waist_height_weight, "");
  app.add_option("--max-vrate", options.controller.max_vertical_rate, "m/s");
  int start_delay = 0;
  bool fresh = false;
  app.add_flag("--fresh", fresh, "start the plan on a fresh ControlLoop (as the process does)");
  app.add_option("--start-delay", start_delay, "control steps before the plan starts");
  std::vector<double> goal;
  int max_cycles = 0;
  app.add_option("--goal", goal, "x y yaw: closed loop as the operator gateway runs it: plan with "
                 "PlanPivotSequence from the hand-measured box pose, run its first cycle (MakeCycle: "
                 "two primitives, one when the plan heads off-axis, and the steps after them from "
                 "the waist estimate's stance) on a fresh loop, repeat")->expected(3);
  app.add_option("--cycles", max_cycles, "with --goal: at most this many cycles (0: 40)");
  double max_rotate_deg = 0.0, max_step_m = 0.0, max_step_turn_deg = 0.0, tolerance_m = 0.02;
  app.add_option("--tolerance", tolerance_m, "with --goal: the goal's position tolerance, m (0.02)");
  app.add_option("--max-step", max_step_m, "with --goal: the planner's max_step_length_m (0: its default)");
  app.add_option("--max-step-turn", max_step_turn_deg, "with --goal: the planner's max_step_turn_rad in degrees (0: its default)");
  app.add_option("--max-rotate", max_rotate_deg, "with --goal: the planner's max_rotate_rad in degrees (0: its default)");
  CLI11_PARSE(app, argc, argv);

  if (hybrid) bullet.servo_mode = pivot::sim::BulletOptions::ServoMode::kHybrid;
  const auto model = pivot::robot_model::LoadModel(pivot::robot_model::DefaultUrdfPath());
  pivot::sim::BulletBackend sim(bullet);
  std::string why;
  if (!sim.Configure(&why) || !sim.Activate(&why)) {
    std::fprintf(stderr, "bullet: %s\n", why.c_str());
    return 1;
  }
  options.controller.box_mass = bullet.box.mass;
  auto loop_ptr = std::make_unique<pivot::control_loop::ControlLoop>(model, options);
  const int f_rpad = sim.FrameIndex("r_hand_contact"), f_lpad = sim.FrameIndex("l_hand_contact");
  const int f_rft = sim.FrameIndex("r_wrist_ft"), f_lft = sim.FrameIndex("l_wrist_ft");
  const int f_chest = sim.FrameIndex("chest");
  auto to_iso = [](const pivot::sim::Pose& p) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    t.linear() = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z).toRotationMatrix();
    return t;
  };
  namespace pg = pivot::pivot_geometry;
  const auto& bs = bullet.box.size;
  pg::BoxGeometry box(bs[0], bs[1], bs[2]);
  // As operator_gateway_main and Executive::PlanCycle: the robot's stand-off from the scene's
  // box pose (robot at the world origin), one primitive per cycle for off-axis plans.
  const pivot::operator_gateway::ExecutiveOptions executive;
  auto plan_goal = [&](const pg::FloorPose& from, const pivot::operator_gateway::Stance& robot,
                       std::vector<pg::PivotStep>* out) {
    pg::PlannerOptions planner;
    planner.robot_offset_x_m = -bullet.box.pose[0];
    planner.robot_offset_y_m = -bullet.box.pose[1];
    if (max_rotate_deg > 0) planner.max_rotate_rad = max_rotate_deg * M_PI / 180.0;
    if (max_step_m > 0) planner.max_step_length_m = max_step_m;
    planner.position_tolerance_m = tolerance_m;
    if (max_step_turn_deg > 0) planner.max_step_turn_rad = max_step_turn_deg * M_PI / 180.0;
    const pg::Plan plan = pg::PlanPivotSequence(box, from, {goal[0], goal[1], goal[2]}, planner);
    if (!plan.ok) {
      std::printf("planner: %s\n", plan.reason.c_str());
      return false;
    }
    // One cycle at a time, made as the operator gateway makes it.
    const int per_cycle = pivot::operator_gateway::CyclePrimitives(
        plan, bullet.box.pose[2], goal[2], executive.cycle_primitives, executive.off_axis_yaw_rad);
    *out = pivot::operator_gateway::MakeCycle(box, plan, robot, planner, per_cycle).items;
    std::printf("plan: %d primitives %d steps in full; cycle of %zu items\n", plan.summary.primitives,
                plan.summary.robot_steps, out->size());
    for (const pg::PivotStep& s : plan.steps) {
      if (s.type == pg::StepType::kStep)
        std::printf("  step  forward %.3f lateral %.3f turn %.1f deg\n", s.distance_m, s.lateral_m,
                    s.turn_rad * 180 / M_PI);
      else
        std::printf("  %s %s %.1f deg %.1f s\n", s.type == pg::StepType::kRotate ? "rotate " : "incline",
                    pg::VertexName(s.vertex), s.angle_rad * 180 / M_PI, s.duration_s);
    }
    return true;
  };
  auto steps = pg::PaperTable2Sequence();
  for (int i = 0; i < steps_after; ++i)
    steps.push_back(pivot::pivot_geometry::PivotStep::RobotStep(step_distance, 0.0, step_lateral, step_turn));
  if (!goal.empty() && !plan_goal({bullet.box.pose[0], bullet.box.pose[1], bullet.box.pose[2]},
                                  pivot::operator_gateway::Stance{}, &steps))
    return 1;
  int cycle = 1;
  auto& loop0 = *loop_ptr;
  if (!loop0.LoadPlan(box, {bullet.box.pose[0], bullet.box.pose[1], bullet.box.pose[2]}, steps, &why)) {
    std::fprintf(stderr, "plan: %s\n", why.c_str());
    return 1;
  }
  if (start_delay == 0) loop_ptr->Start();
  pivot::sim::RobotSample sample;
  pivot::sim::TruthSample truth;
  pivot::sim::JointTargets targets;
  pivot::control_loop::LoopStatus st;
  const int n = static_cast<int>(std::lround(seconds / pivot::sim::kControlPeriod));
  const int every = std::max(1, static_cast<int>(std::lround(print / pivot::sim::kControlPeriod)));
  double max_ps = 0.0, min_force = 1e9, min_waist = 1e9;
  double max_rot_r = 0.0, max_rot_l = 0.0;  // pads vs their targets in manipulation [rad]
  // Robot links no force sensor sees on the box (TruthSample::box_body_contact_*).
  double body_contact_max = 0.0, body_contact_at = -1.0, body_contact_s = 0.0;
  std::string body_contact_link;
  std::vector<double> ps_by_seg, ps_at_seg;  // max |p_s error| per segment and when
  // Sideways rocking of the robot on its soles: range of the right-minus-left ankle normal force
  // per segment of manipulation [N]: it swings by 300-500 N at each lift and landing of Table 2.
  std::vector<double> dfz_min, dfz_max;
  double motion_end = -1.0, in_band_since = -1.0, recover_r = -1.0, recover_l = -1.0, band_l = -1.0;
  const auto w0 = std::chrono::steady_clock::now();
  for (int k = 0; k < n; ++k) {
    sim.Read(&sample);
    if (k == start_delay && start_delay > 0) {
      if (fresh) {
        loop_ptr = std::make_unique<pivot::control_loop::ControlLoop>(model, options);
        loop_ptr->LoadPlan(box, {bullet.box.pose[0], bullet.box.pose[1], bullet.box.pose[2]}, steps, &why);
      }
      loop_ptr->Start();
    }
    auto& loop = *loop_ptr;
    loop.Step(sample, &targets, &st);
    sim.Write(targets);
    sim.Truth(&truth);
    const auto& o = st.out;
    min_waist = std::min(min_waist, truth.base.position.z);
    if (truth.box_body_contact_force > body_contact_max) {
      body_contact_max = truth.box_body_contact_force;
      body_contact_at = sample.stamp;
      body_contact_link = truth.box_body_contact_link.data();
    }
    if (truth.box_body_contact_force > 1.0) body_contact_s += pivot::sim::kControlPeriod;
    if (o.phase == pivot::control::Phase::kManipulate || o.phase == pivot::control::Phase::kStep) {
      const double dur = loop_ptr->controller().trajectory().duration();
      if (o.phase == pivot::control::Phase::kManipulate && o.sequence_time < dur - 1e-9) {
        motion_end = sample.stamp;
        in_band_since = band_l = -1.0;
        recover_r = recover_l = -1.0;
      } else if (motion_end >= 0) {
        const double fd = options.controller.impedance.desired_force;
        if (std::abs(o.right_force - fd) <= 3.0) { if (in_band_since < 0) in_band_since = sample.stamp; }
        else in_band_since = -1.0;
        if (std::abs(o.left_force - fd) <= 3.0) { if (band_l < 0) band_l = sample.stamp; }
        else band_l = -1.0;
        if (recover_r < 0 && in_band_since >= 0 && sample.stamp - in_band_since >= 0.2) recover_r = in_band_since - motion_end;
        if (recover_l < 0 && band_l >= 0 && sample.stamp - band_l >= 0.2) recover_l = band_l - motion_end;
      }
    }
    if (o.phase == pivot::control::Phase::kManipulate) {
      const double e = (o.p_s - o.p_s_desired).norm();
      max_ps = std::max(max_ps, e);
      if (o.segment_index >= 0) {
        const auto i = static_cast<std::size_t>(o.segment_index);
        if (ps_by_seg.size() <= i) ps_by_seg.resize(i + 1, 0.0), ps_at_seg.resize(i + 1, 0.0);
        if (e > ps_by_seg[i]) ps_by_seg[i] = e, ps_at_seg[i] = sample.stamp;
        if (dfz_min.size() <= i) dfz_min.resize(i + 1, 1e9), dfz_max.resize(i + 1, -1e9);
        const double dfz = sample.ft[pivot::sim::kRightAnkle].force.z - sample.ft[pivot::sim::kLeftAnkle].force.z;
        dfz_min[i] = std::min(dfz_min[i], dfz);
        dfz_max[i] = std::max(dfz_max[i], dfz);
      }
      min_force = std::min(min_force, std::min(o.right_force, o.left_force));
      max_rot_r = std::max(max_rot_r, o.right_hand_rotation_error);
      max_rot_l = std::max(max_rot_l, o.left_hand_rotation_error);
    }
    if (k % every == 0 || o.phase == pivot::control::Phase::kFault) {
      const auto& b = truth.box;
      const auto planned = o.box_planned.ToIsometry();
      std::printf(
          "t %6.2f %-10s seg %2d Fr %6.2f Fl %6.2f xH %6.3f ps_err %6.4f waist %6.3f box %7.4f %7.4f "
          "%6.2fdeg z %6.4f tilt %5.2f nc %d plan %7.4f %7.4f hand %5.3f %5.3f fell %d rej %llu %s\n",
          sample.stamp, pivot::control::PhaseName(o.phase), o.segment_index, o.right_force,
          o.left_force, o.impedance_position, (o.p_s - o.p_s_desired).norm(), o.waist_shift.x(),
          b.position.x, b.position.y, pivot::sim::Yaw(b.orientation) * 180 / M_PI, b.position.z,
          2.0 * std::asin(std::min(1.0, std::hypot(b.orientation.x, b.orientation.y))) * 180 / M_PI,
          truth.num_box_floor_contacts,
          planned.translation().x(), planned.translation().y(), o.right_hand_error,
          o.left_hand_error, truth.fell, static_cast<unsigned long long>(sample.command_rejects),
          o.message);
      const Eigen::Isometry3d bx = to_iso(b);
      const Eigen::Vector3d pr = bx.inverse() * to_iso(sim.FramePose(f_rpad)).translation();
      const Eigen::Vector3d pl = bx.inverse() * to_iso(sim.FramePose(f_lpad)).translation();
      const Eigen::Vector3d tru_r = to_iso(sim.FramePose(f_rpad)).translation();
      const Eigen::Vector3d tru_l = to_iso(sim.FramePose(f_lpad)).translation();
      std::printf("      target R %7.4f %7.4f %7.4f  ik hand error %6.4f\n", o.right_hand_target.x(),
                  o.right_hand_target.y(), o.right_hand_target.z(), o.ik_hand_error);
      std::printf("      true pad - target: R %7.4f %7.4f %7.4f  L %7.4f %7.4f %7.4f\n",
                  tru_r.x() - o.right_hand_target.x(), tru_r.y() - o.right_hand_target.y(), tru_r.z() - o.right_hand_target.z(),
                  tru_l.x() - o.left_hand_target.x(), tru_l.y() - o.left_hand_target.y(), tru_l.z() - o.left_hand_target.z());
      const double tr = std::sqrt(std::max(0.0, st.wrench_right_avg.head<3>().squaredNorm() - o.right_force * o.right_force));
      const double tl = std::sqrt(std::max(0.0, st.wrench_left_avg.head<3>().squaredNorm() - o.left_force * o.left_force));
      std::printf("      pads in box: R %7.4f %7.4f %7.4f  L %7.4f %7.4f %7.4f  tangential R %5.1f L %5.1f  load %5.1f want %5.1f dz %6.4f\n", pr.x(), pr.y(), pr.z(),
                  pl.x(), pl.y(), pl.z(), tr, tl, o.vertical_load, o.vertical_load_desired, o.vertical_offset);
      std::printf("      p_s %7.4f %7.4f  desired %7.4f %7.4f  com %7.4f %7.4f  com ref %7.4f %7.4f  margin p_s %6.3f com %6.3f  %s\n",
                  o.p_s.x(), o.p_s.y(), o.p_s_desired.x(), o.p_s_desired.y(), o.com.x(), o.com.y(),
                  o.com_reference.x(), o.com_reference.y(), o.balance_margin, o.com_margin,
                  pivot::control::StepPhaseName(o.step_phase));
      {
        const Eigen::Matrix3d Rr = to_iso(sim.FramePose(f_rft)).linear();
        const Eigen::Matrix3d Rl = to_iso(sim.FramePose(f_lft)).linear();
        const Eigen::Vector3d Fr = -(Rr * st.wrench_right_avg.head<3>()), Fl = -(Rl * st.wrench_left_avg.head<3>());
        const Eigen::Vector3d Tr = -(Rr * st.wrench_right_avg.tail<3>()), Tl = -(Rl * st.wrench_left_avg.tail<3>());
        const Eigen::Vector3d axis = (tru_l - tru_r).normalized();
        const Eigen::Matrix3d Rc = to_iso(sim.FramePose(f_chest)).linear();
        std::printf("      chest tilt %.1f deg  base z %.3f\n", std::acos(std::clamp(Rc(2, 2), -1.0, 1.0)) * 180 / M_PI, truth.base.position.z);
        std::printf("      hand F R %6.1f %6.1f %6.1f  L %6.1f %6.1f %6.1f  tau.pad-line R %6.2f L %6.2f  sum %6.2f\n",
                    Fr.x(), Fr.y(), Fr.z(), Fl.x(), Fl.y(), Fl.z(), Tr.dot(axis), Tl.dot(axis), Tr.dot(axis) + Tl.dot(axis));
      }
      if (o.phase == pivot::control::Phase::kFault) break;
    }
    if (o.phase == pivot::control::Phase::kDone) {
      const pg::FloorPose m = o.box_measured.Floor();
      const Eigen::Matrix3d Rm = o.box_measured.rotation;
      std::printf("cycle %d done t %.2f: box measured %.4f %.4f %.2fdeg tilt %.2fdeg (valid %d) truth %.4f %.4f %.2fdeg\n",
                  cycle, sample.stamp, m.x, m.y, m.yaw * 180 / M_PI,
                  std::acos(std::clamp(Rm(2, 2), -1.0, 1.0)) * 180 / M_PI, o.box_measured_valid,
                  truth.box.position.x, truth.box.position.y,
                  pivot::sim::Yaw(truth.box.orientation) * 180 / M_PI);
      {
        // Box heading two ways from the (true) pads: the line between them, and their normals
        // (the right pad's normal is the box +y, the left one's -y).
        const Eigen::Isometry3d pr = to_iso(sim.FramePose(f_rpad)), pl = to_iso(sim.FramePose(f_lpad));
        const Eigen::Vector3d d = pl.translation() - pr.translation();
        const Eigen::Vector3d ny = pr.linear().col(2) - pl.linear().col(2);
        std::printf("      heading from the pad line %.2fdeg, from the pad normals %.2fdeg, truth %.2fdeg\n",
                    (std::atan2(d.y(), d.x()) - M_PI / 2) * 180 / M_PI, (std::atan2(ny.y(), ny.x()) - M_PI / 2) * 180 / M_PI,
                    pivot::sim::Yaw(truth.box.orientation) * 180 / M_PI);
      }
      std::printf("      base estimate %.4f %.4f %.2fdeg truth %.4f %.4f %.2fdeg; feet target R %.4f %.4f L %.4f %.4f\n",
                  st.base_estimate.translation().x(), st.base_estimate.translation().y(),
                  std::atan2(st.base_estimate.linear()(1, 0), st.base_estimate.linear()(0, 0)) * 180 / M_PI,
                  truth.base.position.x, truth.base.position.y, pivot::sim::Yaw(truth.base.orientation) * 180 / M_PI,
                  st.right_sole.translation().x(), st.right_sole.translation().y(),
                  st.left_sole.translation().x(), st.left_sole.translation().y());
      if (goal.empty()) break;
      const double ex = goal[0] - m.x, ey = goal[1] - m.y;
      const double frac = executive.success_fraction;  // Executive::WithinTolerance
      if (std::hypot(ex, ey) <= frac * tolerance_m && std::abs(std::remainder(goal[2] - m.yaw, 2 * M_PI)) <= frac * 0.05) {
        std::printf("goal reached (measured)\n");
        break;
      }
      const pivot::operator_gateway::Stance robot{
          st.base_estimate.translation().x(), st.base_estimate.translation().y(),
          std::atan2(st.base_estimate.linear()(1, 0), st.base_estimate.linear()(0, 0))};
      if (++cycle > (max_cycles > 0 ? max_cycles : 40) || !plan_goal(m, robot, &steps)) break;
      auto next = std::make_unique<pivot::control_loop::ControlLoop>(model, options);
      next->controller().SetStance(st.right_sole, st.left_sole, st.waist_height_target);
      if (!next->LoadPlan(box, m, steps, &why)) {
        std::printf("plan refused: %s\n", why.c_str());
        break;
      }
      next->Start();
      loop_ptr = std::move(next);
    }
    sim.Advance();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  std::printf("final box %.4f %.4f %.2fdeg planned_final %.4f %.4f max_ps_err %.4f min_force %.2f fell %d "
              "steps %d rtf %.2f min_waist %.3f recover %.2f %.2f\n",
              truth.box.position.x, truth.box.position.y, pivot::sim::Yaw(truth.box.orientation) * 180 / M_PI,
              loop_ptr->controller().trajectory().segments().back().end_pose.translation.x(),
              loop_ptr->controller().trajectory().segments().back().end_pose.translation.y(), max_ps,
              min_force, truth.fell, st.out.steps_done, sample.stamp / wall, min_waist, recover_r, recover_l);
  std::printf("max pad rotation vs target in manipulation: right %.2f deg, left %.2f deg\n",
              max_rot_r * 180 / M_PI, max_rot_l * 180 / M_PI);
  std::printf("unsensed robot links on the box: max %.1f N (%s at %.2f s), %.3f s above 1 N\n",
              body_contact_max, body_contact_link.empty() ? "-" : body_contact_link.c_str(),
              body_contact_at, body_contact_s);
  std::printf("max |p_s error| by segment:");
  for (std::size_t i = 0; i < ps_by_seg.size(); ++i) std::printf(" %zu:%.4f@%.2f", i, ps_by_seg[i], ps_at_seg[i]);
  std::printf("\nankle normal force right - left, range by segment [N]:");
  for (std::size_t i = 0; i < dfz_min.size(); ++i) std::printf(" %zu:%.0f", i, dfz_max[i] - dfz_min[i]);
  std::printf("\n");
  return 0;
}
