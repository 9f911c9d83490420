#include "pivot/sim/bullet_backend.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "servo_constraint.h"
#include "urdf_tree.h"

#ifndef PIVOT_SOURCE_DIR
#define PIVOT_SOURCE_DIR ""
#endif

namespace pivot {
namespace sim {

using internal::Shape;
using internal::TreeBody;
using internal::UrdfTree;

namespace {

constexpr int kGroupFloor = 1;
constexpr int kGroupBox = 2;
constexpr int kGroupRobot = 4;

btVector3 Bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d Ei(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btQuaternion BtQ(const Eigen::Quaterniond& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
btTransform Bt(const Eigen::Isometry3d& t) {
  return btTransform(BtQ(Eigen::Quaterniond(t.linear())), Bt(t.translation()));
}
Eigen::Isometry3d Ei(const btTransform& t) {
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  const btQuaternion q = t.getRotation();
  r.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  r.translation() = Ei(t.getOrigin());
  return r;
}
Pose ToPose(const Eigen::Isometry3d& t) {
  Pose p;
  p.position = {t.translation().x(), t.translation().y(), t.translation().z()};
  Eigen::Quaterniond q(t.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;  // one sign convention for a bit-stable stream
  p.orientation = {q.w(), q.x(), q.y(), q.z()};
  return p;
}
Vec3 ToVec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

bool Finite3(const std::array<double, 3>& a) {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}

}  // namespace

std::string DefaultUrdfPath() {
  const char* env = std::getenv("PIVOT_SOURCE_DIR");
  const std::string root = (env && *env) ? env : PIVOT_SOURCE_DIR;
  return root + "/sim/models/hrp2.urdf";
}

bool BulletOptions::IsValid(std::string* why) const {
  std::ostringstream e;
  auto nonneg = [&](double v, const char* name) {
    if (!(std::isfinite(v) && v >= 0.0)) e << name << " must be finite and >= 0 (is " << v << "); ";
  };
  auto pos = [&](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0.0)) e << name << " must be finite and > 0 (is " << v << "); ";
  };
  pos(physics_dt, "physics_dt");
  if (std::isfinite(physics_dt) && physics_dt > 0.0) {
    const double n = kControlPeriod / physics_dt;
    if (std::abs(n - std::round(n)) > 1e-9 || std::round(n) < 1.0 || std::round(n) > 100.0)
      e << "physics_dt must divide the 5 ms control period into 1..100 substeps (is "
        << physics_dt << "); ";
  }
  nonneg(gravity, "gravity");
  if (solver_iterations < 1 || solver_iterations > 1000)
    e << "solver_iterations must be in [1, 1000] (is " << solver_iterations << "); ";
  if (!(std::isfinite(servo_position_gain) && servo_position_gain > 0.0 &&
        servo_position_gain <= 1.0))
    e << "servo_position_gain must be in (0, 1] (is " << servo_position_gain << "); ";
  pos(servo_torque_scale, "servo_torque_scale");
  pos(servo_bandwidth_hz, "servo_bandwidth_hz");
  pos(servo_damping_ratio, "servo_damping_ratio");
  if (std::isfinite(servo_bandwidth_hz) && std::isfinite(physics_dt) &&
      2.0 * M_PI * servo_bandwidth_hz * physics_dt > 0.5)
    e << "servo_bandwidth_hz too high for physics_dt (need 2 pi f dt <= 0.5); ";

  for (int i = 0; i < kNumJoints; ++i) {
    if (!std::isfinite(initial_q[i])) e << "initial_q[" << i << "] is not finite; ";
  }
  nonneg(foot_friction, "foot_friction");
  pos(pad_stiffness, "pad_stiffness");
  pos(foot_stiffness, "foot_stiffness");
  nonneg(foot_damping, "foot_damping");
  nonneg(pad_damping, "pad_damping");
  nonneg(pad_friction, "pad_friction");
  if (box.enabled) {
    for (int i = 0; i < 3; ++i) {
      if (!(std::isfinite(box.size[i]) && box.size[i] > 0.0))
        e << "box.size[" << i << "] must be finite and > 0 (is " << box.size[i] << "); ";
      else if (!(std::isfinite(box.com_offset[i]) &&
                 std::abs(box.com_offset[i]) < 0.5 * box.size[i]))
        e << "box.com_offset[" << i << "] must lie inside the box (|" << box.com_offset[i]
          << "| < " << 0.5 * box.size[i] << "); ";
    }
    pos(box.mass, "box.mass");
    if (!Finite3(box.pose)) e << "box.pose must be finite; ";
    pos(box.friction, "box.friction");
  }
  nonneg(noise.force_std, "noise.force_std");
  nonneg(noise.torque_std, "noise.torque_std");
  nonneg(noise.encoder_std, "noise.encoder_std");
  nonneg(noise.joint_velocity_std, "noise.joint_velocity_std");
  nonneg(noise.joint_torque_std, "noise.joint_torque_std");
  nonneg(noise.gyro_std, "noise.gyro_std");
  nonneg(noise.accel_std, "noise.accel_std");
  nonneg(noise.orientation_std, "noise.orientation_std");
  if (why) *why = e.str();
  return e.str().empty();
}

struct BulletBackend::Impl {
  // Model.
  UrdfTree tree;
  int nb = 0;  // bodies (base + 30)
  // Bullet frame of body b = body frame * body_T_bt[b] (at the CoM, principal axes).
  std::vector<Eigen::Isometry3d> body_T_bt;
  std::vector<Eigen::Isometry3d> bt_T_body;
  std::array<int, kNumJoints> joint_link{};  // Bullet link index of joint j
  // F/T sensors: frame link, and for every (body, compound child) whether it is distal.
  std::array<int, kNumFtSensors> ft_link{};
  std::vector<std::vector<unsigned>> child_sensor_mask;  // [body][child] bit s = distal of s
  int waist_link = -1, chest_link = -1;
  int substeps = 5;
  double dt = 0.001;

