// The pivoting state machine of one pivot sequence (paper §3, Fig. 2), run at 200 Hz:
//   kIdle -> kApproach (hands to pre-grasp poses beside the box faces)
//         -> kGrasp (left hand on its face, position-controlled; right hand under the impedance
//            law eq. (2) until both averaged normal forces are within tolerance of f_xd)
//         -> kManipulate (hand targets = box pose of the predicted BoxTrajectory * grasp points,
//            the right one displaced by the impedance output along the grasp normal; waist shift
//            keeps p_s of eqs. (5)-(6) at the support centre)
//         <-> kStep (a `step` item of the sequence, or the box more than D from the robot after a
//            primitive: MomentumStepper step pair, hands held on the box)
//         -> kRelease (hands back off the faces) -> kDone (hold).
//   Any fault -> kFault: the last joint command is held (safe hold) until Reset().
//
// Real-time contract of Update(): no heap allocation, no locks, no blocking, no exceptions, bounded
// time (a fixed number of IK iterations); checked by control_alloc_test and timed by
// bench_control. LoadPlan() and the constructor allocate and must not run on the loop thread (or
// only between cycles, never concurrently with Update()).
//
// The controller keeps its own reference robot (the warm-started IK configuration, feet on the
// planned footholds) and commands its joint angles, as HRP-2's position-controlled stack does.
// The measured configuration (joints + base estimate) gives the hand positions, the CoM and the
// sensor orientation used for forces and the static balancing point.
#pragma once

#include <cmath>  // M_PI in option defaults, std::nan
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pivot/control/force_averager.h"
#include "pivot/control/impedance_grasp.h"
#include "pivot/control/momentum_stepper.h"
#include "pivot/control/phase.h"
#include "pivot/control/static_balance.h"
#include "pivot/control/support_polygon.h"
#include "pivot/control/whole_body_ik.h"
#include "pivot/pivot_geometry/pivot_motion.h"
#include "pivot/robot_model/kinematics.h"

