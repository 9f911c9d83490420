#include "pivot/pivot_estimator/sample_adapter.h"

#include <stdexcept>

#include "pivot/pivot_geometry/box_geometry.h"

namespace pivot::pivot_estimator {

using estimation::Hand;
using estimation::Phase;
using pivot_geometry::Vertex;

bool AdapterOptions::IsValid(std::string* why) const {
  if (!(min_grasp_force_n >= 0.0) || !std::isfinite(min_grasp_force_n)) {
    if (why) *why = "adapter.min_grasp_force_n must be finite and >= 0";
    return false;
  }
  return true;
}

PhaseMapping MapPhase(const StatusInput& status, const AdapterOptions& options) {
  PhaseMapping m;
  switch (status.phase) {
    case ControllerPhase::kManipulate:
    case ControllerPhase::kStep: m.holding = true; break;
    case ControllerPhase::kGrasp:
      // NaN forces compare false: not holding.
      m.holding = status.normal_force_right > options.min_grasp_force_n &&
                  status.normal_force_left > options.min_grasp_force_n;
      break;
    default: m.holding = false; break;
  }
  if (!m.holding) return m;
  switch (status.contact_state) {
    case 0: m.phase = Phase::kResting; break;
    case 1: m.phase = Phase::kInclined; break;
    case 2: m.phase = Phase::kRotating; break;
    default: m.phase = Phase::kUnknown; break;
  }
  if ((m.phase == Phase::kInclined || m.phase == Phase::kRotating) && status.vertex >= 0 &&
      status.vertex <= 3) {
    m.vertex = static_cast<Vertex>(status.vertex);
  }
  return m;
}

Eigen::Matrix3d NominalHandRotationInBox(Hand hand) {
  return pivot_geometry::GraspPadRotation(hand == estimation::kRight);
}

estimation::EstimationModel ModelForPlan(const PlanInfo& plan) {
  estimation::EstimationModel m;
  m.box_dx = plan.box_size[0];
  m.box_dy = plan.box_size[1];
  m.box_dz = plan.box_size[2];
  m.nominal_mass = plan.box_mass;
  m.grasp_height = plan.grasp_height;
  m.nominal_grasp_rotation = {NominalHandRotationInBox(estimation::kRight),
                              NominalHandRotationInBox(estimation::kLeft)};
  return m;
}

namespace {
int RequireFrame(const robot_model::Model& model, const char* name) {
  const int f = model.FindFrame(name);
  if (f < 0) {
    throw std::invalid_argument(std::string("robot model ") + model.urdf_path() + " has no frame '" +
                                name + "' (the estimator needs it)");
  }
  return f;
}
}  // namespace

SampleAdapter::SampleAdapter(const robot_model::Model& model)
    : model_(model),
      data_(model),
      q_(robot_model::ConfigVector::Zero()),
      contact_frame_{RequireFrame(model, "r_hand_contact"), RequireFrame(model, "l_hand_contact")},
      sensor_frame_{RequireFrame(model, "r_wrist_ft"), RequireFrame(model, "l_wrist_ft")} {}

void SampleAdapter::Convert(const StateInput& state, const StatusInput& status,
                            const PhaseMapping& mapping, estimation::Sample* out) {
  q_.head<3>() = status.base_position;
  q_(3) = status.base_orientation.w();
  q_(4) = status.base_orientation.x();
  q_(5) = status.base_orientation.y();
  q_(6) = status.base_orientation.z();
  q_.tail<robot_model::kNumJoints>() = state.q;
  robot_model::ForwardKinematics(model_, q_, &data_);

  out->t = state.stamp;
  out->phase = mapping.phase;
  out->vertex = mapping.vertex;
  for (int h = 0; h < 2; ++h) {
    const Eigen::Isometry3d& contact = robot_model::FramePose(model_, data_, contact_frame_[h]);
    const Eigen::Isometry3d& sensor = robot_model::FramePose(model_, data_, sensor_frame_[h]);
    estimation::HandMeasurement& m = out->hand[h];
    m.position = contact.translation();
    m.orientation = Eigen::Quaterniond(contact.linear());
    // On the box = minus on the robot; world axes; torque moved from the sensor origin to the
    // contact point.
    m.force = -(sensor.linear() * state.wrist_force[h]);
    const Eigen::Vector3d torque_about_sensor = -(sensor.linear() * state.wrist_torque[h]);
    m.torque = torque_about_sensor + (sensor.translation() - contact.translation()).cross(m.force);
  }
}

}  // namespace pivot::pivot_estimator
