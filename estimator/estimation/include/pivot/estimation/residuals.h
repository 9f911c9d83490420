#pragma once
// Templated residual functors of the estimator (Ceres autodiff). Public so that tests can
// gradient-check them and other tools can reuse them. Every residual is whitened (divided by its
// measurement standard deviation), so a robust loss scale is in units of sigma.
//
// Parameter blocks (the Estimator's layout):
//   mass[1]           kg
//   moment[3]         first mass moment h = M * p_g in the box frame, kg m (p_g = h / M is the
//                     CoM). The moment balances are linear in (M, h) for fixed grasp geometry,
//                     so a residual linearised before M is known (marginalisation) stays exact
//                     in these coordinates; with (M, p_g) the frozen product M p_g biases M.
//   grasp_i[6]        hand i's grasp offset: [0..2] contact point in the box frame (m),
//                     [3..5] angle-axis rotation relative to the nominal grasp frame (rad)
//   nu[2]             world x, y of the pivot vertex of one pivot episode; its z is 0 (the box
//                     touches the floor at nu)
//
// Box point x_B seen through hand i: x_W = p_WH + R_WH Exp(d)^T R_BG^T (x_B - c).

#include <array>

#include <Eigen/Core>
#include <ceres/rotation.h>

namespace pivot::estimation {

// Everything about one hand in one sample that does not depend on the unknowns.
struct HandData {
  Eigen::Matrix3d R_WH = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_WH = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_BG = Eigen::Matrix3d::Identity();  // nominal grasp rotation
  Eigen::Vector3d force = Eigen::Vector3d::Zero();     // on the box, world
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();    // on the box about p_WH, world
};

namespace internal {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

// M v and M^T v for a constant matrix: double x Jet products only (cheaper than Jet x Jet).
template <typename T>
Vec3<T> Mul(const Eigen::Matrix3d& M, const Vec3<T>& v) {
  return Vec3<T>(M(0, 0) * v[0] + M(0, 1) * v[1] + M(0, 2) * v[2],
                 M(1, 0) * v[0] + M(1, 1) * v[1] + M(1, 2) * v[2],
                 M(2, 0) * v[0] + M(2, 1) * v[1] + M(2, 2) * v[2]);
}
template <typename T>
Vec3<T> MulT(const Eigen::Matrix3d& M, const Vec3<T>& v) {
  return Vec3<T>(M(0, 0) * v[0] + M(1, 0) * v[1] + M(2, 0) * v[2],
                 M(0, 1) * v[0] + M(1, 1) * v[1] + M(2, 1) * v[2],
                 M(0, 2) * v[0] + M(1, 2) * v[1] + M(2, 2) * v[2]);
}

// Box-frame direction u_B in the world through one hand: R_WH Exp(d)^T R_BG^T u_B.
// (Rotating vectors instead of composing matrices keeps the Jet work small.)
template <typename T>
Vec3<T> BoxDirectionWorld(const HandData& h, const T* grasp, const Vec3<T>& u_B) {
  const Vec3<T> y = MulT(h.R_BG, u_B);
  const T minus_d[3] = {-grasp[3], -grasp[4], -grasp[5]};
  Vec3<T> z;
  ceres::AngleAxisRotatePoint(minus_d, y.data(), z.data());
  return Mul(h.R_WH, z);
}

// World position of box point x_B through one hand: p_WH + R_WB (x_B - c).
template <typename T>
Vec3<T> BoxPointWorld(const HandData& h, const T* grasp, const Vec3<T>& x_B) {
  const Vec3<T> c(grasp[0], grasp[1], grasp[2]);
  return h.p_WH.cast<T>() + BoxDirectionWorld(h, grasp, Vec3<T>(x_B - c));
}

// World first mass moment M p_g,W through one hand: M p_WH + R_WB (h - M c).
template <typename T>
Vec3<T> MassMomentWorld(const HandData& hd, const T* grasp, const T& mass, const T* h) {
  const Vec3<T> c(grasp[0], grasp[1], grasp[2]);
  const Vec3<T> hb(h[0], h[1], h[2]);
  return hd.p_WH.cast<T>() * mass + BoxDirectionWorld(hd, grasp, Vec3<T>(hb - c * mass));
}

}  // namespace internal

// (c) Resting: the bottom face lies on the floor, so the world z of the four bottom vertices,
// seen through hand i, is 0. 4 residuals; parameters grasp_i[6].
struct RestingFloorResidual {
  RestingFloorResidual(const HandData& hand, const std::array<Eigen::Vector3d, 4>& vertices,
                       double position_std)
      : hand_(hand), vertices_(vertices), inv_std_(1.0 / position_std) {}
  template <typename T>
  bool operator()(const T* grasp, T* residual) const {
    // z_k = p_z + e_z^T R_WB (v_k - c), and R_WB^T e_z = R_BG Exp(d) (R_WH^T e_z): one rotation.
    const internal::Vec3<T> r3(T(hand_.R_WH(2, 0)), T(hand_.R_WH(2, 1)), T(hand_.R_WH(2, 2)));
    internal::Vec3<T> a;
    ceres::AngleAxisRotatePoint(grasp + 3, r3.data(), a.data());
    const internal::Vec3<T> b = internal::Mul(hand_.R_BG, a);  // R_WB^T e_z, box frame
    const internal::Vec3<T> c(grasp[0], grasp[1], grasp[2]);
    for (int k = 0; k < 4; ++k) {
      residual[k] = (T(hand_.p_WH.z()) + b.dot(vertices_[k].cast<T>() - c)) * inv_std_;
    }
    return true;
  }
  HandData hand_;
  std::array<Eigen::Vector3d, 4> vertices_;
  double inv_std_;
};

// (b) Pivot point: while the box pivots on nu, the vertex seen through hand i is the episode's
// fixed floor point (nu_x, nu_y, 0). 3 residuals; parameters grasp_i[6], nu[2].
struct PivotPointResidual {
  PivotPointResidual(const HandData& hand, const Eigen::Vector3d& vertex_box, double position_std)
      : hand_(hand), vertex_(vertex_box), inv_std_(1.0 / position_std) {}
  template <typename T>
  bool operator()(const T* grasp, const T* nu, T* residual) const {
    const internal::Vec3<T> x = internal::BoxPointWorld(hand_, grasp, internal::Vec3<T>(vertex_.cast<T>()));
    residual[0] = (x.x() - nu[0]) * inv_std_;
    residual[1] = (x.y() - nu[1]) * inv_std_;
    residual[2] = x.z() * inv_std_;
    return true;
  }
  HandData hand_;
  Eigen::Vector3d vertex_;
  double inv_std_;
};

// (a) Moment balance about nu, paper eqs. (3)-(4): with the floor touching the box only at nu,
// the floor reaction f_0 has no moment about nu, so
//   sum_i [(p_i - nu) x f_i + tau_i] + (p_g - nu) x (M g) = 0.
// The vertical component carries no gravity term (and a real contact patch can resist a little
// twist), so only the two horizontal components are residuals. M p_g (world) is the first mass
// moment seen through the right hand (GraspConsistencyResidual ties the left hand to the same
// box; using one hand keeps the Jet small: this residual is most of the solve time). 2 residuals;
// parameters mass[1], moment[3], grasp_r[6], nu[2].
struct PivotMomentResidual {
  PivotMomentResidual(const HandData& right, const HandData& left, double gravity,
                      bool use_torques, double moment_std)
      : right_(right), gravity_(gravity), inv_std_(1.0 / moment_std) {
    // The hand-force part does not depend on the unknowns except through nu:
    //   sum_i (p_i - nu) x f_i = sum_i p_i x f_i - nu x F.
    hand_moment_ = right.p_WH.cross(right.force) + left.p_WH.cross(left.force);
    if (use_torques) hand_moment_ += right.torque + left.torque;
    total_force_ = right.force + left.force;
  }
  template <typename T>
  bool operator()(const T* mass, const T* moment, const T* grasp_r, const T* nu,
                  T* residual) const {
    const internal::Vec3<T> Mp = internal::MassMomentWorld(right_, grasp_r, mass[0], moment);
    const internal::Vec3<T> n(nu[0], nu[1], T(0.0));
    // (M p_g - M nu) x (0, 0, -g) = -g ((M p_g - M nu)_y, -(M p_g - M nu)_x, 0)
    const internal::Vec3<T> d = Mp - n * mass[0];
    const internal::Vec3<T> hm = hand_moment_.cast<T>() - n.cross(total_force_.cast<T>());
    residual[0] = (hm.x() - gravity_ * d.y()) * inv_std_;
    residual[1] = (hm.y() + gravity_ * d.x()) * inv_std_;
    return true;
  }
  HandData right_;
  double gravity_;
  double inv_std_;
  Eigen::Vector3d hand_moment_, total_force_;
};

// Free (lifted) box, eqs. (3)-(4) with f_0 = 0: sum f_i + M g = 0 and the moment about the world
// origin sum_i [p_i x f_i + tau_i] + (M p_g) x g = 0 (linear in M and h), M p_g through the
// right hand. 6 residuals; parameters mass[1], moment[3], grasp_r[6].
struct FreeBalanceResidual {
  FreeBalanceResidual(const HandData& right, const HandData& left, double gravity,
                      bool use_torques, double force_std, double moment_std)
      : right_(right), gravity_(gravity), inv_force_std_(1.0 / force_std),
        inv_moment_std_(1.0 / moment_std) {
    hand_moment_ = right.p_WH.cross(right.force) + left.p_WH.cross(left.force);
    if (use_torques) hand_moment_ += right.torque + left.torque;
    total_force_ = right.force + left.force;
  }
  template <typename T>
  bool operator()(const T* mass, const T* moment, const T* grasp_r, T* residual) const {
    const internal::Vec3<T> Mp = internal::MassMomentWorld(right_, grasp_r, mass[0], moment);
    const internal::Vec3<T> F = total_force_.cast<T>();
    residual[0] = F.x() * inv_force_std_;
    residual[1] = F.y() * inv_force_std_;
    residual[2] = (F.z() - mass[0] * gravity_) * inv_force_std_;
    residual[3] = (hand_moment_.x() - gravity_ * Mp.y()) * inv_moment_std_;
    residual[4] = (hand_moment_.y() + gravity_ * Mp.x()) * inv_moment_std_;
    residual[5] = T(hand_moment_.z()) * inv_moment_std_;
    return true;
  }
  HandData right_;
  double gravity_;
  double inv_force_std_, inv_moment_std_;
  Eigen::Vector3d hand_moment_, total_force_;
};

// Unilateral floor: the floor can push the box up but never pull it down, so (quasi-statically)
// the hands' total upward force on the box is at most its weight, whatever touches the floor:
// sum_i f_i,z <= M g. A one-sided residual, zero while the bound holds. It is what pins M when
// the hands carry the whole box and the vertex is unloaded (then the moment balance about nu
// only sees M p_g - M nu, and a sliding nu trades M against it). 1 residual; parameter mass[1].
struct UnilateralFloorResidual {
  UnilateralFloorResidual(const HandData& right, const HandData& left, double gravity, double force_std)
      : lift_(right.force.z() + left.force.z()), gravity_(gravity), inv_std_(1.0 / force_std) {}
  template <typename T>
  bool operator()(const T* mass, T* residual) const {
    const T excess = T(lift_) - mass[0] * gravity_;
    residual[0] = excess > T(0.0) ? excess * inv_std_ : T(0.0);
    return true;
  }
  double lift_, gravity_, inv_std_;
};

// Rigid grasp: both hands see the same box. Residuals: difference of the box origins implied by
// the two hands (3, / position_std) and of the implied box x and y axes (3 + 3, / rotation_std;
// for small differences |du| is the angle). 9 residuals; parameters grasp_r[6], grasp_l[6].
struct GraspConsistencyResidual {
  GraspConsistencyResidual(const HandData& right, const HandData& left, double position_std,
                           double rotation_std)
      : right_(right), left_(left), inv_pos_std_(1.0 / position_std),
        inv_rot_std_(1.0 / rotation_std) {}
  template <typename T>
  bool operator()(const T* grasp_r, const T* grasp_l, T* residual) const {
    const internal::Vec3<T> zero = internal::Vec3<T>::Zero();
    const internal::Vec3<T> o_r = internal::BoxPointWorld(right_, grasp_r, zero);
    const internal::Vec3<T> o_l = internal::BoxPointWorld(left_, grasp_l, zero);
    const internal::Vec3<T> ex(T(1.0), T(0.0), T(0.0)), ey(T(0.0), T(1.0), T(0.0));
    const internal::Vec3<T> dx = internal::BoxDirectionWorld(right_, grasp_r, ex) -
                                 internal::BoxDirectionWorld(left_, grasp_l, ex);
    const internal::Vec3<T> dy = internal::BoxDirectionWorld(right_, grasp_r, ey) -
                                 internal::BoxDirectionWorld(left_, grasp_l, ey);
    for (int k = 0; k < 3; ++k) {
      residual[k] = (o_r[k] - o_l[k]) * inv_pos_std_;
      residual[3 + k] = dx[k] * inv_rot_std_;
      residual[6 + k] = dy[k] * inv_rot_std_;
    }
    return true;
  }
  HandData right_, left_;
  double inv_pos_std_, inv_rot_std_;
};

}  // namespace pivot::estimation