namespace pivot::control {

struct ControllerOptions {
  ImpedanceOptions impedance;    // right hand, eqs. (1)-(2)
  BalanceOptions balance;        // waist shift
  WholeBodyIkOptions ik;
  StepperOptions stepper;
  double dt = 0.005;             // control period [s]; must equal the dt of the parts
  double gravity = 9.81;
  double grasp_height = 0.62;    // contact height above the box bottom [m] (paper §5)
  double approach_duration = 1.0;  // [s] hands from where they are to the pre-grasp poses
  double approach_gap = 0.03;      // pre-grasp distance off each face [m]
  // Neck pitch from the approach on [rad, + forward; URDF range -0.52 ... 0.79], moved at
  // WholeBodyIkOptions::head_pitch_rate; NaN (default) leaves the neck where it stands. The
  // chest leans 30-38 deg over the box in a grasp at 0.62 m, and the upright head can then touch the top of a 1.2 m box (the truth's
  // unsensed-contact figure, 25 Dec: 154 N for 1.1 s in heavy-offcentre's step, 94 N in
  // straight-carry's). -0.5 (tilted back) removes those, but over goal-lateral's noise seeds
  // 1-10 it had the wrists on the box in 6 seeds (4 upright) and one goal ABORTED (none
  // upright): the default stays upright (control README, known limits).
  double head_pitch = std::numeric_limits<double>::quiet_NaN();
  double left_press_depth = 0.005; // left hand position target into its face [m]: the pad
                                   // compression at f_xd, so both hands squeeze without the
                                   // box having to slide against floor friction
  // Slow set-point trim of the position-controlled left hand: its press depth gives way by
  // left_trim_gain * (f_left - f_xd) per second (bounded by max_left_trim). The hand stays a
  // stiff position servo at the time scale of the primitives' motion (time constant ~1/(k_pad *
  // gain) = 0.5 s with 5000 N/m pads at the default), but a box that ended a primitive a few
  // millimetres off the plan no longer stays squeezed at 35 N by the left hand. In the grasp it
  // runs while the closed hand does not touch (below min_manipulation_force), so a face a
  // little off its estimated place (the next plan of a goal starts from a measured pose) is
  // found, and again from grasp_trim_delay after the grasp began, so a hand that touches but
  // presses short of f_xd on a box the floor holds (the squeeze cannot slide it to even the two
  // forces) presses on until the grasp settles. Not before: trimming during the first squeeze
  // transient winds it up. 0 = off.
  double left_trim_gain = 8e-4;   // [m/(N s)]: time constant 1/(5000 N/m * 8e-4) = 0.25 s
  double max_left_trim = 0.01;    // [m]
  double grasp_trim_delay = 1.0;  // [s] into the grasp; grasps settle in 0.2-0.45 s (summary.json)
  // Vertical load regulation. Stiff position-controlled hands on a box that also touches the
  // floor are over-constrained: a fraction of a millimetre of vertical hand error lifts the box
  // off the floor or drives it into it, and the pads slip. Both hand targets therefore share a
  // vertical offset driven by the measured vertical load the hands carry, towards the load the
  // plan needs (0 while the box rests flat; while it stands on its vertex, the weight share of
  // a moment balance about the vertex). The offset is common-mode, so the incline itself stays
  // position-controlled.
  double box_mass = 3.0;            // nominal object mass [kg] (plan / estimator feed-forward)
  // The object estimate (ControllerInputs::object_estimate) replaces the nominal mass in the
  // load feed-forward and load checks, and the nominal grasp points in the box pose measured
  // through the hands, once the estimator reports the part observable and every estimate of
  // the plan so far had a window residual RMS of at most estimate_max_residual_rms. A model
  // that does not fit the data (e.g. a box the hands carry off its vertex: estimator README)
  // gives numbers not to be trusted, and the samples that showed it stay in the estimate
  // through its marginal prior after they left the window, so one misfit distrusts the rest of
  // the plan (in the Bullet paper scene: RMS 2.5-9 sigma in the pivots, then ~1 at rest with the
  // right grasp 28 mm off). Gross values are refused too: mass outside [1 - r, 1 + r] x
  // box_mass, a grasp point more than estimate_max_grasp_shift from the nominal one.
  bool use_object_estimate = true;
  double estimate_max_residual_rms = 2.0;  // [sigma]
  double estimate_max_mass_ratio = 0.5;    // r
  double estimate_max_grasp_shift = 0.05;  // [m]
  double estimate_max_grasp_rotation = 0.1;  // [rad]
  // The mass in use moves to a new estimate (or back to box_mass) at most this fast, so a new
  // estimate does not step the load the hands are asked for [kg/s].
  double estimate_mass_rate = 1.0;
  double vertical_load_gain = 1e-3; // offset rate per newton of load error [m/(N s)]; 0 = off
  // Feed-forward of the planned hand load into the CoM target: the waist moves by
  // -L (x_hands - p_d) / (M g) for the load L the plan will need `balance_feedforward_lead`
  // seconds ahead, so p_s stays centred while the box lifts onto its vertex or lands, instead of
  // waiting for the integral waist law (paper §4.3), which then only removes the remainder.
  bool balance_feedforward = true;
  // The sideways (y) component of the p_s the waist law regulates is taken with the reference
  // robot's CoM (the posture the controller commands) and the measured hand forces, instead of
  // the measured CoM; forward (x) stays measured. Why: the robot rocks sideways on its soles
  // (a 0.5-0.6 s period), the measured CoM swings with it, and the rate-limited integral law,
  // a quarter period behind, fed that swing until it grew and the robot fell: `./pivot demo`
  // on noise seed 3 (`pivot scenario --seed 3`) swung +-5.5 cm and faulted on the balance margin
  // 0.03 m short of the goal. With it that run succeeds and the 0.5 m goal holds on 4 of the
  // seeds 1-5 (3 without; seed 4 then lost its grasp in the last cycle); goal-lateral 2 of 5
  // either way. The reported p_s (ControllerOutputs::p_s, balance_margin) stays the measured
  // one. Both components from the reference CoM held the 0.5 m goal on all five seeds but
  // raised the paper scene's p_s error from 0.0169 to 0.0194 m and lost goal-lateral on seed 1
  // (1 of 5). Default true.
  bool balance_lateral_on_reference_com = true;
  double balance_feedforward_lead = 0.05;  // [s]
  double vertical_load_share = 1.0;   // fraction of the moment-balance load asked of the hands
  // Load transfers happen while the box is flat and the sequence clock holds: before a lift
  // from rest the hands' wanted load ramps from 0 to the carrying load over this time, after a
  // landing that leaves the box resting it ramps back to 0, and between two primitives (a
  // landing straight into the next lift) the hands keep carrying. Without it the load followed
  // the tilt, and the box's weight moved between the floor and the hands within ~30 ms when it
  // lifted onto or landed off its vertex (its contacts are stiff), which the balance
  // feed-forward, planned on the tilt, could not follow: p_s jumped by 1.1-1.7 cm at each of
  // the four transfers of Table 2. 0 = off (the load follows the planned tilt over its first
  // degree).
  double load_ramp_duration = 0.0;    // [s]
  double max_vertical_offset = 0.03;  // |offset| bound [m]
  double max_vertical_rate = 0.02;    // |offset rate| bound [m/s]
  // The grasp counts as settled when both hand forces are within grasp_force_tolerance of f_xd
  // or, from grasp_relaxed_after into the grasp on, when their mean is within it and they differ
  // by less than twice it: a box the floor held, pushed towards the right hand until the left
  // trim reached max_left_trim, faulted a clean-clone goal run with the left at 20-21 N and the
  // right at f_xd for the whole grasp_timeout. Not from the start: settling a few milliseconds
  // earlier on unequal forces changed the later course of goal runs (one of 0.1 m ended 2.2 cm
  // off instead of 2 mm), and grasps that settle at all do so in 0.2-0.45 s.
  double grasp_force_tolerance = 3.0;  // [N]
  double grasp_relaxed_after = 3.0;    // [s] into the grasp
  double grasp_settle_time = 0.1;      // settled this long before manipulating [s]
  double grasp_timeout = 6.0;          // [s] after the approach, else fault (3 s faulted
                                       // later cycles of goals whose pads took longer to find
                                       // the faces of a box measured a few mm off)
  double min_manipulation_force = 5.0; // either hand below this ... [N]
  double force_loss_time = 0.25;       // ... for this long during manipulation: fault [s]
  // The hands' measured vertical load this far off the wanted one (in box weights) for this long
  // during manipulation: fault. Passing Table 2 and goal runs stay within 1 weight (<= 30 N for
  // the 3 kg box); in a goal run whose box was caught and pulled 18 cm back the hands pressed
  // down 45-56 N against +29 N wanted for 0.35 s, and, without this check, the goal SUCCEEDED on
  // the hands' measurement while the released box toppled.
  double load_error_fault = 2.0;       // [box weights]; 0 = off
  double load_error_fault_time = 0.15; // [s]
  // A box caught on the floor mid-rotation. While it rotates on its vertex the hands carry
  // about its weight (DesiredVerticalLoad); a corner that touches down takes that load off them,
  // and, with the rotation going on, the pads then turn on the box. Measured 25 Dec on
  // goal-lateral, noise seeds 1-10: the hands' 20-sample mean lift stayed at 25-29 N (3 kg box)
  // through every rotation but two, where it fell to 2 and -6 N; in the first the pads turned
  // 0.33 rad on the box (about the line between them) within the next second, the goal
  // SUCCEEDED on the hands' measurement and the box, carried on tilted 19 deg, toppled when
  // released; in the second a balance fault followed 5 s later. So a lift below
  // touchdown_load_fraction of the plan's for touchdown_fault_time in a rotation is a fault (safe
  // hold; the gateway reports the goal ABORTED with this reason). 0 = off.
  double touchdown_load_fraction = 0.5;
  double touchdown_fault_time = 0.05;  // [s]
  double balance_fault_time = 0.2;     // p_s outside the support polygon this long: fault [s]
  // While stepping the waist's orientation is held this many times firmer than the whole-body
  // IK's waist_orientation_weight (WholeBodyTargets::waist_orientation_scale). Manipulating, the
  // weak weight lets the torso roll and pitch a few degrees so the arms reach a turned or
  // inclined box; carried into a step, the same freedom let the torso swing 7 deg in roll within
  // 0.5 s while the CoM shifted 18 cm from one sole to the other, and the robot tipped off its
  // sole (goal-lateral noise seeds 4 and 5 fell). Measured 25 Dec 2026 over noise seeds 1-10
  // with scale 1 / 5 / 8 / 10 / 12 / 30: goal-lateral met its tolerances on 5 / 8 / 9 / 8 / 7 / 8
  // of 10 seeds, the +30 deg turn in place on 3 / 1 / 8 / 7 / 8 / 1; the 0.5 m goal (seeds 1-5)
  // on 4 of 5 at scale 1, 3 at 8 and 5 at 12 (seed 1, the demo's: 10.0 / 24.8 / 4.0 mm). Only in
  // the CoM shifts of a step, not its swings (scale 8): the 0.5 m goal 5 of 5, goal-lateral 5 of
  // 10, the turn in place 8 of 10. Near 10 it is robust, away from it the chaotic turn in place
  // is not; 12 leaves the tests' seed the widest margins.
  double step_waist_orientation_scale = 12.0;
  double release_duration = 1.0;       // [s]
  // Rest check before release. Pads are compliant and the box can lag behind (or turn in) the
  // hands, so at the end of the last primitive it may still stand on an edge while the plan has
  // it flat; released there it falls back, and the pose the pads measured is wrong by
  // centimetres. So the hands hold at the end of the sequence (the vertical load regulation
  // keeps lowering them towards zero load) until the measured vertical hand load stays within
  // rest_load_fraction of the box weight for rest_settle_time, or max_rest_wait has passed.
  // The same test tells the box-pose measurement that the box is level (see ControllerOutputs).
  double rest_load_fraction = 0.15;    // of box_mass * gravity, on the low-passed load
  double rest_load_time_constant = 0.15;  // [s] of that low-pass
  double rest_settle_time = 0.2;       // [s]
  double max_rest_wait = 2.0;          // [s]; then release anyway (the message says so)
  // Paper §3 rule, made independent of where a plan began: after a primitive that leaves the
  // box resting (unless the next sequence item is an explicit step), the robot follows the box.
  // Its wanted stance: mid-feet follow_distance behind the box footprint centre along the
  // heading, the heading turned to the box yaw when they differ by more than half
  // step_trigger_yaw. It steps there (each component clamped to the stepper's limits) when the
  // box is more than D = step_trigger_distance further ahead than wanted, or more than D to a
  // side, or its yaw is more than step_trigger_yaw off the heading. The paper's case:
  // D = 0.05 m, box 0.38 m ahead.
  bool auto_step = true;
  double follow_distance = 0.38;                   // [m], (0, 1]
  // No step, planned or automatic, brings the mid-feet closer than this to the box's near side
  // (along the heading): its forward part is cut back. When the waist leans over a support foot
  // the shanks reach ~0.18 m ahead of the soles, and a shank pressing on the box turns it in the
  // grasp about the pad axis (a 0.5 m goal run kicked the box bottom 6 cm forward). Default
  // 0.22 m, [0, follow_distance); 0 disables. The paper's case keeps 0.28 m.
  double min_box_clearance = 0.22;
  // A plan step item more than this sideways towards the side of the foot that swings first
  // (StepperOptions::left_foot_first) is walked as several step pairs, each at most this wide
  // (the item's forward and turn go with the first), with step_pair_pause between them. Why: in
  // a left step of 8-10 cm with a clockwise turn, left foot first, the first swing widens the
  // stance beyond its nominal width and the swinging ankle's roll reached its -20 deg limit; the
  // IK's re-solve around it drove the stance knee at its velocity bound, the robot hopped (both
  // feet off the floor 40-60 ms) and its stance foot landed 1.3 cm off the foothold the leg
  // odometry keeps, which left the measured box pose that far off (goal-lateral, noise seeds
  // 3-5). The other way the first swing narrows the stance and the second only restores it.
  // Follow steps (auto_step) keep the stepper's bound. Default 0.07 m, (0, 0.12].
  double max_plan_step_lateral = 0.07;
  // Standing time between two pairs of such a step [s], >= 0.
  double step_pair_pause = 1.0;
  double step_trigger_yaw = 20.0 * M_PI / 180.0;   // [rad], (0, pi)
  // Deadman on the state stream: an input whose t does not advance, or advances by more than
  // this, faults (stale or lost robot state). Default 0.05 s (10 cycles). 0 disables.
  double max_input_gap = 0.05;
  // Reach check of LoadPlan: every hand point of the planned box motion (sampled every 0.05 s),
  // in the frame of the robot's mid-feet at that time (steps of the plan and the automatic D rule
  // applied), must lie within these bounds, else the plan is refused as beyond the arms' reach.
  // The defaults are where the whole-body IK still tracks the paper's box within 1.5 mm in the
  // kinematic tests (box centre up to 0.50 m ahead of mid-feet).
  double reach_forward_min = 0.20;  // [m] hand point ahead of mid-feet
  double reach_forward_max = 0.62;
  double reach_lateral_max = 0.40;  // |y| in the mid-feet frame [m]
  double reach_height_min = 0.35;   // [m]
  double reach_height_max = 1.00;
  double step_trigger_distance = 0.05;
  bool IsValid(std::string* why) const;
};

// The object estimate (pivot/estimator/object) as the controller takes it: a plain value, copied
// into each cycle's inputs. A part is used only where the estimator says the data determine it
// and the ControllerOptions estimate gates pass; otherwise the plan's nominal value stands.
struct ObjectEstimateInput {
  bool valid = false;            // an estimate of the running plan's box (else all ignored)
  double residual_rms = 0.0;     // whitened window residual RMS [sigma]
  bool mass_observable = false;
  double mass = 0.0;             // [kg]
  // Per hand (0 right, 1 left): contact point minus the nominal grasp point, box frame [m], and
  // the rotation vector of the hand's contact frame relative to its nominal grasp frame [rad].
  std::array<bool, 2> grasp_observable = {false, false};
  std::array<Eigen::Vector3d, 2> grasp_position = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> grasp_rotation = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

// Sensor inputs of one cycle.
struct ControllerInputs {
  double t = 0.0;  // mesh clock [s]
  robot_model::JointVector q_measured = robot_model::JointVector::Zero();  // 30, HRP-2 order
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();  // waist pose estimate (world)
  // 20-sample averaged wrist wrenches [fx fy fz tx ty tz] in the sensor frames (r_wrist_ft,
  // l_wrist_ft axes): what the environment exerts on the robot, hand weight already removed.
  // Only the forces are used; they act at the pad contact points.
  Vector6d wrench_right = Vector6d::Zero();
  Vector6d wrench_left = Vector6d::Zero();
  // Box pose estimate (estimator); reported against the plan, not used for targets yet.
  Eigen::Isometry3d box_estimate = Eigen::Isometry3d::Identity();
  bool box_estimate_valid = false;
  // The latest object estimate to apply (ControllerOptions::use_object_estimate).
  ObjectEstimateInput object_estimate;
};

struct ControllerOutputs {
  robot_model::JointVector q_command = robot_model::JointVector::Zero();  // 30, HRP-2 order
  Phase phase = Phase::kIdle;
  const char* message = "";         // fault reason / phase note (static string)
  int segment_index = -1;           // current BoxTrajectory segment (-1 before manipulation)
  double sequence_time = 0.0;       // trajectory clock [s] (stands still while stepping)
  int steps_done = 0;               // step pairs completed
  StepPhase step_phase = StepPhase::kIdle;
  // Forces (normal components, >= 0 when pressing) [N] and the impedance state.
  double right_force = 0.0;
  double left_force = 0.0;
  double impedance_position = 0.0;  // x_H [m]
  double vertical_load = 0.0;       // upward force the hands exert on the box (measured) [N]
  double vertical_load_desired = 0.0;  // what the plan needs now [N]
  double vertical_offset = 0.0;     // common vertical offset of both hand targets [m]
  // Balance.
  Eigen::Vector2d p_s = Eigen::Vector2d::Zero();          // static balancing point (measured)
  Eigen::Vector2d p_s_desired = Eigen::Vector2d::Zero();  // support polygon centre
  double balance_margin = 0.0;      // p_s distance inside the support polygon [m]
  double com_margin = 0.0;          // measured CoM distance inside the support polygon [m]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // measured CoM
  Eigen::Vector2d com_reference = Eigen::Vector2d::Zero();
  Eigen::Vector2d waist_offset = Eigen::Vector2d::Zero(); // balance CoM/waist shift
  Eigen::Vector3d waist_shift = Eigen::Vector3d::Zero();  // reference waist - initial waist
  // Hands: measured pad position vs target [m]; IK residual of the reference robot [m].
  double right_hand_error = 0.0;
  double left_hand_error = 0.0;
  double ik_hand_error = 0.0;
  // Measured pad orientation vs target, the angle of R_target^T R_pad [rad]. A pad turned
  // against its face tilts the box in the grasp (the faces' orientation is held only weakly by
  // the IK, WholeBodyIkOptions::hand_orientation_weight, so this is where the arms' reach
  // shows first: README "Known limits").
  double right_hand_rotation_error = 0.0;
  double left_hand_rotation_error = 0.0;
  Eigen::Vector3d right_hand_target = Eigen::Vector3d::Zero();
  Eigen::Vector3d left_hand_target = Eigen::Vector3d::Zero();
  // Box.
  pivot_geometry::BoxPose3 box_planned;
  double box_estimate_error = 0.0;  // |estimate - plan| position [m], 0 without an estimate
  // The box pose measured through the hands: from the measured pad frames (encoders + leg
  // odometry) and the nominal grasp (pads at mid-depth of the side faces, grasp_height up),
  // while both pads press on the box (grasp settled, manipulation, stepping). At release it is
  // frozen, so after kDone it is the pose where the box was set down. Invalid before the first
  // settled grasp of the plan. It does not see slip of the box in the pads.
  bool box_measured_valid = false;
  pivot_geometry::BoxPose3 box_measured;
  // Which parts of the object estimate are in use (ObjectEstimateInput) and the mass the load
  // feed-forward and the load checks run on (the estimate's, or the plan's nominal) [kg].
  bool estimate_mass_used = false;
  bool estimate_grasp_used = false;
  double box_mass_used = 0.0;
};

class PivotController {
 public:
  // Throws std::invalid_argument (reason in what()) for invalid options. The model must outlive
  // the controller. Allocates: not on the loop thread.
  PivotController(const robot_model::Model& model, const ControllerOptions& options);

