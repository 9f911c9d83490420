// BulletBackend: HRP-2 + box + ground simulated with Bullet's Featherstone multibody (double
// precision), implementing the RobotBackend interface.
//
// Model: the robot is built from the shared URDF (sim/models/hrp2.urdf) parsed with urdfdom.
// Links joined by fixed joints are folded into their movable parent (masses, CoMs and inertias
// combined exactly; collision shapes merged into one compound per body), giving a floating base
// (`waist` and its fixed children) plus 30 revolute links in HRP-2 joint order.
//
// Time: physics at Options::physics_dt (1 ms); Advance() integrates one control period
// (kControlPeriod = 5 ms, i.e. 5 substeps). Sensor values are averaged over the substeps of the
// period (a real sensor's anti-alias filter does the same) and the sample is taken at its end.
//
// Servos: HRP-2 joints are stiff position servos; two implementations (ServoMode):
//  - motor (default, kMotor): an implicit velocity constraint per joint (ServoConstraint, the
//    law of Bullet's btMultiBodyJointMotor as a one-body row, see src/servo_constraint.h)
//    v* = v_ff + gain (q_ref - q) / dt whose impulse is bounded by the URDF effort limit * dt.
//    Stable at any stiffness, which the legs need: in stance an ankle holds up the whole 58 kg
//    inverted pendulum (far more than m g h ~ 400 N m/rad) while in swing it moves a 2 kg foot.
//    Holds the grasp posture to ~0.2 mm. Costs one solver row per joint per physics step.
//  - kHybrid: motors on the 12 leg joints, explicit PD torques tau = kp (q_ref - q) +
//    kd (v_ff - v) (clamped to the effort limit) on chest, neck and arms: ~30 % cheaper, but
//    softer arms (the grasp posture sags ~1 cm). Explicit gains must respect the fastest mode a
//    joint takes part in (gains from the distal subtree's inertia oscillated at the shoulders
//    and elbows, because a damper acting on a mode where the distal joints counter-rotate sees
//    far less inertia), so they use the apparent inertia I = 1 / (M^-1)_jj of the floating-base
//    mass matrix in the initial posture: kp = I w^2, kd = 2 zeta I w, w = 2 pi
//    servo_bandwidth_hz. (An added integral term at 20 Hz went unstable; not offered.)
// q_ref is interpolated linearly across the substeps from the previous to the new target and
// v_ff is the target's rate (what a servo amplifier's interpolator does with 200 Hz set-points).
//
// F/T sensors: a 6-axis sensor reports the wrench that the world applies, through contacts, to
// the part of the robot beyond the sensor (the foot sole plate for the ankles, the hand and its
// pad for the wrists), expressed at the sensor origin in sensor axes. It is summed from the
// solver's contact impulses (normal and both friction directions) of every contact point on the
// distal colliders, divided by dt. This is the reading of a real sensor after the usual
// compensation of the distal mass's gravity and inertia (hrpsys' force-sensor offset removal),
// so consumers can use it directly as the contact wrench.
//
// Thread-compatibility: one instance per thread. Bullet's global contact callbacks and
// thresholds are left untouched; instances share only Bullet's internal statistics counters.
// Joint limits are enforced on the command path (CommandGuard), not by limit constraints: a
// servo overpowered by a load can be pushed past a limit, as a real one can.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "pivot/sim/robot_backend.h"

namespace pivot {
namespace sim {

struct BoxOptions {
  bool enabled = true;
  // Edge lengths along the box frame's x (depth), y (width), z (height), m. Paper's box.
  std::array<double, 3> size{{0.2, 0.35, 1.2}};
  double mass = 3.0;  // kg
  // CoM offset from the box's geometric centre, box axes, m.
  std::array<double, 3> com_offset{{0.0, 0.0, 0.0}};
  // Footprint centre x, y (world, m) and yaw (rad); the bottom face rests on z = 0.
  // Default: centred 0.38 m in front of the mid-feet point, where the model's grasp posture
  // (hands at 0.62 m, 0.35 m apart) puts the pads at mid-depth of the paper's box.
  std::array<double, 3> pose{{0.38, 0.0, 0.0}};
  // Box-floor Coulomb friction coefficient.
  double friction = 0.5;
};

struct NoiseOptions {
  // Zero-mean Gaussian noise, standard deviations. Drawn from one std::mt19937_64 seeded with
  // `seed`, in a fixed order, so a seed and an input stream give a bit-identical output stream.
  std::uint64_t seed = 1;
  double force_std = 0.5;         // N, each F/T force axis
  double torque_std = 0.02;       // N m, each F/T torque axis
  double encoder_std = 1e-5;      // rad
  double joint_velocity_std = 1e-3;  // rad/s
  double joint_torque_std = 0.05;    // N m
  double gyro_std = 1e-3;         // rad/s
  double accel_std = 0.02;        // m/s^2
  double orientation_std = 1e-4;  // rad, small-angle rotation noise on the IMU orientation
};

struct BulletOptions {
  // URDF of the robot. Empty: DefaultUrdfPath().
  std::string urdf_path;

