#pragma once
// Pivot primitives (paper §3, Fig. 3) as exact rigid-body motions, their smooth time
// parameterisation, and the prediction of a whole pivot sequence (Table 2, scenario
// `sequence:` items).
//
// Reading of the paper's axes (documented in README.md): an incline axis such as
// a1 = (3, -1, 0) is a horizontal direction expressed in the frame of the *resting* box (the box
// frame the box would have if it were put back flat now), through the contact vertex. The
// footnote "a' is a rotated around z by beta" is then automatic: a rotation by beta about the
// vertical through the vertex turns the resting frame with the box, so a' has the same box-frame
// coordinates (3, -1, 0) as a, which is why Table 2 lists the same numbers for a1 and a'1.
// Inclining by alpha about a then rotating by beta then inclining by -alpha about a' composes to
// the pure planar rotation by beta about the vertical through the vertex: alpha never changes
// where the box ends up, only how it gets there.
//
// Every primitive is a rotation about a fixed world line through the contact vertex nu
// (incline: the horizontal axis; rotate: the vertical), so nu never moves during a primitive.
// The angle follows a quintic minimum-jerk profile (zero velocity and acceleration at both
// ends) so consecutive primitives join smoothly and the controller can differentiate the hand
// targets twice.

#include <cmath>  // M_PI in option defaults
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pivot/pivot_geometry/box_geometry.h"

namespace pivot::pivot_geometry {

enum class StepType {
  kIncline,  // (a)/(c) of Fig. 3: tilt about a horizontal axis through `vertex`
  kRotate,   // (b): rotate about the vertical through `vertex` while inclined on it
  kStep,     // robot steps; the box does not move
};
const char* StepTypeName(StepType t);  // "incline", "rotate", "step"
// Parses the scenario spelling ("incline", "rotate", "step"); false (and *t untouched) otherwise.
bool ParseStepType(std::string_view name, StepType* t);

// Frame in which PivotStep::axis is expressed. kBox: the resting box frame (paper's reading,
// the default). kWorld: the world frame (converted with the resting box yaw at step start).
enum class AxisFrame { kBox, kWorld };

// One item of a pivot sequence (a scenario `sequence:` entry). Angles in radians
// (scenario files give degrees: convert with angle_deg * pi / 180).
struct PivotStep {
  StepType type = StepType::kStep;
  Vertex vertex = Vertex::kNearRight;            // incline / rotate: contact vertex nu
  // incline: horizontal; rotate: +-z. Any norm > 0.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  AxisFrame axis_frame = AxisFrame::kBox;
  double angle_rad = 0.0;   // right-handed about `axis`
  double duration_s = 0.0;  // incline/rotate: > 0. step: >= 0, 0 = SequenceOptions default
  // kStep only: how the robot's mid-feet point moves, in the robot's heading frame at the
  // start of the step (the scenario gives only `distance`; the planner also fills the others).
  double distance_m = 0.0;  // forward
  double lateral_m = 0.0;   // to the robot's left
  double turn_rad = 0.0;    // counter-clockwise

