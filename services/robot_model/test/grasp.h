// The paper's grasp posture as IK targets (shared by the IK and allocation tests).
#pragma once

#include <vector>

#include "pivot/robot_model/ik.h"

namespace pivot::robot_model::testing {

// Hands at 0.62 m height, 0.35 m apart in y, `x` in front of mid-feet, palms facing each other.
inline std::vector<IkTarget> GraspTargets(const Model& m, double x) {
  return {IkTarget::PositionAxis(m.FrameIndex("r_hand_contact"), Eigen::Vector3d(x, -0.175, 0.62),
                                 Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()),
          IkTarget::PositionAxis(m.FrameIndex("l_hand_contact"), Eigen::Vector3d(x, 0.175, 0.62),
                                 Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY())};
}

// Fixed base, legs, chest, neck and hands locked: only the six arm joints of each arm move.
inline IkOptions ArmsOnlyOptions() {
  IkOptions o;
  o.fixed_base = true;
  for (int j = 0; j < 16; ++j) o.locked.set(j);
  o.locked.set(22);  // rh
  o.locked.set(29);  // lh
  return o;
}

}  // namespace pivot::robot_model::testing
