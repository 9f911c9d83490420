#include "servo_constraint.h"

#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletDynamics/Featherstone/btMultiBodySolverConstraint.h>

namespace pivot::sim::internal {

ServoConstraint::ServoConstraint(btMultiBody* body, int link, btScalar max_impulse)
    : btMultiBodyConstraint(body, /*bodyB=*/nullptr, link, /*linkB=*/-1, /*numRows=*/1,
                            /*isUnilateral=*/false, MULTIBODY_CONSTRAINT_1DOF_JOINT_MOTOR) {
  m_maxAppliedImpulse = max_impulse;
}

void ServoConstraint::finalizeMultiDof() {
  allocateJacobiansMultiDof();
  // The row's Jacobian selects the joint's own coordinate (after the 6 base coordinates).
  for (int i = 0; i < m_jacSizeBoth; ++i) jacobianA(0)[i] = 0;
  jacobianA(0)[6 + m_bodyA->getLink(m_linkA).m_dofOffset] = 1;
  m_numDofsFinalized = m_jacSizeBoth;
}

int ServoConstraint::getIslandIdA() const {
  // The island the joint's link is solved in; every link has a collider (see bullet_backend.cc).
  const btMultiBodyLinkCollider* col = m_bodyA->getLink(m_linkA).m_collider;
  if (col == nullptr) col = m_bodyA->getBaseCollider();
  return col ? col->getIslandTag() : -1;
}

void ServoConstraint::createConstraintRows(btMultiBodyConstraintArray& rows,
                                           btMultiBodyJacobianData& data,
                                           const btContactSolverInfo& info) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  const btScalar q = m_bodyA->getJointPos(m_linkA);
  const btScalar qd = m_bodyA->getJointVel(m_linkA);
  const btScalar desired_rate = kp_ * (q_ref_ - q) / info.m_timeStep + qd + kd_ * (v_ff_ - qd);

  btMultiBodySolverConstraint& row = rows.expandNonInitializing();
  // No body B: the row's other side is the world's fixed solver body, which has zero inverse
  // mass; with zero normals its terms vanish exactly.
  row.m_solverBodyIdA = data.m_fixedBodyId;
  row.m_solverBodyIdB = data.m_fixedBodyId;
  const btVector3 zero(0, 0, 0);
  fillMultiBodyConstraint(row, data, jacobianA(0), /*jacOrgB=*/nullptr, zero, zero, zero, zero,
                          /*posError=*/0, info, -m_maxAppliedImpulse, m_maxAppliedImpulse,
                          /*angConstraint=*/false, /*relaxation=*/1, /*isFriction=*/false,
                          desired_rate);
  row.m_orgConstraint = this;
  row.m_orgDofIndex = 0;
  // As btMultiBodyJointMotor: the written-back constraint torque on the link is about the axis.
  const btMultibodyLink& link = m_bodyA->getLink(m_linkA);
  row.m_relpos1CrossNormal = quatRotate(link.m_cachedWorldTransform.getRotation(), link.m_axes[0].m_topVec);
  row.m_contactNormal1.setZero();
  row.m_contactNormal2.setZero();
  row.m_relpos2CrossNormal.setZero();
  row.m_angularComponentB.setZero();
}

}  // namespace pivot::sim::internal