  double physics_dt = 0.001;  // s; kControlPeriod must be an integer multiple of it
  double gravity = 9.81;      // m/s^2, along -z

  // Sequential-impulse iterations per physics step (with articulated warm starting, see
  // bullet_backend.cc). About half of a step is the per-row setup (one articulated-body pass
  // per constraint row: 30 servos + 3 per contact point), the rest the iterations. On the paper
  // scene the box's final x against the 60-iteration answer is off by 7 / 3.4 / 0.6 / -1.9 mm
  // at 10 / 15 / 20 / 30 iterations; 20 is inside 1 mm of converged and keeps the backend
  // alone above RTF 5.
  int solver_iterations = 20;

  enum class ServoMode { kHybrid, kMotor };
  ServoMode servo_mode = ServoMode::kMotor;
  // kHybrid's PD servos: closed-loop bandwidth (Hz) and damping ratio.
  double servo_bandwidth_hz = 25.0;
  double servo_damping_ratio = 1.0;
  // Motor servos: fraction of the position error corrected per physics step, (0, 1]. 0.3 corrects
  // an error with a ~3 ms time constant; 1 would try to remove it in one step and rings.
  double servo_position_gain = 0.3;
  // Scales the URDF effort limits used as servo torque limits.
  double servo_torque_scale = 1.0;

  // Joint posture the servos start with (also the initial configuration). The base is placed
  // so the lower sole is on z = 0 with the mid-feet point at the world origin, base level.
  std::array<double, kNumJoints> initial_q = HalfSittingPosture();

  double foot_friction = 1.0;  // robot-floor Coulomb coefficient
  // Rubber soles: stiffness (N/m) and damping (N s/m) of one sole in flat contact. Bullet
  // applies them per contact point and a flat face contact has 4 points, so each point gets a
  // quarter. 2e6 N/m sinks a half-sitting robot by ~0.14 mm and splits its weight evenly
  // between the feet (a rigid contact leaves the split to the iterative solver's whims).
  double foot_stiffness = 2e6;
  double foot_damping = 2e4;

  // Compliant hand pads: the body carrying r_hand_contact / l_hand_contact gets a soft contact
  // with this stiffness (N/m) and damping (N s/m) of the whole pad in flat contact (split over
  // the 4 points of a face contact, as for the soles) against anything it touches. 5000 N/m gives
  // 5 mm of pad compression at the paper's 25 N grasp force, and with the paper's impedance
  // parameters (m = 10 kg, c = 300 N s/m) a well damped closed loop (zeta ~ 0.67).
  double pad_stiffness = 5000.0;
  double pad_damping = 100.0;
  // Pad-box Coulomb coefficient. 1.5 (rubber on cardboard): at the paper's 25 N squeeze the
  // pads must carry most of the box weight in shear while it stands on a vertex; at 1.0 they
  // crept by 1-2 cm over Table 2 and the box ended 2.5 cm off its planned y.
  double pad_friction = 1.5;

  // Collide every robot link with the floor and the box (true), or only feet and hands
  // (false: cheaper; the robot then cannot land on its knees when it falls).
  bool collide_all_links = true;

  // The floor. Off only for calibration runs (a free-falling robot: the DESIGN §10 "bare
  // multibody, no contacts" reference point).
  bool floor_enabled = true;

  BoxOptions box;
  NoiseOptions noise;

  // Checks every field; on failure `why` names the field and the problem.
  bool IsValid(std::string* why) const;
};

// env PIVOT_SOURCE_DIR + "/sim/models/hrp2.urdf", else the source tree this was built from.
std::string DefaultUrdfPath();

// Counters for health reporting.
struct BulletSummary {
  std::uint64_t physics_steps = 0;
  int robot_contacts = 0;      // contact points on the robot, last physics step
  int box_floor_contacts = 0;  // last physics step
};

class BulletBackend final : public RobotBackend {
 public:
  explicit BulletBackend(const BulletOptions& options);
  ~BulletBackend() override;

  const char* Name() const override { return "bullet"; }
  bool Truth(TruthSample* truth) override;

  const BulletOptions& options() const { return options_; }
  BulletSummary summary() const;

  // Index of a URDF link (any link, folded or not) for FramePose, or -1. Valid after Configure.
  int FrameIndex(const std::string& link_name) const;
  // World pose of a URDF link frame in the current simulation state. No allocation.
  Pose FramePose(int frame_index) const;

  // Robot total mass from the URDF, kg (after Configure).
  double robot_mass() const;
  // Simulated time, s.
  double time() const;

 protected:
  bool OnConfigure(JointLimitsTable* limits, std::array<double, kNumJoints>* initial,
                   std::string* error) override;
  void OnRead(RobotSample* sample) override;
  void OnTargets(const std::array<double, kNumJoints>& q) override;
  bool OnAdvance() override;

 private:
  struct Impl;
  BulletOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sim
}  // namespace pivot