  // Sets the box and the sequence (PredictSequence; allocates). Allowed in kIdle, kDone or
  // kFault (then the controller returns to kIdle at the next Reset). Returns false with a reason
  // and changes nothing for a bad plan.
  bool LoadPlan(const pivot_geometry::BoxGeometry& box, const pivot_geometry::FloorPose& initial,
                const std::vector<pivot_geometry::PivotStep>& steps, std::string* why);
  // Forgets the reference robot (re-initialised from the next measurement) and returns to kIdle
  // (the plan is kept). Not real-time only in the sense that it must not race Update().
  void Reset();
  // Begins the sequence at the next Update (kIdle with a plan -> kApproach).
  void Start() { start_requested_ = true; }
  // What a controller takes over from the one before it (the next plan of a goal is given the
  // other's Stance() and WaistHeightTarget()). Not real-time; not concurrently with Update().
  //  - The footholds (r_sole, l_sole world poses) the robot stands on before the first Update:
  //    leg odometry and LoadPlan's reach check start from them, and the world frame carries
  //    across plans. Default: half-sitting with the mid-feet point at the world origin.
  //  - The waist height target, if finite (default: none; Reset() forgets it). A controller
  //    starts with its target where the waist stands; the previous one's is ~4 cm higher at the
  //    end of a cycle (the waist is held down by the arms' reach and the CoM task), and
  //    releasing that pull at once dropped the waist 2 cm within 0.2 s: after a 20 deg turning
  //    step the robot then swayed at ~2 Hz (CoM 7.6 cm off its reference in goal-lateral's
  //    second cycle) and faulted. Given, the target goes from it to the waist's height along
  //    the approach's minimum-jerk profile.
  void SetStance(const Eigen::Isometry3d& right_sole, const Eigen::Isometry3d& left_sole,
                 double waist_height_target = std::nan(""));
  // The footholds now: the reference footholds once initialised, else the SetStance ones.
  void Stance(Eigen::Isometry3d* right_sole, Eigen::Isometry3d* left_sole) const;
  // The waist height target now: the controller's once initialised, else the SetStance one
  // (NaN: none), as Stance() does for the footholds.
  double WaistHeightTarget() const { return initialised_ ? targets_.waist_height : start_waist_height_; }