  // Bullet objects (destroyed in reverse order).
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btMultiBody> mb;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;  // [body], may be null
  std::vector<std::unique_ptr<internal::ServoConstraint>> motors;      // [joint]
  std::array<double, kNumJoints> effort{}, kp{}, kd{};
  std::array<bool, kNumJoints> use_motor{};
  std::unique_ptr<btCollisionObject> floor;
  std::unique_ptr<btRigidBody> box;
  std::unique_ptr<btDefaultMotionState> box_motion;
  Eigen::Isometry3d box_com_T_frame = Eigen::Isometry3d::Identity();  // box frame in CoM frame
  Eigen::Vector3d box_com_in_frame = Eigen::Vector3d::Zero();
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;

  // Servo targets: reference at the end of the last period and the new target.
  std::array<double, kNumJoints> ref_prev{};
  std::array<double, kNumJoints> target{};

  // Per-period accumulators.
  std::array<Eigen::Vector3d, kNumFtSensors> acc_force{};
  std::array<Eigen::Vector3d, kNumFtSensors> acc_moment{};  // about the world origin
  std::array<double, kNumJoints> acc_tau{};
  Eigen::Vector3d waist_vel_start = Eigen::Vector3d::Zero();

  // Outputs.
  RobotSample sample;
  TruthSample truth;
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  std::uint64_t step = 0;
  std::uint64_t physics_steps = 0;
  int robot_contacts = 0;
  int box_floor_contacts = 0;
  // Unsensed robot-box contacts (TruthSample::box_body_contact_*): per-body normal force of the
  // current physics step, and the period's largest total with its body.
  std::vector<double> body_contact_force;  // [body], sized at Build
  double body_contact_max = 0.0;
  int body_contact_body = -1;

  ~Impl() {
    if (world) {
      for (auto& m : motors)
        if (m) world->removeMultiBodyConstraint(m.get());
      if (box) world->removeRigidBody(box.get());
      if (floor) world->removeCollisionObject(floor.get());
      for (auto& c : colliders)
        if (c) world->removeCollisionObject(c.get());
      if (mb) world->removeMultiBody(mb.get());
    }
    motors.clear();
    box.reset();
    floor.reset();
    colliders.clear();
    mb.reset();
    world.reset();
    solver.reset();
    broadphase.reset();
    dispatcher.reset();
    config.reset();
  }

  Eigen::Isometry3d BtWorldPose(int b) const {
    return b == 0 ? Ei(mb->getBaseWorldTransform()) : Ei(mb->getLink(b - 1).m_cachedWorldTransform);
  }
  Eigen::Isometry3d LinkPose(int link) const {
    const internal::TreeLink& l = tree.links[link];
    return BtWorldPose(l.body) * bt_T_body[l.body] * l.placement;
  }
  // Velocity of the waist frame origin, world.
  Eigen::Vector3d WaistOriginVelocity() const {
    const Eigen::Vector3d v = Ei(mb->getBaseVel());
    const Eigen::Vector3d w = Ei(mb->getBaseOmega());
    const Eigen::Vector3d r = LinkPose(waist_link).translation() - Ei(mb->getBasePos());
    return v + w.cross(r);
  }

