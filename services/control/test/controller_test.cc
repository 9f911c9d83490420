// PivotController closed loop on a kinematic plant: perfect position servos, spring pads on a box
// that follows the plan (paper Table 2 + one 50 mm step pair).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pivot/control/pivot_controller.h"
#include "test_common.h"

namespace pivot::control {
namespace {

using pivot_geometry::BoxGeometry;
using pivot_geometry::FloorPose;
using pivot_geometry::PivotStep;

struct RunStats {
  std::vector<Phase> phases;  // distinct phases in order
  double grasp_done_t = -1.0;
  double min_manip_force = 1e9, max_manip_force = 0.0, mean_manip_force = 0.0;
  double max_ps_error = 0.0;
  double max_hand_error_manip = 0.0;
  double max_hand_error_step = 0.0;
  double max_rotation_error_manip = 0.0;  // [rad] pads vs their targets, either hand
  double rotation_error_at_grasp = -1.0;  // [rad] at the first manipulation tick
  double min_com_margin_step = 1.0;
  double max_abs_waist_offset_x = 0.0;
  double max_odometry_error = 0.0;
  int steps_done = 0;
  Phase final_phase = Phase::kIdle;
  Eigen::Vector3d rf0, lf0, rf1, lf1;
  bool joints_in_limits = true;
  double t_last_step = -1.0, t_release = -1.0;  // [s] last tick in kStep, first in kRelease
  double t_final = 0.0;                          // [s] the last tick run
  std::string release_message;
  std::string final_message;
  double max_load_desired = 0.0;  // [N] over the manipulation
  double final_mass_used = 0.0;   // ControllerOutputs::box_mass_used at the end
  std::vector<double> waist_offset_y;  // every manipulation tick
  bool estimate_mass_used = false, estimate_grasp_used = false;  // at the end
  bool box_measured_valid = false;
  pivot_geometry::BoxPose3 box_measured, box_planned;  // at the end
};

struct Scene {
  BoxGeometry box{0.2, 0.35, 1.2};
  double grasp_height = 0.62;
  double force_noise_std = 0.0;  // N per axis, seeded; averaged over 20 samples as on the robot
  std::vector<PivotStep> steps_after;  // plan items after Table 2 (replace the explicit step)
  bool floor_holds_box = false;        // KinematicPlant::floor_holds_box
  double left_pad_stiffness = 0.0;     // KinematicPlant::left_pad_stiffness
  ObjectEstimateInput estimate;        // given to the controller every cycle
  int estimate_misfit_ticks = 0;       // ... with its residual RMS 10 sigma for this many first
  // The measured waist swings sideways by this amplitude (0.55 s period) while the commanded
  // posture does not: the robot rocking on its soles (ControllerOptions::
  // balance_lateral_on_reference_com).
  double base_sway_m = 0.0;
  bool balance_lateral_on_reference_com = true;
  bool touchdown_check = false;  // ControllerOptions::touchdown_load_fraction left on (see below)
};

RunStats RunPaperScene(double box_x, double hand_load, bool explicit_step = true,
                       int max_ticks = 6000, const Scene& scene = Scene()) {
  const auto& m = testing::TheModel();
  ControllerOptions o;
  o.grasp_height = scene.grasp_height;
  // The kinematic plant's box has no floor and the test prescribes the load each hand carries,
  // so the two terms that react to the floor contact are off here: the vertical load regulation
  // (it would wind up against a load that does not depend on hand height) and the load
  // feed-forward (it would anticipate the moment-balance load, not the prescribed one). The
  // Bullet closed-loop test (services/control_loop) runs them.
  o.vertical_load_gain = 0.0;
  o.balance_feedforward = false;
  // For the same reason the hands' prescribed load is not what a rotation on the vertex needs:
  // the touchdown check is off unless the scene tests it.
  if (!scene.touchdown_check) o.touchdown_load_fraction = 0.0;
  o.balance_lateral_on_reference_com = scene.balance_lateral_on_reference_com;
  PivotController c(m, o);
  const BoxGeometry& box = scene.box;
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, scene.force_noise_std > 0 ? scene.force_noise_std : 1.0);
  ForceAverager avg_r, avg_l;
  std::vector<PivotStep> steps = pivot_geometry::PaperTable2Sequence();
  if (!scene.steps_after.empty()) {
    steps.insert(steps.end(), scene.steps_after.begin(), scene.steps_after.end());
  } else if (explicit_step) {
    steps.push_back(PivotStep::RobotStep(0.05, 0.0));
  }
  std::string why;
  EXPECT_TRUE(c.LoadPlan(box, FloorPose{box_x, 0.0, 0.0}, steps, &why)) << why;
  testing::KinematicPlant plant(m);
  plant.hand_vertical_load = hand_load;
  plant.floor_holds_box = scene.floor_holds_box;
  plant.left_pad_stiffness = scene.left_pad_stiffness;
  ControllerOutputs out;
  RunStats r;
  int manip_n = 0;
  c.Start();
  pivot_geometry::BoxPose3 box_pose = pivot_geometry::BoxPose3::FromFloor(FloorPose{box_x, 0, 0});
  for (int i = 0; i < max_ticks; ++i) {
    ControllerInputs in = plant.Sense(c, box, box_pose, o.grasp_height);
    in.base_pose.translation().y() += scene.base_sway_m * std::sin(2.0 * M_PI * i * 0.005 / 0.55);
    if (scene.force_noise_std > 0.0) {
      Vector6d nr, nl;
      for (int k = 0; k < 6; ++k) {
        nr[k] = noise(rng);
        nl[k] = noise(rng);
      }
      avg_r.Add(in.wrench_right + nr);
      avg_l.Add(in.wrench_left + nl);
      in.wrench_right = avg_r.Mean();
      in.wrench_left = avg_l.Mean();
    }
    // Leg odometry from joints + orientation reproduces the base pose (feet on their footholds).
    const Eigen::Isometry3d est =
        c.EstimateBasePose(in.q_measured, Eigen::Quaterniond(in.base_pose.linear()));
    r.max_odometry_error = std::max(r.max_odometry_error, (est.translation() - in.base_pose.translation()).norm());
    in.object_estimate = scene.estimate;
    if (i < scene.estimate_misfit_ticks) in.object_estimate.residual_rms = 10.0;
    c.Update(in, &out);
    plant.Apply(c, out);
    box_pose = out.box_planned;
    if (i == 0) {
      r.rf0 = c.ik().FramePose(c.ik().right_foot_frame()).translation();
      r.lf0 = c.ik().FramePose(c.ik().left_foot_frame()).translation();
    }
    if (r.phases.empty() || r.phases.back() != out.phase) r.phases.push_back(out.phase);
    for (int j = 0; j < robot_model::kNumJoints; ++j) {
      if (!(out.q_command[j] >= m.lower_limits()[j] - 1e-12 && out.q_command[j] <= m.upper_limits()[j] + 1e-12))
        r.joints_in_limits = false;
    }
    if (out.phase == Phase::kManipulate) {
      if (r.grasp_done_t < 0.0) r.grasp_done_t = i * 0.005;
      r.min_manip_force = std::min({r.min_manip_force, out.right_force, out.left_force});
      r.max_manip_force = std::max({r.max_manip_force, out.right_force, out.left_force});
      r.mean_manip_force += 0.5 * (out.right_force + out.left_force);
      r.max_load_desired = std::max(r.max_load_desired, out.vertical_load_desired);
      ++manip_n;
      r.max_hand_error_manip = std::max({r.max_hand_error_manip, out.right_hand_error, out.left_hand_error});
      r.waist_offset_y.push_back(out.waist_offset.y());
      const double rot = std::max(out.right_hand_rotation_error, out.left_hand_rotation_error);
      if (r.rotation_error_at_grasp < 0.0) r.rotation_error_at_grasp = rot;
      r.max_rotation_error_manip = std::max(r.max_rotation_error_manip, rot);
      // p_s error once the balance loop has had a moment after the grasp (0.5 s).
      if (out.sequence_time > 0.5) r.max_ps_error = std::max(r.max_ps_error, (out.p_s - out.p_s_desired).norm());
    }
    if (out.phase == Phase::kRelease && r.t_release < 0.0) {
      r.t_release = i * 0.005;
      r.release_message = out.message;
    }
    if (out.phase == Phase::kStep) {
      r.t_last_step = i * 0.005;
      r.max_hand_error_step = std::max({r.max_hand_error_step, out.right_hand_error, out.left_hand_error});
      r.min_com_margin_step = std::min(r.min_com_margin_step, out.com_margin);
    }
    r.max_abs_waist_offset_x = std::max(r.max_abs_waist_offset_x, std::abs(out.waist_offset.x()));
    r.t_final = i * 0.005;
    if (out.phase == Phase::kDone || out.phase == Phase::kFault) break;
  }
  if (manip_n > 0) r.mean_manip_force /= manip_n;
  r.steps_done = out.steps_done;
  r.final_phase = out.phase;
  if (out.phase == Phase::kFault) std::printf("fault: %s\n", out.message);
  r.final_message = out.message;
  r.final_mass_used = out.box_mass_used;
  r.estimate_mass_used = out.estimate_mass_used;
  r.estimate_grasp_used = out.estimate_grasp_used;
  r.box_measured_valid = out.box_measured_valid;
  r.box_measured = out.box_measured;
  r.box_planned = out.box_planned;
  r.rf1 = c.ik().FramePose(c.ik().right_foot_frame()).translation();
  r.lf1 = c.ik().FramePose(c.ik().left_foot_frame()).translation();
  return r;
}

TEST(PivotController, PaperTable2SequenceThenAStepPairClosedLoop) {
  const RunStats r = RunPaperScene(0.38, 10.0);
  std::printf("grasp settled at %.2f s; manip force min %.1f mean %.1f max %.1f N; max p_s error "
              "%.2f mm; hand error manip %.2f mm, step %.2f mm; CoM margin while stepping %.1f mm; "
              "waist offset %.1f mm\n", r.grasp_done_t, r.min_manip_force, r.mean_manip_force,
              r.max_manip_force, 1e3 * r.max_ps_error, 1e3 * r.max_hand_error_manip,
              1e3 * r.max_hand_error_step, 1e3 * r.min_com_margin_step, 1e3 * r.max_abs_waist_offset_x);
  ASSERT_EQ(r.final_phase, Phase::kDone);
  // Start() was called before the first Update, so kIdle is left at once.
  const std::vector<Phase> expected = {Phase::kApproach, Phase::kGrasp,
                                       Phase::kManipulate, Phase::kStep, Phase::kManipulate,
                                       Phase::kRelease, Phase::kDone};
  for (Phase p : r.phases) std::printf("%s ", PhaseName(p));
  std::printf("\n");
  ASSERT_EQ(r.phases.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(r.phases[i], expected[i]) << i;
  EXPECT_LT(r.grasp_done_t, 2.5);          // 1 s approach, then the squeeze settles
  EXPECT_GT(r.min_manip_force, 10.0);      // never below 10 N while manipulating
  EXPECT_NEAR(r.mean_manip_force, 25.0, 3.0);
  EXPECT_LT(r.max_ps_error, 0.01);         // p_s held at the support centre
  EXPECT_LT(r.max_hand_error_manip, 0.005);
  EXPECT_LT(r.max_hand_error_step, 0.005); // hands held on the box while stepping
  // The pads' orientation: on target once grasped; off by the arms' reach limit in the sideways
  // inclines (README "Known limits": 12.7 deg in the Bullet scene), bounded here so that it
  // does not grow unnoticed.
  std::printf("pad rotation vs target: %.2f deg at the first manipulation tick, %.2f deg at most\n",
              r.rotation_error_at_grasp * 180 / M_PI, r.max_rotation_error_manip * 180 / M_PI);
  EXPECT_LT(r.rotation_error_at_grasp, 0.02);
  EXPECT_LT(r.max_rotation_error_manip, 0.3);
  EXPECT_GT(r.min_com_margin_step, 0.01);
  EXPECT_GT(r.max_abs_waist_offset_x, 0.003);  // the hand loads did require a waist shift
  EXPECT_EQ(r.steps_done, 1);
  EXPECT_NEAR(r.rf1.x() - r.rf0.x(), 0.05, 1e-3);
  EXPECT_NEAR(r.lf1.x() - r.lf0.x(), 0.05, 1e-3);
  EXPECT_TRUE(r.joints_in_limits);
  EXPECT_LT(r.max_odometry_error, 5e-4);  // leg odometry vs the plant's true base
}

// The measured CoM swinging sideways with the robot's rocking (here the measured waist, +-2 cm
// at 0.55 s) must not drive the sideways waist law: on the reference CoM its offset stays
// where the hand forces put it without the swing; on the measured CoM it chases the swing.
TEST(PivotController, TheSidewaysWaistLawDoesNotChaseTheRobotsRocking) {
  // Largest difference of the sideways waist offset between a run with the swing and one without.
  auto chase = [](bool on_reference) {
    Scene still, sway;
    still.balance_lateral_on_reference_com = sway.balance_lateral_on_reference_com = on_reference;
    sway.base_sway_m = 0.02;
    const RunStats a = RunPaperScene(0.38, 10.0, true, 6000, still);
    const RunStats b = RunPaperScene(0.38, 10.0, true, 6000, sway);
    EXPECT_EQ(b.final_phase, Phase::kDone) << b.final_message;
    double d = 0.0;
    for (std::size_t i = 0; i < std::min(a.waist_offset_y.size(), b.waist_offset_y.size()); ++i)
      d = std::max(d, std::abs(a.waist_offset_y[i] - b.waist_offset_y[i]));
    return d;
  };
  const double on = chase(true), off = chase(false);
  std::printf("sideways waist offset moved by the swing: reference CoM %.2f mm, measured CoM %.2f mm\n",
              1e3 * on, 1e3 * off);
  EXPECT_GT(off, 0.005);
  EXPECT_LT(on, 0.001);
}

TEST(PivotController, ReleasesOnlyOnceTheFloorCarriesTheBox) {
  // The kinematic plant's hands carry a prescribed load to the end. 10 N is above the rest
  // tolerance (0.15 x 3 kg x g = 4.4 N): the hands hold for max_rest_wait, then let go and say
  // the box was not resting. 2 N is within it: they let go once the low-passed load has stayed
  // there for rest_settle_time.
  const ControllerOptions o;
  const RunStats held = RunPaperScene(0.38, 10.0);
  ASSERT_EQ(held.final_phase, Phase::kDone);
  EXPECT_NEAR(held.t_release - held.t_last_step, o.max_rest_wait, 0.011);
  EXPECT_NE(held.release_message.find("not resting"), std::string::npos) << held.release_message;
  const RunStats rested = RunPaperScene(0.38, 2.0);
  ASSERT_EQ(rested.final_phase, Phase::kDone);
  EXPECT_LT(rested.t_release - rested.t_last_step, o.rest_settle_time + 0.1);
  EXPECT_GE(rested.t_release - rested.t_last_step, o.rest_settle_time);
  EXPECT_EQ(rested.release_message.find("not resting"), std::string::npos) << rested.release_message;
}

// The next plan of a goal runs on a fresh controller given the previous one's waist height
// target, which ends a cycle a few centimetres above the waist: the target comes down to the
// waist's height along the approach's minimum-jerk profile, not at once; Reset() forgets it.
TEST(PivotController, TakesOverTheWaistHeightTargetAlongTheApproach) {
  const auto& m = testing::TheModel();
  const ControllerOptions o;
  PivotController c(m, o);
  const BoxGeometry box(0.2, 0.35, 1.2);
  std::string why;
  ASSERT_TRUE(c.LoadPlan(box, FloorPose{0.38, 0.0, 0.0}, pivot_geometry::PaperTable2Sequence(), &why)) << why;
  testing::KinematicPlant plant(m);
  const double stand = plant.Sense(c, box, pivot_geometry::BoxPose3::FromFloor(FloorPose{0.38, 0, 0}), 0.62)
                           .base_pose.translation().z();
  Eigen::Isometry3d right_sole, left_sole;
  c.Stance(&right_sole, &left_sole);
  c.SetStance(right_sole, left_sole, stand + 0.04);
  c.Start();
  ControllerOutputs out;
  const auto box_pose = pivot_geometry::BoxPose3::FromFloor(FloorPose{0.38, 0, 0});
  double prev = NAN, max_change = 0.0, first = NAN, at_end = NAN;
  for (int i = 0; i < 260; ++i) {
    ControllerInputs in = plant.Sense(c, box, box_pose, o.grasp_height);
    c.Update(in, &out);
    plant.Apply(c, out);
    const double z = c.WaistHeightTarget();
    if (i == 0) first = z;
    if (!std::isnan(prev)) max_change = std::max(max_change, std::abs(z - prev));
    prev = z;
    if (out.phase == Phase::kApproach) at_end = z;
  }
  EXPECT_NEAR(first, stand + 0.04, 1e-3) << "the previous controller's target at the start";
  EXPECT_NEAR(at_end, stand, 1e-3) << "the waist's own height by the approach's end";
  // Minimum jerk over approach_duration: at most 1.875 x 4 cm / 200 cycles = 0.375 mm a cycle.
  EXPECT_LT(max_change, 0.04 * 1.9 * o.dt / o.approach_duration) << "a jump in the waist height target";
  EXPECT_GT(max_change, 0.0);
  // Reset: the next initialisation starts from the waist as it stands.
  c.Reset();
  const ControllerInputs in = plant.Sense(c, box, box_pose, o.grasp_height);
  c.Update(in, &out);
  EXPECT_NEAR(c.WaistHeightTarget(), in.base_pose.translation().z(), 1e-6);
}

// ControllerOptions::head_pitch (here the head tilted back) is taken from the approach on, at the
// IK's head_pitch_rate, and held; before the plan starts the head stays where it stood.
TEST(PivotController, TiltsTheHeadBackFromTheApproachOn) {
  const auto& m = testing::TheModel();
  ControllerOptions o;
  o.head_pitch = -0.5;
  o.touchdown_load_fraction = 0.0;  // the kinematic plant carries no load (as RunPaperScene)
  PivotController c(m, o);
  const BoxGeometry box(0.2, 0.35, 1.2);
  std::string why;
  ASSERT_TRUE(c.LoadPlan(box, FloorPose{0.38, 0.0, 0.0}, pivot_geometry::PaperTable2Sequence(), &why)) << why;
  testing::KinematicPlant plant(m);
  const auto box_pose = pivot_geometry::BoxPose3::FromFloor(FloorPose{0.38, 0, 0});
  const int hp = m.JointIndex("hp");
  ControllerOutputs out;
  for (int i = 0; i < 20; ++i) {
    c.Update(plant.Sense(c, box, box_pose, o.grasp_height), &out);
    plant.Apply(c, out);
  }
  EXPECT_EQ(out.q_command[hp], 0.0) << "idle: the head where it stood";
  c.Start();
  double prev = out.q_command[hp], max_change = 0.0;
  for (int i = 0; i < 600; ++i) {  // 3 s: approach, grasp, the first incline
    c.Update(plant.Sense(c, box, box_pose, o.grasp_height), &out);
    plant.Apply(c, out);
    max_change = std::max(max_change, std::abs(out.q_command[hp] - prev));
    prev = out.q_command[hp];
  }
  ASSERT_NE(out.phase, Phase::kFault) << out.message;
  EXPECT_NEAR(out.q_command[hp], o.head_pitch, 1e-9);
  EXPECT_LE(max_change, o.ik.head_pitch_rate * o.dt + 1e-12) << "faster than head_pitch_rate";
  EXPECT_TRUE(std::isnan(ControllerOptions().head_pitch)) << "the default keeps the neck as it stands";
  ControllerOptions bad;
  bad.head_pitch = INFINITY;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("head_pitch"), std::string::npos) << why;
}

TEST(PivotController, GraspSettlesOnABoxTheSqueezeDoesNotMove) {
  // The floor holds the box (each pad presses by its own compression): the right hand's
  // impedance law brings its force to f_xd, but the position-controlled left hand's press depth
  // alone gives 2500 N/m x 5 mm = 12.5 N, touching, yet 12.5 N short of f_xd. A clean-clone
  // goal run faulted that way (left 14-17 N against 25 N for the whole grasp_timeout): the
  // left hand's trim then ran only until it touched. It now also runs once the squeeze has had
  // grasp_trim_delay to settle, so the grasp settles and the plan runs to its end.
  const ControllerOptions o;
  Scene scene;
  scene.floor_holds_box = true;
  const RunStats r = RunPaperScene(0.38, 0.0, true, 6000, scene);
  EXPECT_EQ(r.final_phase, Phase::kDone) << r.final_message;
  ASSERT_GE(r.grasp_done_t, 0.0);
  EXPECT_LT(r.grasp_done_t, o.approach_duration + o.grasp_trim_delay + 1.5);
  EXPECT_GT(r.min_manip_force, o.impedance.desired_force - 2.0 * o.grasp_force_tolerance);
}

TEST(PivotController, GraspSettlesWhenTheLeftTrimEndsShortOfFxd) {
  // A clean-clone goal run faulted with the left hand at 20-21 N and its trim at max_left_trim,
  // the right at f_xd (25 N), for the whole grasp_timeout: the box, held by the floor, had
  // slid towards the right hand as the left pressed. Here a soft left pad (1400 N/m) gives at
  // most 1400 x (5 + 10) mm = 21 N. With both forces required within 3 N of f_xd it faulted;
  // from grasp_relaxed_after on the mean (23 N) within 3 N and a 4 N difference settle, and the
  // plan runs to its end.
  const ControllerOptions o;
  Scene scene;
  scene.floor_holds_box = true;
  scene.left_pad_stiffness = 1400.0;
  ASSERT_LT(scene.left_pad_stiffness * (o.left_press_depth + o.max_left_trim),
            o.impedance.desired_force - o.grasp_force_tolerance);
  const RunStats r = RunPaperScene(0.38, 0.0, true, 6000, scene);
  EXPECT_EQ(r.final_phase, Phase::kDone) << r.final_message;
  ASSERT_GE(r.grasp_done_t, o.approach_duration + o.grasp_relaxed_after);
  EXPECT_GT(r.min_manip_force, o.min_manipulation_force);
}

// DESIGN §6: the controller runs on the estimated mass and grasp points where the estimator
// determines them, on the plan's nominal values before that or when the estimate fails a gate.
TEST(PivotController, UsesTheObjectEstimateWhereItIsObservableAndFits) {
  const ControllerOptions o;  // box_mass 3 kg
  Scene nominal_scene;
  const RunStats nominal = RunPaperScene(0.38, 10.0, true, 6000, nominal_scene);
  ASSERT_EQ(nominal.final_phase, Phase::kDone) << nominal.final_message;
  EXPECT_FALSE(nominal.estimate_mass_used);
  EXPECT_FALSE(nominal.estimate_grasp_used);
  EXPECT_DOUBLE_EQ(nominal.final_mass_used, o.box_mass);
  // The load the plan asks of the hands is at most the box's weight (W r_c / r_g, clamped).
  EXPECT_LE(nominal.max_load_desired, o.box_mass * o.gravity + 1e-9);
  EXPECT_GT(nominal.max_load_desired, 0.5 * o.box_mass * o.gravity);

  // 3.6 kg estimated, and both contact points 1 cm further along the box's +x than nominal.
  Scene est_scene;
  est_scene.estimate.valid = true;
  est_scene.estimate.residual_rms = 1.0;
  est_scene.estimate.mass_observable = true;
  est_scene.estimate.mass = 3.6;
  est_scene.estimate.grasp_observable = {true, true};
  est_scene.estimate.grasp_position = {Eigen::Vector3d(0.01, 0.0, 0.0), Eigen::Vector3d(0.01, 0.0, 0.0)};
  const RunStats est = RunPaperScene(0.38, 10.0, true, 6000, est_scene);
  ASSERT_EQ(est.final_phase, Phase::kDone) << est.final_message;
  EXPECT_TRUE(est.estimate_mass_used);
  EXPECT_TRUE(est.estimate_grasp_used);
  EXPECT_DOUBLE_EQ(est.final_mass_used, 3.6);
  EXPECT_NEAR(est.max_load_desired / nominal.max_load_desired, 3.6 / 3.0, 0.02);
  // The box origin is 1 cm behind the hands along its own x: the measured pose moves by it.
  ASSERT_TRUE(est.box_measured_valid && nominal.box_measured_valid);
  const Eigen::Vector3d shift = est.box_measured.translation - nominal.box_measured.translation;
  const Eigen::Vector3d box_x = nominal.box_measured.rotation.col(0);
  EXPECT_NEAR(shift.dot(box_x), -0.01, 5e-4) << shift.transpose();

  // A model that does not fit (residual RMS above the gate), an unobservable part or a gross
  // value: the nominal values stand.
  Scene misfit = est_scene;
  misfit.estimate.residual_rms = o.estimate_max_residual_rms + 0.5;
  const RunStats m = RunPaperScene(0.38, 10.0, true, 6000, misfit);
  EXPECT_FALSE(m.estimate_mass_used);
  EXPECT_FALSE(m.estimate_grasp_used);
  EXPECT_DOUBLE_EQ(m.final_mass_used, o.box_mass);
  // One misfit earlier in the plan is enough: it stays in the estimate's marginal prior.
  Scene once = est_scene;
  once.estimate_misfit_ticks = 400;
  const RunStats m1 = RunPaperScene(0.38, 10.0, true, 6000, once);
  EXPECT_FALSE(m1.estimate_mass_used);
  EXPECT_FALSE(m1.estimate_grasp_used);
  Scene partial = est_scene;
  partial.estimate.grasp_observable = {true, false};
  partial.estimate.mass = 9.0;  // 3x the plan's
  const RunStats p = RunPaperScene(0.38, 10.0, true, 6000, partial);
  EXPECT_FALSE(p.estimate_mass_used);
  EXPECT_FALSE(p.estimate_grasp_used);
  EXPECT_NEAR((p.box_measured.translation - nominal.box_measured.translation).norm(), 0.0, 1e-9);
}

TEST(PivotController, FaultsWhenTheHandsLoadIsFarOffThePlan) {
  // 50 N in each hand from the first manipulation step on: 100 N against at most the box's
  // weight (29.4 N) wanted, more than load_error_fault (2) weights off, so the controller
  // faults after load_error_fault_time instead of pivoting a box it does not hold as planned.
  const ControllerOptions o;
  const RunStats r = RunPaperScene(0.38, 50.0);
  ASSERT_EQ(r.final_phase, Phase::kFault);
  EXPECT_NE(r.final_message.find("vertical load"), std::string::npos) << r.final_message;
  EXPECT_GE(r.grasp_done_t, 0.0);
  EXPECT_EQ(r.steps_done, 0);
}

TEST(PivotController, FaultsWhenTheBoxTouchesDownMidRotation) {
  // 5 N in each hand: 10 N of lift where the rotation on near_right needs about the box's weight
  // (29.4 N), below touchdown_load_fraction (0.5) of it, as when a corner of the box caught on
  // the floor carries it. The inclines blend their load in and out, so the first rotation is
  // where it faults: after the first incline (1 s) and within touchdown_fault_time of that.
  Scene scene;
  scene.touchdown_check = true;
  const RunStats r = RunPaperScene(0.38, 5.0, true, 6000, scene);
  ASSERT_EQ(r.final_phase, Phase::kFault);
  EXPECT_NE(r.final_message.find("mid-rotation"), std::string::npos) << r.final_message;
  EXPECT_EQ(r.steps_done, 0);
  // Grasp ~1.5-2.5 s, first incline 1 s, then the rotation: the fault comes early in it.
  EXPECT_GT(r.t_final, r.grasp_done_t + 1.0);
  EXPECT_LT(r.t_final, r.grasp_done_t + 1.3);
  // 10 N in each hand (20 N, above the fraction) runs Table 2 and the step to the end.
  const RunStats held = RunPaperScene(0.38, 10.0, true, 6000, scene);
  EXPECT_EQ(held.final_phase, Phase::kDone) << held.final_message;
}

TEST(PivotController, StepsOnItsOwnWhenTheBoxMovedMoreThanD) {
  // Table 2 alone: the first primitive moves the box 0.042 m (< D, no step); after the second it
  // has moved 0.0906 m (> D = 0.05 m), so the robot steps that far before releasing.
  const RunStats r = RunPaperScene(0.38, 10.0, /*explicit_step=*/false);
  ASSERT_EQ(r.final_phase, Phase::kDone);
  EXPECT_EQ(r.steps_done, 1);
  EXPECT_NEAR(r.rf1.x() - r.rf0.x(), 0.0905856, 1e-3);
  EXPECT_NEAR(r.lf1.x() - r.lf0.x(), 0.0905856, 1e-3);
  EXPECT_LT(r.max_hand_error_step, 0.005);
  EXPECT_GT(r.min_com_margin_step, 0.01);
}

TEST(PivotController, PlanStepsLeadWhereThePlanSaysEvenAfterAFollowStep) {
  // The box starts 0.06 m further than follow_distance: after the first primitive (+0.042 m) it
  // is 0.10 m ahead of the wanted stance (> D), so the robot follows it on its own. The plan's
  // explicit step (0.12 m from the stance it began at) is then what is left of that: 0.02 m, not
  // another 0.12 m (which would put the shanks on the box).
  Scene scene;
  scene.steps_after = {PivotStep::RobotStep(0.12, 0.0)};
  const RunStats r = RunPaperScene(0.44, 10.0, true, 8000, scene);
  ASSERT_EQ(r.final_phase, Phase::kDone);
  EXPECT_EQ(r.steps_done, 2);
  EXPECT_NEAR(r.rf1.x() - r.rf0.x(), 0.12, 1e-3);
  EXPECT_NEAR(r.lf1.x() - r.lf0.x(), 0.12, 1e-3);
}

// A plan step wider than max_plan_step_lateral towards the side of the foot that swings first
// (the left) is walked as two pairs with a pause between them, one item in steps_done; the same
// step to the right (the first swing narrows the stance) is one pair.
TEST(PivotController, WideLeftPlanStepIsWalkedAsTwoPairs) {
  for (const double lateral : {0.10, -0.10}) {
    SCOPED_TRACE(::testing::Message() << "lateral " << lateral);
    Scene scene;
    scene.steps_after = {PivotStep::RobotStep(0.05, 2.0, lateral)};
    const RunStats r = RunPaperScene(0.38, 10.0, true, 9000, scene);
    ASSERT_EQ(r.final_phase, Phase::kDone) << r.final_message;
    EXPECT_EQ(r.steps_done, 1);
    const auto pairs = std::count(r.phases.begin(), r.phases.end(), Phase::kStep);
    EXPECT_EQ(pairs, lateral > 0.0 ? 2 : 1);
    EXPECT_NEAR(r.rf1.y() - r.rf0.y(), lateral, 2e-3);
    EXPECT_NEAR(r.lf1.y() - r.lf0.y(), lateral, 2e-3);
    // Sideways steps this wide load the arms more than the paper's 50 mm forward one (5 mm).
    EXPECT_LT(r.max_hand_error_step, 0.008);
    std::printf("lateral %+.2f m: %ld pair(s), hand error while stepping %.2f mm\n", lateral,
                static_cast<long>(pairs), 1e3 * r.max_hand_error_step);
  }
}

TEST(PivotController, NoStepGoesNearerTheBoxThanTheClearance) {
  // Two 0.1 m steps after Table 2 would leave the mid-feet 0.27 m behind the box centre, 0.17 m
  // from its near side; the second is cut so that 0.22 m (min_box_clearance) remain.
  Scene scene;
  scene.steps_after = {PivotStep::RobotStep(0.1, 0.0), PivotStep::RobotStep(0.1, 0.0)};
  const RunStats r = RunPaperScene(0.38, 10.0, true, 8000, scene);
  ASSERT_EQ(r.final_phase, Phase::kDone);
  EXPECT_EQ(r.steps_done, 2);
  const double box_near_side = 0.38 + 0.0905856 - 0.1;
  const double mid_x = 0.5 * (r.rf1.x() + r.lf1.x());
  // The cut uses the box pose the hands measure (the pads' compression shifts it by mm).
  EXPECT_GT(box_near_side - mid_x, ControllerOptions().min_box_clearance - 1e-3);
  EXPECT_LT(box_near_side - mid_x, ControllerOptions().min_box_clearance + 0.01);
}

TEST(PivotController, OtherBoxAndGraspHeightWithNoisyAveragedForces) {
  // A wider, lower box (0.25 x 0.42 x 1.0 m), grasped at 0.55 m, with 1 N force noise per axis
  // through the 20-sample average: the same bounds as the paper scene.
  Scene scene;
  scene.box = BoxGeometry(0.25, 0.42, 1.0);
  scene.grasp_height = 0.55;
  scene.force_noise_std = 1.0;
  const RunStats r = RunPaperScene(0.40, 10.0, true, 6000, scene);
  std::printf("other box: grasp %.2f s, force min %.1f mean %.1f max %.1f N, p_s %.2f mm, hands "
              "%.2f / %.2f mm\n", r.grasp_done_t, r.min_manip_force, r.mean_manip_force,
              r.max_manip_force, 1e3 * r.max_ps_error, 1e3 * r.max_hand_error_manip,
              1e3 * r.max_hand_error_step);
  ASSERT_EQ(r.final_phase, Phase::kDone);
  EXPECT_LT(r.grasp_done_t, 2.5);
  EXPECT_GT(r.min_manip_force, 10.0);
  EXPECT_NEAR(r.mean_manip_force, 25.0, 3.0);
  EXPECT_LT(r.max_ps_error, 0.01);
  EXPECT_LT(r.max_hand_error_manip, 0.005);
  EXPECT_LT(r.max_hand_error_step, 0.005);
  EXPECT_GT(r.min_com_margin_step, 0.01);
  // The wider box moves 0.0501 m forward in the first primitive (just over D): an automatic
  // step, then the plan's own step.
  EXPECT_EQ(r.steps_done, 2);
  EXPECT_TRUE(r.joints_in_limits);
}

TEST(PivotController, NonFiniteInputFaultsAndHoldsTheLastCommand) {
  const auto& m = testing::TheModel();
  PivotController c(m, ControllerOptions());
  const BoxGeometry box(0.2, 0.35, 1.2);
  std::string why;
  ASSERT_TRUE(c.LoadPlan(box, FloorPose{0.38, 0, 0}, pivot_geometry::PaperTable2Sequence(), &why));
  testing::KinematicPlant plant(m);
  ControllerOutputs out;
  c.Start();
  const auto bp = pivot_geometry::BoxPose3::FromFloor(FloorPose{0.38, 0, 0});
  for (int i = 0; i < 100; ++i) {
    c.Update(plant.Sense(c, box, bp, 0.62), &out);
    plant.Apply(c, out);
  }
  ASSERT_EQ(out.phase, Phase::kApproach);
  const robot_model::JointVector held = out.q_command;
  ControllerInputs bad = plant.Sense(c, box, bp, 0.62);
  bad.wrench_right[1] = std::numeric_limits<double>::quiet_NaN();
  c.Update(bad, &out);
  EXPECT_EQ(out.phase, Phase::kFault);
  EXPECT_NE(std::string(out.message).find("non-finite"), std::string::npos);
  EXPECT_EQ(out.q_command, held);
  // Stays in the safe hold with good inputs too, until Reset.
  c.Update(plant.Sense(c, box, bp, 0.62), &out);
  EXPECT_EQ(out.phase, Phase::kFault);
  EXPECT_EQ(out.q_command, held);
  // A new plan is accepted in kFault; Reset returns to idle.
  EXPECT_TRUE(c.LoadPlan(box, FloorPose{0.38, 0, 0}, pivot_geometry::PaperTable2Sequence(), &why));
  c.Reset();
  c.Update(plant.Sense(c, box, bp, 0.62), &out);
  EXPECT_EQ(out.phase, Phase::kIdle);
}

TEST(PivotController, StaleOrJumpingStateFaults) {
  const auto& m = testing::TheModel();
  const BoxGeometry box(0.2, 0.35, 1.2);
  const auto bp = pivot_geometry::BoxPose3::FromFloor(FloorPose{0.38, 0, 0});
  for (double jump : {0.0, 0.2}) {
    PivotController c(m, ControllerOptions());
    std::string why;
    ASSERT_TRUE(c.LoadPlan(box, FloorPose{0.38, 0, 0}, pivot_geometry::PaperTable2Sequence(), &why));
    testing::KinematicPlant plant(m);
    ControllerOutputs out;
    c.Start();
    for (int i = 0; i < 10; ++i) {
      c.Update(plant.Sense(c, box, bp, 0.62), &out);
      plant.Apply(c, out);
    }
    ASSERT_EQ(out.phase, Phase::kApproach);
    ControllerInputs in = plant.Sense(c, box, bp, 0.62);
    in.t = jump == 0.0 ? in.t - 0.005 : in.t + jump;  // repeated stamp / 200 ms gap
    c.Update(in, &out);
    EXPECT_EQ(out.phase, Phase::kFault) << jump;
    EXPECT_NE(std::string(out.message).find("state stream"), std::string::npos);
  }
}

TEST(PivotController, RefusesBadPlansAndOptions) {
  const auto& m = testing::TheModel();
  PivotController c(m, ControllerOptions());
  const BoxGeometry box(0.2, 0.35, 1.2);
  std::string why;
  std::vector<PivotStep> steps = pivot_geometry::PaperTable2Sequence();
  steps[1].angle_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(c.LoadPlan(box, FloorPose{0.38, 0, 0}, steps, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_FALSE(c.has_plan());
  steps = pivot_geometry::PaperTable2Sequence();
  steps.push_back(PivotStep::RobotStep(0.5, 0.0));  // beyond max_step_length
  EXPECT_FALSE(c.LoadPlan(box, FloorPose{0.38, 0, 0}, steps, &why));
  EXPECT_NE(why.find("step 6"), std::string::npos) << why;
  // Angles beyond the arms' reach: a 60 deg rotation swings the far hand out of reach.
  steps = {PivotStep::Incline(pivot_geometry::Vertex::kNearRight, pivot_geometry::PaperInclineAxis(pivot_geometry::Vertex::kNearRight), 5.0 * M_PI / 180, 1.0),
           PivotStep::Rotate(pivot_geometry::Vertex::kNearRight, -60.0 * M_PI / 180, 3.0),
           PivotStep::Incline(pivot_geometry::Vertex::kNearRight, pivot_geometry::PaperInclineAxis(pivot_geometry::Vertex::kNearRight), -5.0 * M_PI / 180, 1.0)};
  EXPECT_FALSE(c.LoadPlan(box, FloorPose{0.38, 0, 0}, steps, &why));
  EXPECT_NE(why.find("reach"), std::string::npos) << why;
  // A box too far away from the start.
  EXPECT_FALSE(c.LoadPlan(box, FloorPose{0.9, 0, 0}, pivot_geometry::PaperTable2Sequence(), &why));
  EXPECT_NE(why.find("reach"), std::string::npos) << why;
  // Unknown vertex spelling (the scenario/plan parser's job, with the geometry's parser).
  pivot_geometry::Vertex v;
  EXPECT_FALSE(pivot_geometry::ParseVertex("near_middle", &v));
  const BoxGeometry low(0.2, 0.35, 0.5);  // grasp height 0.62 above the top
  EXPECT_FALSE(c.LoadPlan(low, FloorPose{0.38, 0, 0}, pivot_geometry::PaperTable2Sequence(), &why));
  // Start without a plan: stays idle.
  testing::KinematicPlant plant(m);
  ControllerOutputs out;
  c.Start();
  c.Update(plant.Sense(c, box, pivot_geometry::BoxPose3(), 0.62), &out);
  EXPECT_EQ(out.phase, Phase::kIdle);
  ControllerOptions o;
  o.impedance.dt = 0.001;  // inconsistent periods
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("dt"), std::string::npos);
  EXPECT_THROW(PivotController(m, o), std::invalid_argument);
  ControllerOptions ramps;
  ramps.load_ramp_duration = -0.1;
  EXPECT_FALSE(ramps.IsValid(&why));
  EXPECT_NE(why.find("load_ramp_duration"), std::string::npos) << why;
  ControllerOptions load_check;
  load_check.load_error_fault_time = 0.0;
  EXPECT_FALSE(load_check.IsValid(&why));
  EXPECT_NE(why.find("load_error_fault_time"), std::string::npos) << why;
}

}  // namespace
}  // namespace pivot::control