  // One 5 ms cycle. Real-time (see the file comment).
  void Update(const ControllerInputs& in, ControllerOutputs* out);

  // Leg odometry for the adapter: the waist pose from the joint encoders and the IMU orientation,
  // placing the base so that the soles in support (both, or the stance sole while stepping) sit
  // on the controller's reference footholds (before the first Update: the half-sitting footholds,
  // mid-feet at the origin). Real-time (no allocation); uses an internal workspace, so not
  // concurrently with Update.
  Eigen::Isometry3d EstimateBasePose(const robot_model::JointVector& q_joints,
                                     const Eigen::Quaterniond& imu_orientation);

  Phase phase() const { return phase_; }
  bool has_plan() const { return has_plan_; }
  const pivot_geometry::BoxTrajectory& trajectory() const { return trajectory_; }
  const WholeBodyIk& ik() const { return ik_; }
  const ControllerOptions& options() const { return options_; }

 private:
  // why: a static string of at most 95 characters (ControlStatus.message is a string<96>).
  void Fault(const char* why, ControllerOutputs* out);
  void BoxGrasps(const pivot_geometry::BoxPose3& box, double press_right, double press_left);
  // Desired upward hand load on the box at sequence time t (see ControllerOptions::box_mass).
  double DesiredVerticalLoad(double t) const;
  void UpdateVerticalOffset(double measured_load, double desired_load);
  // One cycle of holding the box at the sequence time seq_t_: vertical load regulation, left
  // press trim, impedance step of the right hand, hand targets. Returns the desired load.
  double HoldBox(double measured_load, double f_right, double f_left);
  // Segment i is an incline that lifts the box from flat / lands it flat before a step item
  // or the end of the plan (not straight into the next lift).
  bool LiftsFromRest(int i) const;
  bool LandsToRest(int i) const;
  void TrimLeftPress(double f_left);  // left_trim_ integrates the left force error
  // Takes the usable parts of the estimate (ControllerOptions::use_object_estimate) into
  // mass_used_, grasp_used_ and hand_box_used_; the nominal values elsewhere.
  void ApplyObjectEstimate(const ObjectEstimateInput& e, double dt);
  void UpdateSupport();
  bool StartStep(double forward, double lateral, double turn);
  // The follow rule of ControllerOptions::auto_step for a resting box at `box` and the robot's
  // mid-feet `mid` and `heading`: true with (forward, lateral, turn) in *step when it steps.
  bool FollowStep(const pivot_geometry::FloorPose& box, const Eigen::Vector2d& mid,
                  double heading, Eigen::Vector3d* step) const;
  // An explicit plan step: from mid-feet `mid` / `heading` to `goal` (x, y, heading: where the
  // plan's own steps lead, see step_goal_), so that follow steps taken since the plan began are
  // not walked twice; clamped to the stepper's limits, sideways to max_plan_step_lateral, and by
  // KeepBoxClearance. Returns (forward, lateral, turn) in the robot frame now.
  Eigen::Vector3d PlanStepTo(const Eigen::Vector3d& goal, const pivot_geometry::BoxGeometry& geometry,
                             const pivot_geometry::FloorPose& box, const Eigen::Vector2d& mid,
                             double heading) const;
  // PlanStepTo for plan step segment `segment` from the feet and the box as they are now.
  Eigen::Vector3d PlanStepFromHere(int segment) const;
  // Cuts the forward part of `step` so that mid-feet stays min_box_clearance behind the near
  // side of the box `geometry` at `box`.
  void KeepBoxClearance(const pivot_geometry::BoxGeometry& geometry,
                        const pivot_geometry::FloorPose& box, const Eigen::Vector2d& mid,
                        double heading, Eigen::Vector3d* step) const;

