// Shared helpers of the control tests: the model, the paper's grasp targets, and a kinematic
// "plant" for closed-loop tests (perfect position servos, spring pads on a box that follows the
// plan and slides freely along its own y so both hands feel the same squeeze).
#pragma once

#include <algorithm>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pivot/control/pivot_controller.h"
#include "pivot/pivot_geometry/box_geometry.h"
#include "pivot/robot_model/model.h"

namespace pivot::control::testing {

inline const robot_model::Model& TheModel() {
  static const robot_model::Model model = robot_model::LoadModel(robot_model::DefaultUrdfPath());
  return model;
}

// Targets of a standing grasp: feet where they are in `ik`, hands on a box centred at box_x.
inline WholeBodyTargets GraspTargets(const WholeBodyIk& ik, double box_x, double height = 0.62) {
  WholeBodyTargets t;
  t.right_foot = ik.FramePose(ik.right_foot_frame());
  t.left_foot = ik.FramePose(ik.left_foot_frame());
  t.right_hand.linear() = pivot_geometry::GraspPadRotation(true);
  t.right_hand.translation() = Eigen::Vector3d(box_x, -0.175, height);
  t.left_hand.linear() = pivot_geometry::GraspPadRotation(false);
  t.left_hand.translation() = Eigen::Vector3d(box_x, 0.175, height);
  t.com_reference = 0.5 * (t.right_foot.translation() + t.left_foot.translation()).head<2>();
  t.waist_height = ik.FramePose(ik.waist_frame()).translation().z();
  return t;
}

// Closed-loop kinematic plant for PivotController.
class KinematicPlant {
 public:
  explicit KinematicPlant(const robot_model::Model& m)
      : model_(m), data_(m), q_(robot_model::StandingConfiguration(m, robot_model::Model::HalfSitting())),
        rw_(m.FrameIndex("r_wrist_ft")), lw_(m.FrameIndex("l_wrist_ft")),
        rp_(m.FrameIndex("r_hand_contact")), lp_(m.FrameIndex("l_hand_contact")) {}

  double pad_stiffness = 2500.0;     // N/m per pad
  double hand_vertical_load = 0.0;   // N pulling each hand down while squeezed (box weight share)
  // false: the box slides freely between the pads, which then press equally (half the summed
  // compression each). true: floor friction holds it, so each pad presses by its own
  // compression, as on a box resting on the floor that the squeeze does not move.
  bool floor_holds_box = false;
  // Stiffness of the left pad when the floor holds the box, N/m; 0: pad_stiffness. A softer one
  // stands for a box that slides away from the left hand as it presses (its trim then ends at
  // max_left_trim with the force short of f_xd).
  double left_pad_stiffness = 0.0;
  double t = 0.0;

  // The reference robot of the controller is taken as the true robot (perfect servos and base
  // estimate): joints = command, base = controller's reference base.
  void Apply(const PivotController& c, const ControllerOutputs& out) {
    q_ = c.ik().q();
    q_.tail<robot_model::kNumJoints>() = out.q_command;
  }

  // Sensors for the next cycle, with the box at the controller's planned pose.
  ControllerInputs Sense(const PivotController& c, const pivot_geometry::BoxGeometry& box,
                         const pivot_geometry::BoxPose3& box_pose, double grasp_height) {
    robot_model::ForwardKinematics(model_, q_, &data_);
    ControllerInputs in;
    in.t = t;
    in.q_measured = q_.tail<robot_model::kNumJoints>();
    in.base_pose.setIdentity();
    in.base_pose.translation() = q_.head<3>();
    in.base_pose.linear() = robot_model::BaseOrientation(q_).toRotationMatrix();
    const Eigen::Vector3d n_r = box_pose.rotation * Eigen::Vector3d::UnitY();
    const Eigen::Vector3d face_r = box_pose * box.GraspPoint(true, grasp_height);
    const Eigen::Vector3d face_l = box_pose * box.GraspPoint(false, grasp_height);
    const Eigen::Vector3d pr = data_.frame_pose[rp_].translation();
    const Eigen::Vector3d pl = data_.frame_pose[lp_].translation();
    const double d_r = (pr - face_r).dot(n_r);   // penetration of the right pad
    const double d_l = (face_l - pl).dot(n_r);   // of the left pad (press direction -n_r)
    squeeze = std::max(0.0, 0.5 * pad_stiffness * (d_r + d_l));
    const double f_r = floor_holds_box ? std::max(0.0, pad_stiffness * d_r) : squeeze;
    const double k_l = left_pad_stiffness > 0.0 ? left_pad_stiffness : pad_stiffness;
    const double f_l = floor_holds_box ? std::max(0.0, k_l * d_l) : squeeze;
    Eigen::Vector3d F_r = -f_r * n_r, F_l = f_l * n_r;  // on the robot
    if (f_r > 0.0 && f_l > 0.0) {
      F_r.z() -= hand_vertical_load;
      F_l.z() -= hand_vertical_load;
    }
    in.wrench_right.setZero();
    in.wrench_left.setZero();
    in.wrench_right.head<3>() = data_.frame_pose[rw_].linear().transpose() * F_r;
    in.wrench_left.head<3>() = data_.frame_pose[lw_].linear().transpose() * F_l;
    in.box_estimate = box_pose.ToIsometry();
    in.box_estimate_valid = true;
    (void)c;
    t += 0.005;
    return in;
  }

  double squeeze = 0.0;
  const robot_model::ConfigVector& q() const { return q_; }
  void set_q(const robot_model::ConfigVector& q) { q_ = q; }

 private:
  const robot_model::Model& model_;
  robot_model::Data data_;
  robot_model::ConfigVector q_;
  int rw_, lw_, rp_, lp_;
};

}  // namespace pivot::control::testing
