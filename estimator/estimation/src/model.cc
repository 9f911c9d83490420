#include "pivot/estimation/model.h"

#include <cmath>
#include <sstream>

#include "pivot/estimation/sample.h"

namespace pivot::estimation {

const char* HandName(Hand h) { return h == kRight ? "right" : "left"; }

const char* PhaseName(Phase p) {
  switch (p) {
    case Phase::kResting: return "resting";
    case Phase::kInclined: return "inclined";
    case Phase::kRotating: return "rotating";
    case Phase::kFree: return "free";
    case Phase::kUnknown: return "unknown";
  }
  return "invalid";
}

namespace {
bool Fail(std::string* why, const std::string& msg) {
  if (why != nullptr) *why = msg;
  return false;
}
}  // namespace

bool EstimationModel::IsValid(std::string* why) const {
  std::string geometry_why;
  if (!pivot_geometry::BoxGeometry::Validate(box_dx, box_dy, box_dz, &geometry_why)) {
    return Fail(why, "EstimationModel: " + geometry_why);
  }
  if (!std::isfinite(grasp_height) || grasp_height <= 0.0 || grasp_height > box_dz) {
    std::ostringstream os;
    os << "EstimationModel.grasp_height must be in (0, box_dz = " << box_dz << "], got "
       << grasp_height;
    return Fail(why, os.str());
  }
  if (!std::isfinite(nominal_mass) || nominal_mass <= 0.0) {
    return Fail(why, "EstimationModel.nominal_mass must be finite and > 0");
  }
  if (!std::isfinite(gravity) || gravity <= 0.0) {
    return Fail(why, "EstimationModel.gravity must be finite and > 0");
  }
  for (int i = 0; i < 3; ++i) {
    if (std::isinf(nominal_com[i])) return Fail(why, "EstimationModel.nominal_com is infinite");
  }
  for (int h = 0; h < 2; ++h) {
    const Eigen::Matrix3d& R = nominal_grasp_rotation[h];
    if (!R.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        R.determinant() < 0.0) {
      return Fail(why, std::string("EstimationModel.nominal_grasp_rotation[") +
                           HandName(static_cast<Hand>(h)) + "] is not a rotation matrix");
    }
  }
  return true;
}

Eigen::Vector3d EstimationModel::NominalCom() const {
  Eigen::Vector3d c(0.0, 0.0, 0.5 * box_dz);
  for (int i = 0; i < 3; ++i) {
    if (!std::isnan(nominal_com[i])) c[i] = nominal_com[i];
  }
  return c;
}

Eigen::Vector3d EstimationModel::BottomVertex(Vertex v) const {
  return pivot_geometry::BoxGeometry(box_dx, box_dy, box_dz).BottomVertex(v);
}

ObjectParameters EstimationModel::Nominal() const {
  ObjectParameters p;
  p.mass = nominal_mass;
  p.com = NominalCom();
  for (int h = 0; h < 2; ++h) {
    p.grasp[h].contact_point = NominalContactPoint(static_cast<Hand>(h));
    p.grasp[h].rotation.setZero();
  }
  return p;
}

Eigen::Matrix3d GraspRotation(const EstimationModel& model, Hand hand,
                              const GraspOffset& offset) {
  const double angle = offset.rotation.norm();
  Eigen::Matrix3d E = Eigen::Matrix3d::Identity();
  if (angle > 0.0) E = Eigen::AngleAxisd(angle, offset.rotation / angle).toRotationMatrix();
  return model.nominal_grasp_rotation[hand] * E;
}

Eigen::Isometry3d BoxPoseFromHand(const EstimationModel& model, Hand hand,
                                  const Eigen::Isometry3d& T_WH, const GraspOffset& offset) {
  Eigen::Isometry3d T_BH = Eigen::Isometry3d::Identity();
  T_BH.linear() = GraspRotation(model, hand, offset);
  T_BH.translation() = offset.contact_point;
  return T_WH * T_BH.inverse();
}

Eigen::Isometry3d BoxPoseFromHands(const EstimationModel& model, const Eigen::Isometry3d& T_WR,
                                   const Eigen::Isometry3d& T_WL,
                                   const std::array<GraspOffset, 2>& offsets) {
  const Eigen::Isometry3d a = BoxPoseFromHand(model, kRight, T_WR, offsets[kRight]);
  const Eigen::Isometry3d b = BoxPoseFromHand(model, kLeft, T_WL, offsets[kLeft]);
  const Eigen::AngleAxisd rel(Eigen::Matrix3d(a.linear().transpose() * b.linear()));
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = a.linear() * Eigen::AngleAxisd(0.5 * rel.angle(), rel.axis()).toRotationMatrix();
  out.translation() = 0.5 * (a.translation() + b.translation());
  return out;
}

Eigen::Isometry3d HandPoseFromBox(const EstimationModel& model, Hand hand,
                                  const Eigen::Isometry3d& T_WB, const GraspOffset& offset) {
  Eigen::Isometry3d T_BH = Eigen::Isometry3d::Identity();
  T_BH.linear() = GraspRotation(model, hand, offset);
  T_BH.translation() = offset.contact_point;
  return T_WB * T_BH;
}

}  // namespace pivot::estimation
