#include "pivot/robot_model/kinematics.h"

#include <cmath>

namespace pivot::robot_model {

namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// m * (|d|^2 I - d d^T): inertia of a point mass m at offset d.
Eigen::Matrix3d PointInertia(double m, const Eigen::Vector3d& d) {
  return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

}  // namespace

Data::Data(const Model& model)
    : q(ConfigVector::Zero()),
      body_pose(model.num_bodies(), Eigen::Isometry3d::Identity()),
      frame_pose(model.num_frames(), Eigen::Isometry3d::Identity()),
      body_com(model.num_bodies(), Eigen::Vector3d::Zero()),
      joint_axis(model.num_bodies(), Eigen::Vector3d::Zero()),
      subtree_mass(model.num_bodies(), 0.0),
      subtree_com(model.num_bodies(), Eigen::Vector3d::Zero()),
      subtree_inertia(model.num_bodies(), Eigen::Matrix3d::Zero()) {
  q[3] = 1.0;
}

Eigen::Quaterniond BaseOrientation(const ConfigVector& q) {
  return Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized();
}

void Integrate(const ConfigVector& q, const VelocityVector& v, double dt, ConfigVector* q_out) {
  const Eigen::Vector3d w = v.segment<3>(3) * dt;
  const double angle = w.norm();
  Eigen::Quaterniond r = BaseOrientation(q);
  if (angle > 0.0) r = Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)) * r;
  r.normalize();
  ConfigVector& out = *q_out;
  out.head<3>() = q.head<3>() + v.head<3>() * dt;
  out[3] = r.w();
  out[4] = r.x();
  out[5] = r.y();
  out[6] = r.z();
  out.tail<kNumJoints>() = q.tail<kNumJoints>() + v.tail<kNumJoints>() * dt;
}

void ForwardKinematics(const Model& model, const ConfigVector& q, Data* data) {
  Data& d = *data;
  d.q = q;
  const std::vector<Body>& bodies = model.bodies();
  const int nb = model.num_bodies();

  Eigen::Isometry3d& base = d.body_pose[0];
  base.setIdentity();
  base.linear() = BaseOrientation(q).toRotationMatrix();
  base.translation() = q.head<3>();
  for (int b = 1; b < nb; ++b) {
    const Body& body = bodies[b];
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(q[7 + body.joint], body.axis).toRotationMatrix();
    Eigen::Isometry3d& x = d.body_pose[b];
    x = d.body_pose[body.parent] * body.placement;
    x.linear() = x.linear() * rot;
    d.joint_axis[b] = x.linear() * body.axis;
  }

  // Subtree mass, first moment and inertia about the world origin, accumulated leaf to root
  // (parent < child); then moment -> CoM and inertia moved to the subtree CoM.
  for (int b = 0; b < nb; ++b) {
    const Body& body = bodies[b];
    const Eigen::Isometry3d& x = d.body_pose[b];
    d.body_com[b] = x * body.com;
    d.subtree_mass[b] = body.mass;
    d.subtree_com[b] = body.mass * d.body_com[b];
    d.subtree_inertia[b] = x.linear() * body.inertia * x.linear().transpose() +
                           PointInertia(body.mass, d.body_com[b]);
  }
  for (int b = nb - 1; b > 0; --b) {
    const int p = bodies[b].parent;
    d.subtree_mass[p] += d.subtree_mass[b];
    d.subtree_com[p] += d.subtree_com[b];
    d.subtree_inertia[p] += d.subtree_inertia[b];
  }
  for (int b = 0; b < nb; ++b) {
    const double m = d.subtree_mass[b];
    if (m > 0.0) {
      d.subtree_com[b] /= m;
    } else {
      d.subtree_com[b] = d.body_pose[b].translation();
    }
    d.subtree_inertia[b] -= PointInertia(m, d.subtree_com[b]);
  }
  d.mass = d.subtree_mass[0];
  d.com = d.subtree_com[0];

  const std::vector<Frame>& frames = model.frames();
  for (int f = 0; f < model.num_frames(); ++f) {
    d.frame_pose[f] = d.body_pose[frames[f].body] * frames[f].placement;
  }
}