  static PivotStep Incline(Vertex v, const Eigen::Vector3d& axis_box, double angle_rad,
                           double duration_s);
  static PivotStep Rotate(Vertex v, double angle_rad, double duration_s);
  static PivotStep RobotStep(double distance_m, double duration_s, double lateral_m = 0.0,
                             double turn_rad = 0.0);
};

// The paper's incline axis for a vertex, in the box frame (not normalised): (3,-1,0) at
// near_right (a1), (3,1,0) at near_left (a2), mirrored for the far vertices ((3,1,0) at
// far_right, (3,-1,0) at far_left). Each runs outside the footprint, so the box can rest on the
// vertex alone.
Eigen::Vector3d PaperInclineAxis(Vertex v);

// Sign of the incline angle about `axis_box` (horizontal, box frame) at vertex v that lifts the
// other three bottom vertices off the floor: +1 or -1; 0 when the axis line runs along or into
// the footprint (the box would rest on an edge or push into the floor either way).
int LiftingSign(const BoxGeometry& box, Vertex v, const Eigen::Vector3d& axis_box);

// Table 2 of the paper: 6 steps, 10 s, about near_right then near_left (see DESIGN §5).
std::vector<PivotStep> PaperTable2Sequence();

// Kinematic state of the box between primitives.
struct PivotState {
  FloorPose rest;          // pose the box has (flat) or would have if inclined back now
  bool inclined = false;
  Vertex vertex = Vertex::kNearRight;                // contact vertex while inclined
  Eigen::Vector3d axis_box = Eigen::Vector3d::UnitX();  // unit, horizontal, resting box frame
  double alpha_rad = 0.0;                            // incline about axis_box (0 when flat)
};
// 3D pose of the box frame for a state.
BoxPose3 PoseOf(const BoxGeometry& box, const PivotState& state);

// Quintic minimum-jerk profile on [0, 1]: s(0)=0, s(1)=1, s', s'' zero at both ends. tau is
// clamped to [0, 1]. ds/dtau and d2s/dtau2 optional.
double MinJerk(double tau, double* ds_dtau = nullptr, double* d2s_dtau2 = nullptr);

// One executed step of a sequence, with the rigid motion it performs: a rotation by
// `angle_rad` about the world line through `pivot_world` with direction `axis_world`
// (unit; angle 0 for robot steps).
struct Segment {
  PivotStep step;  // as given
  int index = 0;   // position in the input list
  double t_start = 0.0, t_end = 0.0;  // seconds from the start of the sequence
  PivotState start, end;
  BoxPose3 start_pose, end_pose;
  Eigen::Vector3d pivot_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_world = Eigen::Vector3d::UnitZ();
  double angle_rad = 0.0;
};

// Box pose and velocity at one instant. Velocity of a box point at world position p:
// angular_velocity x (p - pivot_world) (each primitive is a pure rotation about the pivot).
struct BoxMotion {
  BoxPose3 pose;
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();
  Eigen::Vector3d pivot_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d PointVelocity(const Eigen::Vector3d& p_world) const {
    return angular_velocity.cross(p_world - pivot_world);
  }
};

// Pose / motion during a segment, t_local in seconds from the segment start (clamped to
// [0, duration]). Allocation-free; safe on the control thread.
BoxMotion BoxMotionAt(const Segment& segment, double t_local);
BoxPose3 BoxPoseAt(const Segment& segment, double t_local);

// A whole predicted box trajectory: consecutive segments, t in seconds from the start.
class BoxTrajectory {
 public:
  BoxTrajectory() = default;
  explicit BoxTrajectory(std::vector<Segment> segments);

  const std::vector<Segment>& segments() const { return segments_; }
  double duration() const { return segments_.empty() ? 0.0 : segments_.back().t_end; }
  // Index of the segment containing t (t clamped to [0, duration]); -1 if empty. At a
  // boundary the later segment is returned.
  int SegmentIndexAt(double t) const;
  // Pose/motion at time t (clamped). Empty trajectory: identity pose.
  BoxMotion MotionAt(double t) const;
  BoxPose3 PoseAt(double t) const;

 private:
  std::vector<Segment> segments_;
};

struct SequenceOptions {
  // Duration of a robot `step` item whose duration is 0. Default 2 s (one foot, then the other).
  double default_step_duration_s = 2.0;
  // Largest |alpha| accepted: beyond it the motion is a tumble, not a pivot. Default 30 deg.
  double max_incline_rad = 30.0 * M_PI / 180.0;
  // |alpha| below this after an incline counts as flat again. Default 1e-6 rad.
  double flat_tolerance_rad = 1e-6;
  // Axis direction tolerance (|sin| of the angle to horizontal/vertical/parallel). Default 1e-6.
  double axis_tolerance = 1e-6;
  bool IsValid(std::string* why) const;
};

struct SequencePrediction {
  bool ok = false;
  std::string error;      // empty when ok; else names the step index, type and problem
  int failed_step = -1;   // index of the offending step, -1 when ok or not step-specific
  FloorPose initial;
  FloorPose final_pose;   // resting pose after the last step (valid when ok)
  BoxTrajectory trajectory;  // all segments up to (not including) a failed step
  int pivots = 0;            // number of rotate steps
  int robot_steps = 0;       // number of step items
  double max_abs_incline_rad = 0.0;
};

// Applies `steps` to a box resting at `initial`. Rules (violations give ok = false and a
// reason, never an exception): incline needs a horizontal axis whose line leaves the footprint
// and an angle sign that lifts the other vertices; a second incline while inclined must use the
// same vertex and axis (its angle adds; reaching 0 means flat; going past 0 would push the box
// into the floor); rotate needs the box inclined on the same vertex and a vertical axis; robot
// steps need the box flat; the sequence must end flat.
SequencePrediction PredictSequence(const BoxGeometry& box, const FloorPose& initial,
                                   const std::vector<PivotStep>& steps,
                                   const SequenceOptions& options = SequenceOptions());

}  // namespace pivot::pivot_geometry
