#include "pivot/sim/robot_msgs.h"

namespace pivot {
namespace sim {
namespace {

void ToIdl(const Vec3& v, pivot::robot::Vector3* out) {
  out->x(v.x);
  out->y(v.y);
  out->z(v.z);
}
void ToIdl(const Quat& q, pivot::robot::Quaternion* out) {
  out->w(q.w);
  out->x(q.x);
  out->y(q.y);
  out->z(q.z);
}
Vec3 FromIdl(const pivot::robot::Vector3& v) { return {v.x(), v.y(), v.z()}; }
Quat FromIdl(const pivot::robot::Quaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }

}  // namespace

void ToIdl(const Pose& p, pivot::robot::Pose3D* out) {
  ToIdl(p.position, &out->position());
  ToIdl(p.orientation, &out->orientation());
}

void ToIdl(const RobotSample& s, pivot::robot::RobotState* out) {
  out->step(s.step);
  out->stamp(s.stamp);
  for (int i = 0; i < kNumJoints; ++i) {
    out->q()[i] = s.q[i];
    out->dq()[i] = s.dq[i];
    out->tau()[i] = s.tau[i];
  }
  for (int i = 0; i < kNumFtSensors; ++i) {
    ToIdl(s.ft[i].force, &out->ft()[i].force());
    ToIdl(s.ft[i].torque, &out->ft()[i].torque());
  }
  ToIdl(s.imu_orientation, &out->imu().orientation());
  ToIdl(s.imu_gyro, &out->imu().angular_velocity());
  ToIdl(s.imu_accel, &out->imu().linear_acceleration());
  out->command_rejects(s.command_rejects);
  out->holding(s.holding);
}

void FromIdl(const pivot::robot::RobotState& s, RobotSample* out) {
  out->step = s.step();
  out->stamp = s.stamp();
  for (int i = 0; i < kNumJoints; ++i) {
    out->q[i] = s.q()[i];
    out->dq[i] = s.dq()[i];
    out->tau[i] = s.tau()[i];
  }
  for (int i = 0; i < kNumFtSensors; ++i) {
    out->ft[i].force = FromIdl(s.ft()[i].force());
    out->ft[i].torque = FromIdl(s.ft()[i].torque());
  }
  out->imu_orientation = FromIdl(s.imu().orientation());
  out->imu_gyro = FromIdl(s.imu().angular_velocity());
  out->imu_accel = FromIdl(s.imu().linear_acceleration());
  out->command_rejects = s.command_rejects();
  out->holding = s.holding();
}

void ToIdl(const TruthSample& t, pivot::robot::GroundTruth* out) {
  out->step(t.step);
  out->stamp(t.stamp);
  ToIdl(t.base, &out->base());
  ToIdl(t.box, &out->box());
  ToIdl(t.com, &out->com());
  out->box_mass(t.box_mass);
  ToIdl(t.box_com, &out->box_com());
  out->box_floor_contacts().resize(static_cast<size_t>(t.num_box_floor_contacts));
  for (int i = 0; i < t.num_box_floor_contacts; ++i)
    ToIdl(t.box_floor_contacts[i], &out->box_floor_contacts()[i]);
  out->fell(t.fell);
  out->box_body_contact_force(t.box_body_contact_force);
  out->box_body_contact_link(t.box_body_contact_link.data());
}

}  // namespace sim
}  // namespace pivot
