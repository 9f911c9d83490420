// ServoConstraint: the implicit position servo of one revolute joint, as a one-row Bullet
// multibody constraint acting on that joint's coordinate only.
//
// Why not btMultiBodyJointMotor: Bullet's motor is built as a constraint between the multibody
// and itself (body B = body A, link B = the parent link) with an all-zero B Jacobian. The solver
// then treats the row as a two-body row: it computes the velocity response to a unit impulse
// (an O(links) articulated-body pass) once for each side every physics step, and every solver
// iteration multiplies and applies the zero B half as well. With 30 servos that is more than a
// third of a physics step. This constraint has no body B (the world's fixed solver body takes
// its place, with zero normals), so each row costs half as much; the B terms it drops were
// exact zeros, so the dynamics are those of btMultiBodyJointMotor (Bullet 3.24 applies a
// solved row as velocity change, the row's impulse times its unit-impulse response; the
// constraint forces it also writes back only feed joint-feedback sensors). Results differ from
// the motor's in the last bit only, by the order of floating-point sums.
//
// Law (the one btMultiBodyJointMotor implements, with its erp = 1 and no rhs clamp): the row
// drives the joint rate qd towards
//   qd* = kp (q_ref - q) / dt + qd + kd (v_ff - qd)
// with the impulse bounded by +- max_impulse (torque limit x dt). The applied impulse of the
// last step is read back with applied_impulse() (Bullet writes it through
// internalSetAppliedImpulse at the end of each solve).
#pragma once

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

namespace pivot::sim::internal {

class ServoConstraint : public btMultiBodyConstraint {
 public:
  // `link` is the Bullet link index of a revolute joint of `body` (one dof).
  ServoConstraint(btMultiBody* body, int link, btScalar max_impulse);

  void SetTarget(btScalar q_ref, btScalar kp, btScalar v_ff, btScalar kd) {
    q_ref_ = q_ref;
    kp_ = kp;
    v_ff_ = v_ff;
    kd_ = kd;
  }
  btScalar applied_impulse() { return getAppliedImpulse(0); }

  // btMultiBodyConstraint.
  void finalizeMultiDof() override;
  int getIslandIdA() const override;
  int getIslandIdB() const override { return getIslandIdA(); }
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;
  void debugDraw(btIDebugDraw*) override {}

 private:
  btScalar q_ref_ = 0, kp_ = 0, v_ff_ = 0, kd_ = 1;
};


}  // namespace pivot::sim::internal