  const robot_model::Model& model_;
  ControllerOptions options_;
  WholeBodyIk ik_;
  ImpedanceGrasp impedance_;
  WaistShiftController balance_;
  MomentumStepper stepper_;
  robot_model::Data meas_;  // FK of the measured configuration
  robot_model::Data odom_;  // workspace of EstimateBasePose
  Eigen::Isometry3d stance_right_, stance_left_;  // footholds before initialisation
  double start_waist_height_ = std::nan("");       // SetStance's waist height target, if finite
  robot_model::ConfigVector q_meas_;
  int f_rwrist_, f_lwrist_;

  // Plan.
  bool has_plan_ = false;
  pivot_geometry::BoxGeometry box_{0.2, 0.35, 1.2};
  pivot_geometry::BoxTrajectory trajectory_;
  // Per segment: mid-feet (x, y) and heading after it, walked from the stance at LoadPlan with
  // the plan's explicit steps only (the plan's intent); read for kStep segments.
  std::vector<Eigen::Vector3d> step_goal_;
  Eigen::Vector3d grasp_r_box_ = Eigen::Vector3d::Zero(), grasp_l_box_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d hand_r_box_ = Eigen::Matrix3d::Identity(), hand_l_box_ = Eigen::Matrix3d::Identity();
  // The object as in use this cycle (ApplyObjectEstimate): mass, and per hand (0 right, 1 left)
  // the contact point and contact-frame rotation in the box frame.
  double mass_used_ = 3.0;
  double worst_estimate_rms_ = 0.0;  // over the plan's valid estimates so far [sigma]
  bool estimate_mass_used_ = false, estimate_grasp_used_ = false;
  Eigen::Vector3d grasp_used_[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Matrix3d hand_box_used_[2] = {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()};

  // State.
  Phase phase_ = Phase::kIdle;
  bool initialised_ = false;
  bool start_requested_ = false;
  const char* message_ = "";
  double t_phase_ = 0.0;
  double vertical_offset_ = 0.0;
  double left_trim_ = 0.0;
  bool box_measured_valid_ = false;
  pivot_geometry::BoxPose3 box_measured_;
  Eigen::Vector2d load_feedforward_ = Eigen::Vector2d::Zero();
  // Load ramps (load_ramp_duration): the share of the carrying load wanted now.
  double load_factor_ = 0.0;
  double last_t_ = 0.0;
  double seq_t_ = 0.0;
  int step_segment_ = -1;   // segment whose step is running / done
  int step_pairs_ = 0;      // step pairs walked for step_segment_ (max_plan_step_lateral)
  bool step_rest_pending_ = false;  // step_segment_ has another pair to walk
  int auto_step_after_ = -1;  // segment after which an automatic step ran
  int steps_done_ = 0;
  double settled_ = 0.0, force_low_ = 0.0, balance_bad_ = 0.0, load_bad_ = 0.0, touchdown_ = 0.0;
  double rest_time_ = 0.0, rest_wait_ = 0.0;  // rest check at the end of the sequence
  double rest_load_ = 0.0;                     // low-passed vertical hand load [N]
  WholeBodyTargets targets_;
  Eigen::Isometry3d approach_r0_, approach_l0_;  // hand poses at the approach start
  Eigen::Isometry3d release_r0_, release_l0_;
  Eigen::Vector3d waist0_ = Eigen::Vector3d::Zero();
  double waist_height_ = 0.649;       // waist height target from the approach's end on
  double waist_height_from_ = 0.649;  // ... and before it (SetStance's)
  Eigen::Vector2d com_nominal_ = Eigen::Vector2d::Zero();  // support centre (CoM target w/o forces)
  SupportPolygon support_;
  robot_model::JointVector last_command_ = robot_model::JointVector::Zero();
};

}  // namespace pivot::control