  bool Build(const BulletOptions& o, std::string* error);
  void PhysicsStep(const BulletOptions& o, double alpha);
  void FinishPeriod(const BulletOptions& o);
  double N(double std) { return std > 0.0 ? std * normal(rng) : 0.0; }
};

bool BulletBackend::Impl::Build(const BulletOptions& o, std::string* error) {
  const std::string path = o.urdf_path.empty() ? DefaultUrdfPath() : o.urdf_path;
  if (!internal::LoadUrdfTree(path, &tree, error)) return false;
  nb = static_cast<int>(tree.bodies.size());
  if (nb != kNumJoints + 1) {
    if (error) *error = "URDF " + path + ": expected 31 bodies after folding fixed joints";
    return false;
  }
  for (int s = 0; s < kNumFtSensors; ++s) {
    ft_link[s] = tree.FindLink(kFtFrameNames[s]);
    if (ft_link[s] < 0) {
      if (error) *error = "URDF " + path + ": missing sensor frame link " + kFtFrameNames[s];
      return false;
    }
  }
  waist_link = tree.FindLink("waist");
  chest_link = tree.FindLink("chest");
  const int r_contact = tree.FindLink("r_hand_contact");
  const int l_contact = tree.FindLink("l_hand_contact");
  const int r_sole = tree.FindLink("r_sole");
  const int l_sole = tree.FindLink("l_sole");
  if (waist_link != 0 || chest_link < 0 || r_contact < 0 || l_contact < 0 || r_sole < 0 ||
      l_sole < 0) {
    if (error)
      *error = "URDF " + path +
               ": needs root link waist and links chest, r_sole, l_sole, r_hand_contact, "
               "l_hand_contact";
    return false;
  }
  substeps = static_cast<int>(std::lround(kControlPeriod / o.physics_dt));
  dt = o.physics_dt;

  // Bullet frames: CoM + principal axes of each folded body.
  body_T_bt.resize(nb);
  bt_T_body.resize(nb);
  std::vector<Eigen::Vector3d> inertia_diag(nb);
  for (int b = 0; b < nb; ++b) {
    const TreeBody& tb = tree.bodies[b];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (tb.inertia + tb.inertia.transpose()));
    Eigen::Matrix3d R = es.eigenvectors();
    if (R.determinant() < 0) R.col(2) *= -1.0;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = R;
    t.translation() = tb.com;
    body_T_bt[b] = t;
    bt_T_body[b] = t.inverse();
    inertia_diag[b] = es.eigenvalues().cwiseMax(1e-7);
  }

  // World.
  config = std::make_unique<btDefaultCollisionConfiguration>();
  config->setPlaneConvexMultipointIterations();
  dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
  broadphase = std::make_unique<btDbvtBroadphase>();
  solver = std::make_unique<btMultiBodyConstraintSolver>();
  world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                     solver.get(), config.get());
  world->setGravity(btVector3(0, 0, -o.gravity));
  btContactSolverInfo& si = world->getSolverInfo();
  si.m_numIterations = o.solver_iterations;
  // Articulated warm starting: servo rows and multibody contacts start each step from 0.85 of
  // the last step's impulse. A servo holding a limb against gravity needs nearly the same
  // impulse every step; from zero, 15-30 iterations left the pad friction rows unconverged and
  // the box crept in the grasp by an amount that jumped with the iteration count.
  si.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_USE_WARMSTARTING |
                     SOLVER_USE_ARTICULATED_WARMSTARTING;
  si.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  si.m_timeStep = dt;
  world->getDispatchInfo().m_deterministicOverlappingPairs = true;

  // Multibody.
  mb = std::make_unique<btMultiBody>(kNumJoints, tree.bodies[0].mass, Bt(inertia_diag[0]),
                                     /*fixedBase=*/false, /*canSleep=*/false);
  for (int b = 1; b < nb; ++b) {
    const TreeBody& tb = tree.bodies[b];
    const Eigen::Matrix3d Rp = body_T_bt[tb.parent].linear();
    const Eigen::Matrix3d Rc = body_T_bt[b].linear();
    const Eigen::Matrix3d parent_to_this = Rc.transpose() * tb.placement.linear().transpose() * Rp;
    const Eigen::Vector3d axis = Rc.transpose() * tb.axis;
    const Eigen::Vector3d parent_com_to_pivot =
        Rp.transpose() * (tb.placement.translation() - tree.bodies[tb.parent].com);
    const Eigen::Vector3d pivot_to_com = Rc.transpose() * tb.com;
    mb->setupRevolute(b - 1, tb.mass, Bt(inertia_diag[b]), tb.parent - 1,
                      BtQ(Eigen::Quaterniond(parent_to_this).normalized()), Bt(axis),
                      Bt(parent_com_to_pivot), Bt(pivot_to_com), /*disableParentCollision=*/true);
    joint_link[tb.joint] = b - 1;
  }
  mb->finalizeMultiDof();
  mb->setLinearDamping(0.0);
  mb->setAngularDamping(0.0);
  mb->setHasSelfCollision(false);
  mb->setUseGyroTerm(true);
  mb->setMaxCoordinateVelocity(50.0);

