#include "pivot/pivot_estimator/idl_conversions.h"

namespace pivot::pivot_estimator {

namespace {
Eigen::Vector3d V(const pivot::robot::Vector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
void Set(const Eigen::Vector3d& v, pivot::robot::Vector3* out) {
  out->x(v.x());
  out->y(v.y());
  out->z(v.z());
}
void Set3(const Eigen::Vector3d& v, std::array<double, 3>* out) {
  for (int i = 0; i < 3; ++i) (*out)[i] = v(i);
}
}  // namespace

void FromIdl(const pivot::robot::RobotState& msg, StateInput* out) {
  out->step = msg.step();
  out->stamp = msg.stamp();
  for (int i = 0; i < robot_model::kNumJoints; ++i) out->q(i) = msg.q()[i];
  for (int h = 0; h < 2; ++h) {
    out->wrist_force[h] = V(msg.ft()[h].force());
    out->wrist_torque[h] = V(msg.ft()[h].torque());
  }
}

void FromIdl(const pivot::control::ControlStatus& msg, StatusInput* out) {
  out->step = msg.step();
  out->stamp = msg.stamp();
  out->phase = static_cast<ControllerPhase>(static_cast<int>(msg.phase()));
  out->plan_id = msg.plan_id().to_string();
  out->vertex = msg.vertex();
  out->contact_state = msg.contact_state();
  out->normal_force_right = msg.normal_force_right();
  out->normal_force_left = msg.normal_force_left();
  const auto& p = msg.base_position();
  const auto& q = msg.base_orientation();  // w, x, y, z
  out->base_position = Eigen::Vector3d(p[0], p[1], p[2]);
  out->base_orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

void FromIdl(const pivot::control::PivotPlan& msg, PlanInfo* out) {
  out->plan_id = msg.plan_id().to_string();
  for (int i = 0; i < 3; ++i) out->box_size[i] = msg.box_size()[i];
  out->box_mass = msg.box_mass();
  out->grasp_height = msg.grasp_height();
}

namespace {
void GraspToIdl(const estimation::GraspOffset& g, const Eigen::Vector3d& nominal,
                const Eigen::Matrix<double, 6, 1>& std, bool observable, pivot::estimator::GraspOffset* out) {
  Set3(g.contact_point - nominal, &out->position());
  Set3(g.rotation, &out->rotation());
  Set3(std.head<3>(), &out->position_std());
  Set3(std.tail<3>(), &out->rotation_std());
  out->observable(observable);
}
}  // namespace

void ToIdl(const EstimateOutput& e, pivot::estimator::ObjectEstimate* out) {
  out->step(e.step);
  out->stamp(e.stamp);
  out->valid(e.valid);
  out->mass(e.params.mass);
  out->mass_std(e.std.mass);
  out->mass_observable(e.mass_observable);
  Set3(e.params.com, &out->com());
  Set3(e.std.com, &out->com_std());
  out->com_observable(e.com_observable);
  GraspToIdl(e.params.grasp[0], e.nominal_contact[0], e.std.grasp[0], e.grasp_observable[0], &out->grasp_right());
  GraspToIdl(e.params.grasp[1], e.nominal_contact[1], e.std.grasp[1], e.grasp_observable[1], &out->grasp_left());
  out->residual_rms(e.residual_rms);
  out->window_samples(e.window_samples);
  out->solve_time_ms(e.solve_time_ms);
  out->samples_rejected(e.samples_rejected);
  out->message(e.message.c_str());
}

void ToIdl(const StateInput& s, pivot::robot::RobotState* out) {
  out->step(s.step);
  out->stamp(s.stamp);
  for (int i = 0; i < robot_model::kNumJoints; ++i) out->q()[i] = s.q(i);
  for (int h = 0; h < 2; ++h) {
    Set(s.wrist_force[h], &out->ft()[h].force());
    Set(s.wrist_torque[h], &out->ft()[h].torque());
  }
}

void ToIdl(const StatusInput& s, pivot::control::ControlStatus* out) {
  out->step(s.step);
  out->stamp(s.stamp);
  out->phase(static_cast<pivot::control::ControlPhase>(static_cast<int>(s.phase)));
  out->plan_id(s.plan_id.c_str());
  out->vertex(s.vertex);
  out->contact_state(s.contact_state);
  out->normal_force_right(s.normal_force_right);
  out->normal_force_left(s.normal_force_left);
  Set3(s.base_position, &out->base_position());
  out->base_orientation()[0] = s.base_orientation.w();
  out->base_orientation()[1] = s.base_orientation.x();
  out->base_orientation()[2] = s.base_orientation.y();
  out->base_orientation()[3] = s.base_orientation.z();
}

void ToIdl(const PlanInfo& p, pivot::control::PivotPlan* out) {
  out->plan_id(p.plan_id.c_str());
  for (int i = 0; i < 3; ++i) out->box_size()[i] = p.box_size[i];
  out->box_mass(p.box_mass);
  out->grasp_height(p.grasp_height);
}

}  // namespace pivot::pivot_estimator
