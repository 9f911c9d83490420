#include "synthetic.h"

#include <random>
#include <stdexcept>

#include <Eigen/Dense>

namespace pivot::estimation::synthetic {

namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace

Config::Config() : truth(PaperTruth(model)) {}

ObjectParameters PaperTruth(const EstimationModel& model) {
  ObjectParameters p;
  p.mass = 3.0;
  p.com = Eigen::Vector3d(0.01, -0.02, 0.6);
  p.grasp[kRight].contact_point = model.NominalContactPoint(kRight) + Eigen::Vector3d(0.004, 0.002, -0.003);
  p.grasp[kRight].rotation = Eigen::Vector3d(0.012, -0.008, 0.015);
  p.grasp[kLeft].contact_point = model.NominalContactPoint(kLeft) + Eigen::Vector3d(-0.003, -0.002, 0.005);
  p.grasp[kLeft].rotation = Eigen::Vector3d(-0.010, 0.014, -0.006);
  return p;
}

std::vector<Sample> Generate(const Config& c) {
  const pivot_geometry::BoxGeometry box(c.model.box_dx, c.model.box_dy, c.model.box_dz);
  const pivot_geometry::SequencePrediction pred =
      pivot_geometry::PredictSequence(box, c.initial, c.steps);
  if (!pred.ok) throw std::runtime_error("synthetic: bad sequence: " + pred.error);
  const pivot_geometry::BoxTrajectory& traj = pred.trajectory;
  const double t_seq = traj.duration();
  const double t_end = c.rest_before_s + t_seq + c.rest_after_s;
  const ObjectParameters& truth = c.truth;
  const Eigen::Vector3d weight(0.0, 0.0, -truth.mass * c.model.gravity);

  std::mt19937 rng(c.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto noise3 = [&](double s) { return Eigen::Vector3d(s * n01(rng), s * n01(rng), s * n01(rng)); };

  std::vector<Sample> out;
  const int n = static_cast<int>(t_end / c.dt + 0.5);
  out.reserve(n);
  for (int k = 0; k < n; ++k) {
    const double t = k * c.dt;
    Sample s;
    s.t = t;
    Eigen::Isometry3d T_WB = pivot_geometry::BoxPose3::FromFloor(c.initial).ToIsometry();
    bool pivot = false;
    Vertex v = Vertex::kNearRight;
    const double ts = t - c.rest_before_s;
    if (ts >= t_seq) {
      T_WB = pivot_geometry::BoxPose3::FromFloor(pred.final_pose).ToIsometry();
      s.phase = Phase::kResting;
    } else if (ts >= 0.0) {
      const int idx = traj.SegmentIndexAt(ts);
      const pivot_geometry::Segment& seg = traj.segments()[idx];
      T_WB = pivot_geometry::BoxPoseAt(seg, ts - seg.t_start).ToIsometry();
      switch (seg.step.type) {
        case pivot_geometry::StepType::kIncline: s.phase = Phase::kInclined; break;
        case pivot_geometry::StepType::kRotate: s.phase = Phase::kRotating; break;
        case pivot_geometry::StepType::kStep: s.phase = Phase::kResting; break;
      }
      pivot = s.phase != Phase::kResting;
      v = seg.step.vertex;
    } else {
      s.phase = Phase::kResting;
    }
    if (c.lifted) {
      // Lift the box 5 cm and sway it a little so the CoM is excited in all directions.
      Eigen::Isometry3d lift = Eigen::Isometry3d::Identity();
      lift.translation() = Eigen::Vector3d(0.0, 0.0, 0.05);
      const Eigen::Vector3d centre = T_WB * Eigen::Vector3d(0, 0, 0.6);
      Eigen::Isometry3d sway = Eigen::Isometry3d::Identity();
      sway.linear() = (Eigen::AngleAxisd(0.08 * std::sin(1.3 * t), Eigen::Vector3d::UnitX()) *
                       Eigen::AngleAxisd(0.08 * std::sin(0.7 * t), Eigen::Vector3d::UnitY()))
                          .toRotationMatrix();
      sway.translation() = centre - sway.linear() * centre;
      T_WB = lift * sway * T_WB;
      s.phase = Phase::kFree;
      pivot = false;
    }
    if (pivot && c.give_vertex) s.vertex = v;

    Eigen::Vector3d p[2];
    Eigen::Matrix3d R[2];
    for (int h = 0; h < 2; ++h) {
      const Eigen::Isometry3d T_WH = HandPoseFromBox(c.model, static_cast<Hand>(h), T_WB, truth.grasp[h]);
      p[h] = T_WH.translation();
      R[h] = T_WH.linear();
    }
    const Eigen::Vector3d p_g = T_WB * truth.com;
    // Squeeze along the line between the contacts: zero net force and zero net moment.
    const Eigen::Vector3d e = (p[kLeft] - p[kRight]).normalized();
    Eigen::Vector3d f[2] = {c.squeeze_n * e, -c.squeeze_n * e};
    Eigen::Vector3d tau[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    if (pivot || c.lifted) {
      // Load share u (6) by minimum norm. Pivot: moments about nu balance gravity (floor
      // reaction at nu takes the net force). Lifted: forces and moments about p_g balance.
      // Lifted, two point contacts cannot resist a moment about the line through them, so the
      // right hand also applies a torque there (pads transmit torque).
      const Eigen::Vector3d o = pivot ? Eigen::Vector3d(T_WB * c.model.BottomVertex(v)) : p_g;
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(c.lifted ? 6 : 3, c.lifted ? 9 : 6);
      Eigen::VectorXd rhs(A.rows());
      A.block(0, 0, 3, 3) = Skew(p[kRight] - o);
      A.block(0, 3, 3, 3) = Skew(p[kLeft] - o);
      rhs.head(3) = -(p_g - o).cross(weight);
      if (c.lifted) {
        A.block(0, 6, 3, 3).setIdentity();
        A.block(3, 0, 3, 3).setIdentity();
        A.block(3, 3, 3, 3).setIdentity();
        rhs.tail(3) = -weight;
      }
      const Eigen::VectorXd u = A.completeOrthogonalDecomposition().solve(rhs);
      f[kRight] += u.head(3);
      f[kLeft] += u.segment(3, 3);
      if (c.lifted) tau[kRight] = u.tail(3);
    } else {
      f[kRight].z() += c.rest_lift_n;
      f[kLeft].z() += c.rest_lift_n;
    }
    for (int h = 0; h < 2; ++h) {
      HandMeasurement& m = s.hand[h];
      m.position = p[h] + noise3(c.position_std_m);
      const Eigen::Vector3d dr = noise3(c.rotation_std_rad);
      const Eigen::Matrix3d Rn =
          R[h] * (dr.norm() > 0 ? Eigen::AngleAxisd(dr.norm(), dr.normalized()).toRotationMatrix()
                                : Eigen::Matrix3d::Identity());
      m.orientation = Eigen::Quaterniond(Rn);
      m.force = f[h] + noise3(c.force_std_n);
      m.torque = tau[h] + noise3(c.torque_std_nm);
    }
    if (c.outlier_fraction > 0.0 && u01(rng) < c.outlier_fraction) {
      s.hand[kRight].force += c.outlier_n * Eigen::Vector3d(0.3, -0.5, 0.81).normalized();
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace pivot::estimation::synthetic
