#include "pivot/control_loop/control_loop.h"

#include <chrono>
#include <stdexcept>

namespace pivot::control_loop {
namespace {

control::Vector6d ToVector(const sim::Wrench& w) {
  control::Vector6d v;
  v << w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z;
  return v;
}

ControlLoopOptions Checked(const ControlLoopOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("ControlLoopOptions: " + why);
  return o;
}

}  // namespace

bool ControlLoopOptions::IsValid(std::string* why) const {
  std::string w;
  if (!controller.IsValid(&w)) {
    if (why) *why = "controller: " + w;
    return false;
  }
  if (!force_average.IsValid(&w)) {
    if (why) *why = "force_average: " + w;
    return false;
  }
  return true;
}

ControlLoop::ControlLoop(const robot_model::Model& model, const ControlLoopOptions& options)
    : options_(Checked(options)),
      controller_(model, options_.controller),
      avg_right_(options_.force_average),
      avg_left_(options_.force_average) {}

void ControlLoop::Reset() {
  controller_.Reset();
  avg_right_.Reset();
  avg_left_.Reset();
}

void ControlLoop::Step(const sim::RobotSample& s, sim::JointTargets* targets, LoopStatus* st) {
  const auto t0 = std::chrono::steady_clock::now();
  in_.t = s.stamp;
  for (int i = 0; i < robot_model::kNumJoints; ++i) in_.q_measured[i] = s.q[i];
  st->wrench_right_raw = ToVector(s.ft[sim::kRightWrist]);
  st->wrench_left_raw = ToVector(s.ft[sim::kLeftWrist]);
  // A rejected (non-finite) sample leaves the average as it was; the controller still sees the
  // non-finite encoders or IMU, if any, and faults on them.
  avg_right_.Add(st->wrench_right_raw);
  avg_left_.Add(st->wrench_left_raw);
  in_.wrench_right = avg_right_.Mean();
  in_.wrench_left = avg_left_.Mean();
  const Eigen::Quaterniond imu(s.imu_orientation.w, s.imu_orientation.x, s.imu_orientation.y,
                               s.imu_orientation.z);
  // The IMU quaternion is unit up to noise; the odometry needs a rotation.
  const double n = imu.norm();
  const Eigen::Quaterniond imu_unit = (n > 0.5 && n < 1.5) ? imu.normalized() : imu;
  in_.base_pose = controller_.EstimateBasePose(in_.q_measured, imu_unit);
  in_.box_estimate_valid = false;

  controller_.Update(in_, &st->out);

  for (int i = 0; i < robot_model::kNumJoints; ++i) targets->q[i] = st->out.q_command[i];
  st->step = s.step;
  st->stamp = s.stamp;
  st->wrench_right_avg = in_.wrench_right;
  st->wrench_left_avg = in_.wrench_left;
  st->base_estimate = in_.base_pose;
  controller_.Stance(&st->right_sole, &st->left_sole);
  st->waist_height_target = controller_.WaistHeightTarget();
  const auto& segments = controller_.trajectory().segments();
  st->segment_count = static_cast<int>(segments.size());
  st->vertex = -1;
  st->contact = ContactState::kResting;
  const int k = st->out.segment_index;
  if (st->out.phase == control::Phase::kManipulate && k >= 0 && k < st->segment_count) {
    const pivot_geometry::Segment& seg = segments[static_cast<std::size_t>(k)];
    const bool moving = st->out.sequence_time > seg.t_start && st->out.sequence_time < seg.t_end;
    const bool inclined = seg.start.inclined || seg.end.inclined;
    if (seg.step.type == pivot_geometry::StepType::kRotate) {
      st->contact = ContactState::kRotating;
      st->vertex = static_cast<int>(seg.step.vertex);
    } else if (seg.step.type == pivot_geometry::StepType::kIncline && (inclined || moving)) {
      st->contact = ContactState::kInclining;
      st->vertex = static_cast<int>(seg.step.vertex);
    }
  }
  st->step_time_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace pivot::control_loop