  // Initial configuration: joints, then the base placed on the floor.
  std::vector<Eigen::Isometry3d> poses;
  tree.BodyPoses(Eigen::Isometry3d::Identity(), o.initial_q, &poses);
  auto link_pose = [&](int l) {
    return poses[tree.links[l].body] * tree.links[l].placement;
  };
  const Eigen::Vector3d rs = link_pose(r_sole).translation();
  const Eigen::Vector3d ls = link_pose(l_sole).translation();
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = -Eigen::Vector3d(0.5 * (rs.x() + ls.x()), 0.5 * (rs.y() + ls.y()),
                                        std::min(rs.z(), ls.z()));
  const Eigen::Isometry3d base_bt = base * body_T_bt[0];
  mb->setBasePos(Bt(base_bt.translation()));
  mb->setWorldToBaseRot(BtQ(Eigen::Quaterniond(base_bt.linear().transpose()).normalized()));
  mb->setBaseVel(btVector3(0, 0, 0));
  mb->setBaseOmega(btVector3(0, 0, 0));
  for (int j = 0; j < kNumJoints; ++j) {
    mb->setJointPos(joint_link[j], o.initial_q[j]);
    mb->setJointVel(joint_link[j], 0.0);
  }
  world->addMultiBody(mb.get());

  // Colliders: one compound per body (children in the Bullet link frame).
  const int r_hand_body = tree.links[r_contact].body;
  const int l_hand_body = tree.links[l_contact].body;
  const int r_foot_body = tree.links[r_sole].body;
  const int l_foot_body = tree.links[l_sole].body;
  // Distal link of each sensor: its own subtree if it has children, else the whole subtree of
  // the movable body it sits on (a leaf sensor frame marks the joint between body and parent).
  std::array<int, kNumFtSensors> distal_root{};
  for (int s = 0; s < kNumFtSensors; ++s) {
    bool has_children = false;
    for (const auto& l : tree.links) has_children |= (l.parent_link == ft_link[s]);
    distal_root[s] = has_children ? ft_link[s]
                                  : tree.FindLink(tree.bodies[tree.links[ft_link[s]].body].link_name);
  }
  colliders.resize(nb);
  child_sensor_mask.assign(nb, {});
  body_contact_force.assign(nb, 0.0);
  for (int b = 0; b < nb; ++b) {
    const TreeBody& tb = tree.bodies[b];
    const bool essential = b == r_hand_body || b == l_hand_body || b == r_foot_body ||
                           b == l_foot_body;
    // Every body gets a collider, because Bullet assigns a link's joint motor to the island of
    // the link's collider: a link without one would have its servo silently never solved. A
    // body that must not collide gets a 1 mm sphere that collides with nothing (mask 0).
    const bool collides = !tb.shapes.empty() && (o.collide_all_links || essential);
    auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false);
    if (!collides) {
      auto sphere = std::make_unique<btSphereShape>(0.001);
      compound->addChildShape(btTransform::getIdentity(), sphere.get());
      child_sensor_mask[b].push_back(0u);
      shapes.push_back(std::move(sphere));
    }
    for (const Shape& s : tb.shapes) {
      if (!collides) break;
      std::unique_ptr<btConvexShape> cs;
      if (s.type == Shape::Type::kBox) {
        cs = std::make_unique<btBoxShape>(Bt(0.5 * s.size));
        cs->setMargin(std::min(0.001, 0.25 * s.size.minCoeff()));
      } else if (s.type == Shape::Type::kCylinder) {
        cs = std::make_unique<btCylinderShapeZ>(btVector3(s.size[0], s.size[0], 0.5 * s.size[1]));
        cs->setMargin(std::min(0.001, 0.25 * std::min(s.size[0], s.size[1])));
      } else {
        cs = std::make_unique<btSphereShape>(s.size[0]);
      }
      compound->addChildShape(Bt(bt_T_body[b] * s.placement), cs.get());
      unsigned mask = 0;
      for (int k = 0; k < kNumFtSensors; ++k) {
        if (tree.LinkBelow(s.link, distal_root[k])) mask |= 1u << k;
      }
      child_sensor_mask[b].push_back(mask);
      shapes.push_back(std::move(cs));
    }
    auto col = std::make_unique<btMultiBodyLinkCollider>(mb.get(), b - 1);
    col->setCollisionShape(compound.get());
    shapes.push_back(std::move(compound));
    const bool pad = (b == r_hand_body || b == l_hand_body);
    if (pad) {
      // Rubber pad: soft contact. Bullet maps (k, d) to the contact row's ERP/CFM.
      col->setContactStiffnessAndDamping(0.25 * o.pad_stiffness, 0.25 * o.pad_damping);
      col->setFriction(o.box.enabled ? o.pad_friction / o.box.friction : o.pad_friction);
    } else if (b == r_foot_body || b == l_foot_body) {
      col->setFriction(o.foot_friction);
      // Rubber sole: a slightly compliant contact makes the two-feet load split well posed
      // (with rigid contacts and stiff servos it is statically indeterminate and the iterative
      // solver wanders between solutions).
      col->setContactStiffnessAndDamping(0.25 * o.foot_stiffness, 0.25 * o.foot_damping);
    } else {
      col->setFriction(1.0);
    }
    col->setRestitution(0.0);
    // Friction anchors: a sticking contact keeps its original anchor points and the friction
    // rows correct the tangential drift, so standing feet (and a held box) do not creep.
    col->setCollisionFlags(col->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
    world->addCollisionObject(col.get(), kGroupRobot, collides ? kGroupFloor | kGroupBox : 0);
    if (b == 0)
      mb->setBaseCollider(col.get());
    else
      mb->getLink(b - 1).m_collider = col.get();
    colliders[b] = std::move(col);
  }

