// Robot I/O abstraction shared by every robot backend (Bullet simulation, replay, real HRP-2).
//
// The types here are plain C++ (no DDS, no Bullet): the hrp2_gateway process adapts them to the
// IDL messages of idl/robot.idl. Joint arrays are in HRP-2 order (see kJointNames).
//
// Time model: one Advance() is one control period (kControlPeriod = 5 ms). The cycle is
//   Read(&sample k)  ->  controller computes targets  ->  Write(targets k)  ->  Advance()
// so sample k is what the robot reported at the start of period k and targets k act during it.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "pivot/sim/command_guard.h"

namespace pivot {
namespace sim {

constexpr int kNumJoints = 30;
constexpr double kControlPeriod = 0.005;  // s, 200 Hz (the paper's sampling period)

// HRP-2 joint order (DESIGN §4, frames.md). Index i of every joint array is kJointNames[i].
extern const std::array<const char*, kNumJoints> kJointNames;

// Returns the index of a joint name in kJointNames, or -1.
int JointIndex(const std::string& name);

// Half-sitting posture (DESIGN §4), HRP-2 order.
std::array<double, kNumJoints> HalfSittingPosture();

// Index into RobotSample::ft / sensor names.
enum FtSensor : int { kRightWrist = 0, kLeftWrist = 1, kRightAnkle = 2, kLeftAnkle = 3 };
constexpr int kNumFtSensors = 4;
// URDF link names of the sensor frames, indexed by FtSensor.
extern const std::array<const char*, kNumFtSensors> kFtFrameNames;

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};
struct Quat {  // unit quaternion, Hamilton convention, (w, x, y, z)
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};
struct Pose {
  Vec3 position;
  Quat orientation;
};

// Heading of a frame: the rotation about world z of its x axis projected on the floor [rad].
double Yaw(const Quat& q);

// 6-axis wrench acting ON the robot, expressed at the origin and in the axes of the sensor frame.
struct Wrench {
  Vec3 force;   // N
  Vec3 torque;  // N m
};

// What the robot reports once per control period. Fixed size: no allocation.
struct RobotSample {
  std::uint64_t step = 0;  // control step k (number of Advance() calls so far)
  double stamp = 0.0;      // robot time of the sample, s (k * kControlPeriod for the simulator)
  std::array<double, kNumJoints> q{};    // joint encoders, rad
  std::array<double, kNumJoints> dq{};   // joint velocities, rad/s
  std::array<double, kNumJoints> tau{};  // joint servo torques, N m
  std::array<Wrench, kNumFtSensors> ft{};  // see FtSensor
  Quat imu_orientation;  // waist orientation in the world frame
  Vec3 imu_gyro;         // waist angular velocity, waist axes, rad/s
  Vec3 imu_accel;        // waist specific force (a - g), waist axes, m/s^2 (+9.81 z at rest)
  std::uint64_t command_rejects = 0;  // joint target vectors refused since Configure
  bool holding = false;  // the backend is holding position (SetHold, e.g. deadman or e-stop)
};

// Joint position targets for one control period, HRP-2 order, rad.
struct JointTargets {
  std::array<double, kNumJoints> q{};
};

// Simulator truth, for scoring and recording only (controllers must not read it).
struct TruthSample {
  std::uint64_t step = 0;
  double stamp = 0.0;
  Pose base;        // waist link frame in the world
  Pose box;         // box frame (centre of its bottom face) in the world
  Vec3 com;         // robot centre of mass, world
  double box_mass = 0.0;
  Vec3 box_com;     // box CoM in the box frame
  static constexpr int kMaxContacts = 8;
  int num_box_floor_contacts = 0;
  std::array<Vec3, kMaxContacts> box_floor_contacts{};  // world points
  bool fell = false;  // waist below 0.4 m or tilted more than 45 degrees (the chest may pitch further)
  // The box touched by robot links that no force sensor measures (arms, head, chest, legs:
  // anything but the hands below the wrist sensors and the feet below the ankle ones). The
  // controller and the estimator see the box only through the wrist sensors, so such a
  // contact is a force on the box they cannot know about. Largest over the period's physics
  // steps of the total normal force [N], and the link that carried most of it ("" if none).
  double box_body_contact_force = 0.0;
  std::array<char, 32> box_body_contact_link{};
};

// Abstract robot backend with an explicit lifecycle:
//
//   kUnconfigured --Configure--> kInactive --Activate--> kActive --Deactivate--> kInactive
//
// Configure() loads models/opens devices and may allocate; Activate/Deactivate are cheap.
// Read/Write/Advance/Truth are the per-cycle calls: no allocation, no blocking beyond the
// period itself (a hardware backend's Advance() waits for its RT tick).
//
// Write() is not virtual: every target vector goes through the backend's CommandGuard
// (finite, inside joint limits, below joint speed limits w.r.t. the last accepted command),
// so no backend can forget command safety. A refused vector leaves the last accepted one in force.
class RobotBackend {
 public:
  enum class State { kUnconfigured, kInactive, kActive };

  virtual ~RobotBackend() = default;
  RobotBackend() = default;
  RobotBackend(const RobotBackend&) = delete;
  RobotBackend& operator=(const RobotBackend&) = delete;

  virtual const char* Name() const = 0;

  // Builds the backend. On failure returns false with a message and stays kUnconfigured.
  bool Configure(std::string* error);
  bool Activate(std::string* error);
  bool Deactivate(std::string* error);
  State state() const { return state_; }

  // Latest sample (taken at the end of the last Advance, or at Configure). Valid in kInactive
  // and kActive. command_rejects and holding are filled from the guard.
  bool Read(RobotSample* sample);

  // Proposes joint targets for the next Advance. Returns true if accepted; false if refused
  // (not active, or the guard refused: see guard().last_reject()).
  bool Write(const JointTargets& targets);

  // Runs one control period with the targets in force. Only in kActive.
  bool Advance();

  // Simulator truth; false for backends that have none (replay without truth, hardware).
  virtual bool Truth(TruthSample* /*truth*/) { return false; }

  // Hold: while set, the servos get the posture measured when the hold began; Write() targets
  // are refused (counted as rejects). Clearing the hold makes that posture the last accepted
  // command, so the next command must be speed-consistent with it.
  void SetHold(bool hold);
  bool holding() const { return holding_; }

  const CommandGuard& guard() const { return guard_; }

 protected:
  // Backend hooks. OnConfigure must fill `limits` (HRP-2 order) and `initial` (the posture the
  // servos hold at start; also the guard's first "last accepted" command).
  virtual bool OnConfigure(JointLimitsTable* limits, std::array<double, kNumJoints>* initial,
                           std::string* error) = 0;
  virtual bool OnActivate(std::string* /*error*/) { return true; }
  virtual bool OnDeactivate(std::string* /*error*/) { return true; }
  virtual void OnRead(RobotSample* sample) = 0;
  // Servo targets for the next period (already validated).
  virtual void OnTargets(const std::array<double, kNumJoints>& q) = 0;
  virtual bool OnAdvance() = 0;

 private:
  State state_ = State::kUnconfigured;
  CommandGuard guard_;
  bool holding_ = false;
  RobotSample scratch_;
};

const char* ToString(RobotBackend::State s);

}  // namespace sim
}  // namespace pivot