const Eigen::Isometry3d& FramePose(const Model&, const Data& data, int frame) {
  return data.frame_pose[frame];
}

Eigen::Vector3d RotationError(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current) {
  const Eigen::AngleAxisd aa(target * current.transpose());
  return aa.angle() * aa.axis();
}

void FrameJacobian(const Model& model, const Data& data, int frame, Matrix6x36* J_out) {
  Matrix6x36& J = *J_out;
  J.setZero();
  const Eigen::Vector3d p = data.frame_pose[frame].translation();
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(0, 3) = -Skew(p - data.body_pose[0].translation());
  J.block<3, 3>(3, 3).setIdentity();
  const std::vector<Body>& bodies = model.bodies();
  for (int b = model.frames()[frame].body; b > 0; b = bodies[b].parent) {
    const Eigen::Vector3d& a = data.joint_axis[b];
    const int col = 6 + bodies[b].joint;
    J.block<3, 1>(0, col) = a.cross(p - data.body_pose[b].translation());
    J.block<3, 1>(3, col) = a;
  }
}

const Eigen::Vector3d& CenterOfMass(const Model&, const Data& data) { return data.com; }

void ComJacobian(const Model& model, const Data& data, Matrix3x36* J_out) {
  Matrix3x36& J = *J_out;
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(0, 3) = -Skew(data.com - data.body_pose[0].translation());
  const std::vector<Body>& bodies = model.bodies();
  const double inv_m = 1.0 / data.mass;
  for (int b = 1; b < model.num_bodies(); ++b) {
    const Eigen::Vector3d r = data.subtree_com[b] - data.body_pose[b].translation();
    J.col(6 + bodies[b].joint) = (data.subtree_mass[b] * inv_m) * data.joint_axis[b].cross(r);
  }
}

void CentroidalMomentumMatrix(const Model& model, const Data& data, Matrix6x36* A_out) {
  Matrix6x36& A = *A_out;
  const double m = data.mass;
  const Eigen::Vector3d& c = data.com;
  // Base translation: linear momentum M v, no angular momentum about the CoM.
  A.block<3, 3>(0, 0) = m * Eigen::Matrix3d::Identity();
  A.block<3, 3>(3, 0).setZero();
  // Base rotation about the base origin.
  A.block<3, 3>(0, 3) = -m * Skew(c - data.body_pose[0].translation());
  A.block<3, 3>(3, 3) = data.subtree_inertia[0];
  // Joint b turns its subtree S about (axis a, origin o): linear m_S a x (c_S - o); angular about
  // c: I_S a + m_S (c_S - c) x (a x (c_S - o)).
  const std::vector<Body>& bodies = model.bodies();
  for (int b = 1; b < model.num_bodies(); ++b) {
    const Eigen::Vector3d& a = data.joint_axis[b];
    const Eigen::Vector3d& cs = data.subtree_com[b];
    const double ms = data.subtree_mass[b];
    const Eigen::Vector3d lin = ms * a.cross(cs - data.body_pose[b].translation());
    const int col = 6 + bodies[b].joint;
    A.block<3, 1>(0, col) = lin;
    A.block<3, 1>(3, col) = data.subtree_inertia[b] * a + (cs - c).cross(lin);
  }
}

ConfigVector StandingConfiguration(const Model& model, const JointVector& joints) {
  ConfigVector q = ConfigVector::Zero();
  q[3] = 1.0;
  q.tail<kNumJoints>() = joints;
  Data data(model);
  ForwardKinematics(model, q, &data);
  const Eigen::Vector3d mid = 0.5 * (data.frame_pose[model.FrameIndex("r_sole")].translation() +
                                     data.frame_pose[model.FrameIndex("l_sole")].translation());
  q.head<3>() = -mid;
  return q;
}

}  // namespace pivot::robot_model
