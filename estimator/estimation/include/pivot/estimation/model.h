#pragma once
// Immutable model of the pivot estimation problem: box geometry, nominal grasp, gravity, and the
// unknowns' layout. No DDS types (DESIGN §1).
//
// Frames (the conventions of pivot_geometry, box_geometry.h):
//  * World W: floor is z = 0, z up, gravity (0, 0, -g).
//  * Box B: origin at the centre of the bottom face, x forward (depth dx), y left (width dy),
//    z up (height dz). Bottom vertices near_right = (-dx/2, -dy/2, 0) etc.
//  * Hand contact frame H_i (i = right, left): the frame the kinematics reports for the hand's
//    contact point (position = the pad's contact point, orientation = whatever the kinematics
//    uses for that frame). The *nominal grasp frame* G_i is the pose H_i would have in the box
//    frame at the nominal grasp: origin NominalContactPoint(i) (side face, mid-depth,
//    grasp_height), orientation nominal_grasp_rotation[i] (R_BG).
//  * Grasp offset of hand i (the unknown): the actual pose of H_i in B is
//      R_BH = R_BG * Exp(rotation),  p_BH = contact_point,
//    i.e. `contact_point` is the contact point in the box frame (not a delta) and `rotation` is a
//    small angle-axis rotation of the hand frame relative to its nominal orientation, expressed
//    in the nominal grasp frame.

#include <array>
#include <limits>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pivot/pivot_geometry/box_geometry.h"

namespace pivot::estimation {

using pivot_geometry::Vertex;

enum Hand : int { kRight = 0, kLeft = 1 };
const char* HandName(Hand h);  // "right", "left"

// Grasp offset of one hand (see the frame notes above).
struct GraspOffset {
  Eigen::Vector3d contact_point = Eigen::Vector3d::Zero();  // p_BH, metres, box frame
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();       // angle-axis, radians, frame G
};

// Physical unknowns of the object (what the estimator identifies).
struct ObjectParameters {
  double mass = 0.0;                                  // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // centre of mass, box frame, metres
  std::array<GraspOffset, 2> grasp;                   // indexed by Hand
};

struct EstimationModel {
  // Box size (metres): depth x, width y, height z. Default: the paper's box (§5).
  double box_dx = 0.2;
  double box_dy = 0.35;
  double box_dz = 1.2;
  // Nominal grasp: contact on the side faces (right = -y, left = +y), mid-depth, this height
  // above the bottom face. Default 0.62 m (paper §5).
  double grasp_height = 0.62;
  // Orientation of the nominal grasp frame G_i in the box frame (R_BG), indexed by Hand.
  // Default identity: at the nominal grasp the hand contact frame is aligned with the box frame.
  // Must match the convention of the kinematics that produces the hand poses.
  std::array<Eigen::Matrix3d, 2> nominal_grasp_rotation = {Eigen::Matrix3d::Identity(),
                                                           Eigen::Matrix3d::Identity()};
  // Nominal mass from the plan (kg), the prior's mean. Default 3 kg (paper §5).
  double nominal_mass = 3.0;
  // Nominal CoM in the box frame; NaN components mean "geometric centre" (0, 0, dz/2).
  Eigen::Vector3d nominal_com = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double gravity = 9.81;  // m/s^2, > 0

  bool IsValid(std::string* why) const;

  Eigen::Vector3d NominalContactPoint(Hand h) const {
    return Eigen::Vector3d(0.0, h == kRight ? -0.5 * box_dy : 0.5 * box_dy, grasp_height);
  }
  Eigen::Vector3d NominalCom() const;
  Eigen::Vector3d BottomVertex(Vertex v) const;
  // The parameters the estimator starts from and its priors are centred on: nominal mass and
  // CoM, grasp at the nominal contact points with zero rotation.
  ObjectParameters Nominal() const;
};

// ---- Box pose from hand poses and grasp offsets (for the controller) -----------------------
//
// A hand rigidly holding the box at grasp offset o sees the box at
//   T_WB = T_WH * T_BH^{-1},  T_BH = (R_BG * Exp(o.rotation), o.contact_point).
// BoxPoseFromHand gives that for one hand. BoxPoseFromHands fuses both: position = mean of the
// two implied box origins, rotation = R_right * Exp(0.5 * Log(R_right^T R_left)) (the geodesic
// midpoint). With the estimated offsets this is the box pose the controller and the gateway
// report; with the nominal offsets (ObjectParameters from Nominal()) it is the plan's view.
// Inputs must be finite and rotations orthonormal (not checked: this runs on the 5 ms thread;
// allocation-free).
Eigen::Isometry3d BoxPoseFromHand(const EstimationModel& model, Hand hand,
                                  const Eigen::Isometry3d& T_WH, const GraspOffset& offset);
Eigen::Isometry3d BoxPoseFromHands(const EstimationModel& model, const Eigen::Isometry3d& T_WR,
                                   const Eigen::Isometry3d& T_WL,
                                   const std::array<GraspOffset, 2>& offsets);
// The inverse: where hand `hand` is when the box is at T_WB (hand targets, synthetic data).
Eigen::Isometry3d HandPoseFromBox(const EstimationModel& model, Hand hand,
                                  const Eigen::Isometry3d& T_WB, const GraspOffset& offset);
// R_BH of a grasp offset: R_BG * Exp(rotation).
Eigen::Matrix3d GraspRotation(const EstimationModel& model, Hand hand, const GraspOffset& offset);

}  // namespace pivot::estimation