  // Floor: a large static box whose top face is z = 0 (box-box contacts give exact face
  // manifolds, four corners per sole).
  if (o.floor_enabled) {
    auto shape = std::make_unique<btBoxShape>(btVector3(50.0, 50.0, 0.5));
    floor = std::make_unique<btCollisionObject>();
    floor->setCollisionShape(shape.get());
    floor->setWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(0, 0, -0.5)));
    floor->setFriction(1.0);
    floor->setRestitution(0.0);
    world->addCollisionObject(floor.get(), kGroupFloor, kGroupBox | kGroupRobot);
    shapes.push_back(std::move(shape));
  }

  // Box: body frame at its CoM with box axes; the shape is shifted so the CoM offset is real.
  if (o.box.enabled) {
    const Eigen::Vector3d size(o.box.size[0], o.box.size[1], o.box.size[2]);
    const Eigen::Vector3d off(o.box.com_offset[0], o.box.com_offset[1], o.box.com_offset[2]);
    box_com_in_frame = Eigen::Vector3d(0, 0, 0.5 * size.z()) + off;
    auto child = std::make_unique<btBoxShape>(Bt(0.5 * size));
    child->setMargin(0.001);
    auto compound = std::make_unique<btCompoundShape>(false);
    compound->addChildShape(btTransform(btQuaternion::getIdentity(), Bt(-off)), child.get());
    const double m = o.box.mass;
    // Inertia of a uniform box of that size, taken about the CoM (the offset is meant small).
    const btVector3 inertia(m / 12.0 * (size.y() * size.y() + size.z() * size.z()),
                            m / 12.0 * (size.x() * size.x() + size.z() * size.z()),
                            m / 12.0 * (size.x() * size.x() + size.y() * size.y()));
    Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
    frame.translation() = Eigen::Vector3d(o.box.pose[0], o.box.pose[1], 0.0);
    frame.linear() = Eigen::AngleAxisd(o.box.pose[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::Isometry3d com_pose = frame;
    com_pose.translation() += frame.linear() * box_com_in_frame;
    box_com_T_frame = Eigen::Isometry3d::Identity();
    box_com_T_frame.translation() = -box_com_in_frame;
    box_motion = std::make_unique<btDefaultMotionState>(Bt(com_pose));
    btRigidBody::btRigidBodyConstructionInfo ci(m, box_motion.get(), compound.get(), inertia);
    ci.m_friction = o.box.friction;
    ci.m_restitution = 0.0;
    ci.m_linearDamping = 0.0;
    ci.m_angularDamping = 0.0;
    box = std::make_unique<btRigidBody>(ci);
    box->setActivationState(DISABLE_DEACTIVATION);
    box->setCollisionFlags(box->getCollisionFlags() | btCollisionObject::CF_HAS_FRICTION_ANCHOR);
    world->addRigidBody(box.get(), kGroupBox, kGroupFloor | kGroupRobot);
    shapes.push_back(std::move(child));
    shapes.push_back(std::move(compound));
  }

  // Servos.
  for (int j = 0; j < kNumJoints; ++j) {
    use_motor[j] = o.servo_mode == BulletOptions::ServoMode::kMotor || j < 12;  // legs: 0..11
    effort[j] = tree.bodies[tree.joint_body[j]].effort * o.servo_torque_scale;
  }
  {
    // Floating-base mass matrix M (36 x 36, v = [base lin, base ang, joints], world axes) in
    // the initial posture, M = sum_b m_b Jv_b^T Jv_b + Jw_b^T I_b Jw_b, for the PD gains.
    std::vector<Eigen::Isometry3d> bp;
    tree.BodyPoses(Eigen::Isometry3d::Identity(), o.initial_q, &bp);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(6 + kNumJoints, 6 + kNumJoints);
    Eigen::MatrixXd Jv(3, 6 + kNumJoints), Jw(3, 6 + kNumJoints);
    for (int b = 0; b < nb; ++b) {
      const TreeBody& tb = tree.bodies[b];
      const Eigen::Vector3d c = bp[b] * tb.com;
      Jv.setZero();
      Jw.setZero();
      Jv.block<3, 3>(0, 0).setIdentity();
      const Eigen::Vector3d r = c - bp[0].translation();
      Jv.block<3, 3>(0, 3) << 0, r.z(), -r.y(), -r.z(), 0, r.x(), r.y(), -r.x(), 0;
      Jw.block<3, 3>(0, 3).setIdentity();
      for (int k = b; k > 0; k = tree.bodies[k].parent) {
        const Eigen::Vector3d a = bp[k].linear() * tree.bodies[k].axis;
        const int col = 6 + tree.bodies[k].joint;
        Jv.col(col) = a.cross(c - bp[k].translation());
        Jw.col(col) = a;
      }
      const Eigen::Matrix3d Iw = bp[b].linear() * tb.inertia * bp[b].linear().transpose();
      M += tb.mass * Jv.transpose() * Jv + Jw.transpose() * Iw * Jw;
    }
    const Eigen::MatrixXd Minv = M.inverse();
    const double w = 2.0 * M_PI * o.servo_bandwidth_hz;
    for (int j = 0; j < kNumJoints; ++j) {
      const double apparent = 1.0 / Minv(6 + j, 6 + j);
      kp[j] = apparent * w * w;
      kd[j] = 2.0 * o.servo_damping_ratio * apparent * w;
    }
  }
  motors.resize(kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) {
    if (!use_motor[j]) continue;
    auto m = std::make_unique<internal::ServoConstraint>(mb.get(), joint_link[j], effort[j] * dt);
    m->SetTarget(o.initial_q[j], o.servo_position_gain, 0.0, 1.0);
    world->addMultiBodyConstraint(m.get());
    motors[j] = std::move(m);
  }
  ref_prev = o.initial_q;
  target = o.initial_q;

  mb->forwardKinematics(scratch_q, scratch_m);
  mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
  world->updateAabbs();

  rng.seed(o.noise.seed);
  normal.reset();
  step = 0;
  waist_vel_start = WaistOriginVelocity();
  for (auto& f : acc_force) f.setZero();
  for (auto& f : acc_moment) f.setZero();
  acc_tau.fill(0.0);
  // Sample 0: the configured state with the robot's weight not yet on the sensors.
  FinishPeriod(o);
  return true;
}

void BulletBackend::Impl::PhysicsStep(const BulletOptions& o, double alpha) {
  const double inv_period = 1.0 / kControlPeriod;
  for (int j = 0; j < kNumJoints; ++j) {
    const double ref = ref_prev[j] + alpha * (target[j] - ref_prev[j]);
    const double vff = (target[j] - ref_prev[j]) * inv_period;
    if (use_motor[j]) {
      motors[j]->SetTarget(ref, o.servo_position_gain, vff, 1.0);
    } else {
      const int l = joint_link[j];
      double tau = kp[j] * (ref - mb->getJointPos(l)) + kd[j] * (vff - mb->getJointVel(l));
      tau = std::max(-effort[j], std::min(effort[j], tau));
      mb->addJointTorque(l, tau);
      acc_tau[j] += tau;
    }
  }
  world->stepSimulation(dt, 0, dt);
  ++physics_steps;

  for (int j = 0; j < kNumJoints; ++j) {
    if (use_motor[j]) acc_tau[j] += motors[j]->applied_impulse() / dt;
  }

  // Contact wrenches on the robot from the solver's impulses of this step.
  robot_contacts = 0;
  int box_floor = 0;
  const int nm = dispatcher->getNumManifolds();
  for (int i = 0; i < nm; ++i) {
    btPersistentManifold* man = dispatcher->getManifoldByIndexInternal(i);
    const int np = man->getNumContacts();
    if (np == 0) continue;
    const btCollisionObject* a = man->getBody0();
    const btCollisionObject* b = man->getBody1();
    if (box && floor &&
        ((a == box.get() && b == floor.get()) || (b == box.get() && a == floor.get()))) {
      for (int k = 0; k < np; ++k) {
        const btManifoldPoint& pt = man->getContactPoint(k);
        if (pt.getDistance() <= 0.001 && box_floor < TruthSample::kMaxContacts) {
          const btVector3& p =
              (a == floor.get()) ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB();
          truth.box_floor_contacts[box_floor++] = {p.x(), p.y(), p.z()};
        }
      }
      continue;
    }
    for (int side = 0; side < 2; ++side) {
      const btMultiBodyLinkCollider* col =
          btMultiBodyLinkCollider::upcast(side == 0 ? a : b);
      if (col == nullptr || col->m_multiBody != mb.get()) continue;
      const int body = col->m_link + 1;
      const std::vector<unsigned>& masks = child_sensor_mask[body];
      for (int k = 0; k < np; ++k) {
        const btManifoldPoint& pt = man->getContactPoint(k);
        ++robot_contacts;
        const int child = side == 0 ? pt.m_index0 : pt.m_index1;
        const unsigned mask =
            (child >= 0 && child < static_cast<int>(masks.size())) ? masks[child]
                                                                   : (masks.empty() ? 0u : masks[0]);
        if (mask == 0) {
          const btCollisionObject* other = side == 0 ? b : a;
          if (box && other == box.get() && pt.m_appliedImpulse > 0.0)
            body_contact_force[body] += pt.m_appliedImpulse / dt;
          continue;
        }
        // Impulse on body0 along +normal and +friction directions; body1 gets the opposite.
        btVector3 f = (pt.m_normalWorldOnB * pt.m_appliedImpulse +
                       pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                       pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2) /
                      dt;
        if (side == 1) f = -f;
        const Eigen::Vector3d fe = Ei(f);
        const Eigen::Vector3d pe =
            Ei(side == 0 ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
        for (int s = 0; s < kNumFtSensors; ++s) {
          if (mask & (1u << s)) {
            acc_force[s] += fe;
            acc_moment[s] += pe.cross(fe);
          }
        }
      }
    }
  }
  box_floor_contacts = box_floor;
  truth.num_box_floor_contacts = box_floor;
  double total = 0.0, largest_force = 0.0;
  int largest = -1;
  for (int body = 0; body < static_cast<int>(body_contact_force.size()); ++body) {
    const double f = body_contact_force[body];
    total += f;
    if (f > largest_force) {
      largest_force = f;
      largest = body;
    }
    body_contact_force[body] = 0.0;
  }
  if (total > body_contact_max) {
    body_contact_max = total;
    body_contact_body = largest;
  }
}

void BulletBackend::Impl::FinishPeriod(const BulletOptions& o) {
  mb->forwardKinematics(scratch_q, scratch_m);
  const NoiseOptions& nz = o.noise;
  const double inv_n = 1.0 / substeps;
  RobotSample& s = sample;
  s.step = step;
  s.stamp = step * kControlPeriod;
  // Fixed draw order: joints (q, dq, tau), F/T (force xyz, torque xyz per sensor), IMU.
  for (int j = 0; j < kNumJoints; ++j) {
    s.q[j] = mb->getJointPos(joint_link[j]) + N(nz.encoder_std);
    s.dq[j] = mb->getJointVel(joint_link[j]) + N(nz.joint_velocity_std);
    s.tau[j] = acc_tau[j] * inv_n + N(nz.joint_torque_std);
  }
  for (int k = 0; k < kNumFtSensors; ++k) {
    const Eigen::Isometry3d X = LinkPose(ft_link[k]);
    const Eigen::Vector3d F = acc_force[k] * inv_n;
    const Eigen::Vector3d M = acc_moment[k] * inv_n - X.translation().cross(F);
    const Eigen::Vector3d Fs = X.linear().transpose() * F;
    const Eigen::Vector3d Ms = X.linear().transpose() * M;
    s.ft[k].force = {Fs.x() + N(nz.force_std), Fs.y() + N(nz.force_std), Fs.z() + N(nz.force_std)};
    s.ft[k].torque = {Ms.x() + N(nz.torque_std), Ms.y() + N(nz.torque_std),
                      Ms.z() + N(nz.torque_std)};
  }
  const Eigen::Isometry3d W = LinkPose(waist_link);
  const Eigen::Matrix3d Rt = W.linear().transpose();
  const Eigen::Vector3d v_end = WaistOriginVelocity();
  const Eigen::Vector3d accel = (step == 0) ? Eigen::Vector3d::Zero()
                                            : Eigen::Vector3d((v_end - waist_vel_start) / kControlPeriod);
  waist_vel_start = v_end;
  const Eigen::Vector3d specific = Rt * (accel - Eigen::Vector3d(0, 0, -o.gravity));
  const Eigen::Vector3d gyro = Rt * Ei(mb->getBaseOmega());
  const Eigen::Vector3d dtheta(N(nz.orientation_std), N(nz.orientation_std), N(nz.orientation_std));
  Eigen::Quaterniond qo(W.linear());
  if (dtheta.norm() > 0.0) qo = qo * Eigen::Quaterniond(Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()));
  qo.normalize();
  if (qo.w() < 0) qo.coeffs() *= -1.0;
  s.imu_orientation = {qo.w(), qo.x(), qo.y(), qo.z()};
  s.imu_gyro = {gyro.x() + N(nz.gyro_std), gyro.y() + N(nz.gyro_std), gyro.z() + N(nz.gyro_std)};
  s.imu_accel = {specific.x() + N(nz.accel_std), specific.y() + N(nz.accel_std),
                 specific.z() + N(nz.accel_std)};

  // Truth (no noise).
  TruthSample& t = truth;
  t.step = step;
  t.stamp = s.stamp;
  t.base = ToPose(W);
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  for (int b = 0; b < nb; ++b) com += tree.bodies[b].mass * BtWorldPose(b).translation();
  t.com = ToVec(com / tree.total_mass);
  if (box) {
    const Eigen::Isometry3d frame = Ei(box->getWorldTransform()) * box_com_T_frame;
    t.box = ToPose(frame);
    t.box_mass = o.box.mass;
    t.box_com = ToVec(box_com_in_frame);
  }
  // The waist, not the chest: HRP-2 pitches its chest up to 60 deg (URDF limit), and a low grasp
  // needs 35-45 deg of it with the waist upright; that is reaching, not falling.
  const double tilt = std::acos(std::max(-1.0, std::min(1.0, W.linear()(2, 2))));
  t.fell = W.translation().z() < 0.4 || tilt > M_PI / 4.0;
  t.box_body_contact_force = body_contact_max;
  t.box_body_contact_link.fill('\0');
  if (body_contact_body >= 0) {
    const std::string& name = tree.bodies[body_contact_body].link_name;
    std::copy_n(name.begin(), std::min(name.size(), t.box_body_contact_link.size() - 1),
                t.box_body_contact_link.begin());
  }
  body_contact_max = 0.0;
  body_contact_body = -1;

  for (auto& f : acc_force) f.setZero();
  for (auto& f : acc_moment) f.setZero();
  acc_tau.fill(0.0);
}

BulletBackend::BulletBackend(const BulletOptions& options) : options_(options) {}
BulletBackend::~BulletBackend() = default;

bool BulletBackend::OnConfigure(JointLimitsTable* limits, std::array<double, kNumJoints>* initial,
                                std::string* error) {
  std::string why;
  if (!options_.IsValid(&why)) {
    if (error) *error = "BulletOptions: " + why;
    return false;
  }
  auto impl = std::make_unique<Impl>();
  if (!impl->Build(options_, error)) return false;
  for (int j = 0; j < kNumJoints; ++j) {
    const TreeBody& tb = impl->tree.bodies[impl->tree.joint_body[j]];
    (*limits)[j] = {tb.lower, tb.upper, tb.velocity};
  }
  *initial = options_.initial_q;
  impl_ = std::move(impl);
  return true;
}

void BulletBackend::OnRead(RobotSample* sample) { *sample = impl_->sample; }

void BulletBackend::OnTargets(const std::array<double, kNumJoints>& q) { impl_->target = q; }

bool BulletBackend::OnAdvance() {
  Impl& m = *impl_;
  for (int k = 1; k <= m.substeps; ++k) {
    m.PhysicsStep(options_, static_cast<double>(k) / m.substeps);
  }
  m.ref_prev = m.target;
  ++m.step;
  m.FinishPeriod(options_);
  return true;
}

bool BulletBackend::Truth(TruthSample* truth) {
  if (!impl_ || truth == nullptr) return false;
  *truth = impl_->truth;
  return true;
}

BulletSummary BulletBackend::summary() const {
  BulletSummary s;
  if (impl_) {
    s.physics_steps = impl_->physics_steps;
    s.robot_contacts = impl_->robot_contacts;
    s.box_floor_contacts = impl_->box_floor_contacts;
  }
  return s;
}

int BulletBackend::FrameIndex(const std::string& link_name) const {
  return impl_ ? impl_->tree.FindLink(link_name) : -1;
}

Pose BulletBackend::FramePose(int frame_index) const {
  if (!impl_ || frame_index < 0 || frame_index >= static_cast<int>(impl_->tree.links.size()))
    return Pose();
  return ToPose(impl_->LinkPose(frame_index));
}

double BulletBackend::robot_mass() const { return impl_ ? impl_->tree.total_mass : 0.0; }

double BulletBackend::time() const { return impl_ ? impl_->step * kControlPeriod : 0.0; }

}  // namespace sim
}  // namespace pivot
