#include "pivot/estimation/estimator.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <ceres/normal_prior.h>

#include "pivot/estimation/residuals.h"

namespace pivot::estimation {

namespace {

constexpr int kGlobalSize = 16;  // mass 1 + com 3 + 2 x grasp 6

bool Fail(std::string* why, const std::string& msg) {
  if (why != nullptr) *why = msg;
  return false;
}

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// 0.5 |S (x - x0)|^2 over a list of parameter blocks: the Gaussian left behind by the samples
// that have left the window.
class LinearPriorCost : public ceres::CostFunction {
 public:
  LinearPriorCost(Eigen::MatrixXd S, Eigen::VectorXd x0, const std::vector<int>& sizes)
      : S_(std::move(S)), x0_(std::move(x0)) {
    set_num_residuals(static_cast<int>(S_.rows()));
    for (int s : sizes) mutable_parameter_block_sizes()->push_back(s);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::vector<int32_t>& sizes = parameter_block_sizes();
    Eigen::VectorXd x(x0_.size());
    int off = 0;
    for (size_t k = 0; k < sizes.size(); ++k) {
      for (int j = 0; j < sizes[k]; ++j) x[off + j] = parameters[k][j];
      off += sizes[k];
    }
    Eigen::Map<Eigen::VectorXd>(residuals, S_.rows()) = S_ * (x - x0_);
    if (jacobians != nullptr) {
      off = 0;
      for (size_t k = 0; k < sizes.size(); ++k) {
        if (jacobians[k] != nullptr) {
          Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              jacobians[k], S_.rows(), sizes[k]) = S_.middleCols(off, sizes[k]);
        }
        off += sizes[k];
      }
    }
    return true;
  }

 private:
  Eigen::MatrixXd S_;
  Eigen::VectorXd x0_;
};

HandData MakeHandData(const EstimationModel& model, Hand h, const HandMeasurement& m) {
  HandData d;
  d.R_WH = m.orientation.normalized().toRotationMatrix();
  d.p_WH = m.position;
  d.R_BG = model.nominal_grasp_rotation[h];
  d.force = m.force;
  d.torque = m.torque;
  return d;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

const char* EstimateStatusName(EstimateStatus s) {
  switch (s) {
    case EstimateStatus::kOk: return "ok";
    case EstimateStatus::kEmptyWindow: return "empty_window";
    case EstimateStatus::kSolverFailed: return "solver_failed";
  }
  return "invalid";
}

bool Excitation::AllGrasp() const {
  for (const auto& g : grasp) {
    for (bool b : g) {
      if (!b) return false;
    }
  }
  return true;
}

std::string EstimateSummary::BriefReport() const {
  std::ostringstream os;
  os << EstimateStatusName(status) << ": M=" << estimate.mass;
  if (covariance_available) os << "+-" << std.mass;
  os << " kg com=(" << estimate.com.x() << ", " << estimate.com.y() << ", " << estimate.com.z()
     << ") excited[M=" << excited.mass << " com=" << excited.com[0] << excited.com[1]
     << excited.com[2] << " grasp=" << excited.AllGrasp() << "] iter=" << iterations
     << " cost=" << final_cost << " rms=" << residual_rms << " window=" << window_samples
     << " marg=" << marginalized_samples << " t=" << update_time_s * 1e3 << " ms";
  if (!message.empty() && status != EstimateStatus::kOk) os << " (" << message << ")";
  return os.str();
}

bool EstimatorOptions::IsValid(std::string* why) const {
  struct Named {
    const char* name;
    double value;
  };
  const Named positive[] = {{"window_duration_s", window_duration_s},
                            {"moment_std_nm", moment_std_nm},
                            {"force_std_n", force_std_n},
                            {"position_std_m", position_std_m},
                            {"rotation_std_rad", rotation_std_rad},
                            {"loss_scale", loss_scale},
                            {"mass_prior_std_kg", mass_prior_std_kg},
                            {"com_prior_std_m", com_prior_std_m},
                            {"grasp_position_prior_std_m", grasp_position_prior_std_m},
                            {"grasp_rotation_prior_std_rad", grasp_rotation_prior_std_rad},
                            {"function_tolerance", function_tolerance},
                            {"gradient_tolerance", gradient_tolerance},
                            {"parameter_tolerance", parameter_tolerance},
                            {"mass_excited_std_kg", mass_excited_std_kg},
                            {"com_excited_std_m", com_excited_std_m},
                            {"grasp_position_excited_std_m", grasp_position_excited_std_m},
                            {"grasp_rotation_excited_std_rad", grasp_rotation_excited_std_rad},
                            {"max_force_n", max_force_n},
                            {"max_torque_nm", max_torque_nm},
                            {"max_position_m", max_position_m},
                            {"vertex_inference_margin_m", vertex_inference_margin_m}};
  for (const Named& n : positive) {
    if (!PositiveFinite(n.value)) {
      std::ostringstream os;
      os << "EstimatorOptions." << n.name << " must be finite and > 0, got " << n.value;
      return Fail(why, os.str());
    }
  }
  if (decimation < 1) return Fail(why, "EstimatorOptions.decimation must be >= 1");
  if (consistency_decimation < 1) {
    return Fail(why, "EstimatorOptions.consistency_decimation must be >= 1");
  }
  if (covariance_every_n_updates < 1) {
    return Fail(why, "EstimatorOptions.covariance_every_n_updates must be >= 1");
  }
  if (max_num_iterations < 1) return Fail(why, "EstimatorOptions.max_num_iterations must be >= 1");
  if (num_threads < 1) return Fail(why, "EstimatorOptions.num_threads must be >= 1");
  const Named pairs[][2] = {
      {{"mass_excited_std_kg", mass_excited_std_kg}, {"mass_prior_std_kg", mass_prior_std_kg}},
      {{"com_excited_std_m", com_excited_std_m}, {"com_prior_std_m", com_prior_std_m}},
      {{"grasp_position_excited_std_m", grasp_position_excited_std_m},
       {"grasp_position_prior_std_m", grasp_position_prior_std_m}},
      {{"grasp_rotation_excited_std_rad", grasp_rotation_excited_std_rad},
       {"grasp_rotation_prior_std_rad", grasp_rotation_prior_std_rad}}};
  for (const auto& p : pairs) {
    if (!(p[0].value < p[1].value)) {
      return Fail(why, std::string("EstimatorOptions.") + p[0].name + " must be below " +
                           p[1].name + " (else the prior alone would count as excitation)");
    }
  }
  if (linear_solver_type != ceres::DENSE_QR && linear_solver_type != ceres::DENSE_NORMAL_CHOLESKY &&
      linear_solver_type != ceres::SPARSE_NORMAL_CHOLESKY &&
      linear_solver_type != ceres::DENSE_SCHUR && linear_solver_type != ceres::SPARSE_SCHUR) {
    return Fail(why, "EstimatorOptions.linear_solver_type must be a direct solver");
  }
  return true;
}

// ---------------------------------------------------------------------------------------------

struct Estimator::Episode {
  int id = 0;
  Vertex vertex = Vertex::kNearRight;
  double nu[2] = {0.0, 0.0};
  int live = 0;  // window samples with residuals on nu
};

struct Estimator::WindowSample {
  double t = 0.0;
  Phase phase = Phase::kUnknown;
  int episode = -1;
  std::vector<Block> blocks;
};

Estimator::Estimator(const EstimationModel& model, const EstimatorOptions& options)
    : model_(model), options_(options) {
  std::string why;
  if (!model_.IsValid(&why)) throw std::invalid_argument(why);
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  const Vertex all[4] = {Vertex::kNearRight, Vertex::kNearLeft, Vertex::kFarRight,
                         Vertex::kFarLeft};
  for (int k = 0; k < 4; ++k) bottom_vertices_[k] = model_.BottomVertex(all[k]);
  switch (options_.loss) {
    case LossType::kNone: break;
    case LossType::kHuber: loss_ = std::make_unique<ceres::HuberLoss>(options_.loss_scale); break;
    case LossType::kCauchy:
      loss_ = std::make_unique<ceres::CauchyLoss>(options_.loss_scale);
      break;
  }
  Reset();
}

Estimator::~Estimator() {
  // The Problem references the episodes' parameter memory: drop it first.
  problem_.reset();
}

void Estimator::Reset() {
  window_.clear();
  problem_.reset();
  episodes_.clear();
  open_episode_ = -1;
  have_last_t_ = false;
  accepted_ = 0;
  kept_ = 0;
  group_.Clear();
  rejected_ = 0;
  data_blocks_ = 0;
  marginalized_ = 0;
  marg_block_ = nullptr;
  marg_dirty_ = false;
  updates_ = 0;
  have_cov_ = false;
  last_std_ = ParameterStd();
  last_excited_ = Excitation();
  current_ = model_.Nominal();
  LoadParameters(current_);
  BuildProblem();
}

void Estimator::LoadParameters(const ObjectParameters& p) {
  mass_[0] = p.mass;
  for (int i = 0; i < 3; ++i) com_[i] = p.mass * p.com[i];  // first moment h = M p_g
  for (int h = 0; h < 2; ++h) {
    for (int i = 0; i < 3; ++i) {
      grasp_[h][i] = p.grasp[h].contact_point[i];
      grasp_[h][3 + i] = p.grasp[h].rotation[i];
    }
  }
}

void Estimator::StoreCurrent() {
  current_.mass = mass_[0];
  const double m = std::abs(mass_[0]) > 1e-9 ? mass_[0] : 1e-9;
  current_.com = Eigen::Vector3d(com_[0], com_[1], com_[2]) / m;
  for (int h = 0; h < 2; ++h) {
    current_.grasp[h].contact_point = Eigen::Vector3d(grasp_[h][0], grasp_[h][1], grasp_[h][2]);
    current_.grasp[h].rotation = Eigen::Vector3d(grasp_[h][3], grasp_[h][4], grasp_[h][5]);
  }
}

void Estimator::BuildProblem() {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = true;
  problem_ = std::make_unique<ceres::Problem>(po);
  problem_->AddParameterBlock(mass_, 1);
  problem_->AddParameterBlock(com_, 3);
  problem_->AddParameterBlock(grasp_[0], 6);
  problem_->AddParameterBlock(grasp_[1], 6);

  // (d) weak priors centred on the nominal values: they hold the directions no data excite.
  const ObjectParameters nominal = model_.Nominal();
  {
    ceres::Matrix A(1, 1);
    A(0, 0) = 1.0 / options_.mass_prior_std_kg;
    ceres::Vector b(1);
    b[0] = nominal.mass;
    problem_->AddResidualBlock(new ceres::NormalPrior(A, b), nullptr, mass_);
  }
  {
    // On the first moment h = M p_g: mean M0 p0, std M0 * com_prior_std_m.
    ceres::Matrix A =
        ceres::Matrix::Identity(3, 3) / (nominal.mass * options_.com_prior_std_m);
    ceres::Vector b = nominal.mass * nominal.com;
    problem_->AddResidualBlock(new ceres::NormalPrior(A, b), nullptr, com_);
  }
  for (int h = 0; h < 2; ++h) {
    ceres::Matrix A = ceres::Matrix::Zero(6, 6);
    ceres::Vector b = ceres::Vector::Zero(6);
    for (int i = 0; i < 3; ++i) {
      A(i, i) = 1.0 / options_.grasp_position_prior_std_m;
      A(3 + i, 3 + i) = 1.0 / options_.grasp_rotation_prior_std_rad;
      b[i] = nominal.grasp[h].contact_point[i];
    }
    problem_->AddResidualBlock(new ceres::NormalPrior(A, b), nullptr, grasp_[h]);
  }

  marg_blocks_ = {mass_, com_, grasp_[0], grasp_[1]};
  marg_sizes_ = {1, 3, 6, 6};
  marg_offsets_ = {0, 1, 4, 10};
  marg_H_ = Eigen::MatrixXd::Zero(kGlobalSize, kGlobalSize);
  marg_b_ = Eigen::VectorXd::Zero(kGlobalSize);
}

bool Estimator::LowestVertex(const Sample& s, Vertex* vertex) const {
  auto iso = [](const HandMeasurement& m) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = m.orientation.normalized().toRotationMatrix();
    T.translation() = m.position;
    return T;
  };
  const Eigen::Isometry3d T_WB =
      BoxPoseFromHands(model_, iso(s.hand[kRight]), iso(s.hand[kLeft]), current_.grasp);
  const Vertex all[4] = {Vertex::kNearRight, Vertex::kNearLeft, Vertex::kFarRight,
                         Vertex::kFarLeft};
  double z[4];
  int best = 0;
  for (int k = 0; k < 4; ++k) {
    z[k] = (T_WB * bottom_vertices_[k]).z();
    if (z[k] < z[best]) best = k;
  }
  double second = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    if (k != best) second = std::min(second, z[k]);
  }
  *vertex = all[best];
  return second - z[best] > options_.vertex_inference_margin_m;
}

Eigen::Isometry3d Estimator::BoxPoseThroughHands(const HandData& right, const HandData& left) const {
  Eigen::Isometry3d TR = Eigen::Isometry3d::Identity(), TL = Eigen::Isometry3d::Identity();
  TR.linear() = right.R_WH;
  TR.translation() = right.p_WH;
  TL.linear() = left.R_WH;
  TL.translation() = left.p_WH;
  return BoxPoseFromHands(model_, TR, TL, current_.grasp);
}

void Estimator::AddBlock(WindowSample* ws, ceres::CostFunction* cost, std::vector<double*> params) {
  Block b;
  b.cost = cost;
  b.params = std::move(params);
  b.id = problem_->AddResidualBlock(cost, loss_.get(), b.params);
  ws->blocks.push_back(std::move(b));
  ++data_blocks_;
}

bool Estimator::AddSample(const Sample& s, std::string* why) {
  auto reject = [&](const std::string& msg) {
    ++rejected_;
    return Fail(why, msg);
  };
  if (!std::isfinite(s.t)) return reject("sample time is not finite");
  if (have_last_t_ && !(s.t > last_t_)) {
    std::ostringstream os;
    os << "sample time " << s.t << " is not after the previous sample's " << last_t_;
    return reject(os.str());
  }
  for (int h = 0; h < 2; ++h) {
    const HandMeasurement& m = s.hand[h];
    const std::string hand = HandName(static_cast<Hand>(h));
    if (!m.position.allFinite() || !m.orientation.coeffs().allFinite() || !m.force.allFinite() ||
        !m.torque.allFinite()) {
      return reject(hand + " hand: non-finite pose or wrench");
    }
    if (std::abs(m.orientation.norm() - 1.0) > 1e-3) {
      return reject(hand + " hand: orientation quaternion is not unit (norm " +
                    std::to_string(m.orientation.norm()) + ")");
    }
    if (m.position.norm() > options_.max_position_m) {
      return reject(hand + " hand: position beyond max_position_m");
    }
    if (m.force.norm() > options_.max_force_n) {
      return reject(hand + " hand: force spike |f| = " + std::to_string(m.force.norm()) +
                    " N > max_force_n");
    }
    if (m.torque.norm() > options_.max_torque_nm) {
      return reject(hand + " hand: torque spike |tau| = " + std::to_string(m.torque.norm()) +
                    " N m > max_torque_nm");
    }
  }
  switch (s.phase) {
    case Phase::kResting:
    case Phase::kInclined:
    case Phase::kRotating:
    case Phase::kFree:
    case Phase::kUnknown: break;
    default: return reject("unknown phase value");
  }
  have_last_t_ = true;
  last_t_ = s.t;
  ++accepted_;
  // A group holds consecutive samples of one contact state: a phase or vertex change closes
  // the one open so far (a shorter group) before this sample starts the next.
  if (group_.count > 0 && (s.phase != group_.first.phase || s.vertex != group_.first.vertex)) {
    AddToWindow(group_.Mean());
    group_.Clear();
  }
  group_.Add(s);
  if (group_.count >= options_.decimation) {
    AddToWindow(group_.Mean());
    group_.Clear();
  }
  return true;
}

void Estimator::SampleGroup::Add(const Sample& s) {
  if (count == 0) first = s;
  ++count;
  t_sum += s.t;
  for (int h = 0; h < 2; ++h) {
    const HandMeasurement& m = s.hand[h];
    position_sum[h] += m.position;
    force_sum[h] += m.force;
    torque_sum[h] += m.torque;
    // q and -q are the same rotation: sum them on the first sample's side.
    const Eigen::Vector4d q = m.orientation.coeffs();
    const Eigen::Vector4d q0 = first.hand[h].orientation.coeffs();
    quaternion_sum[h] += q.dot(q0) < 0.0 ? Eigen::Vector4d(-q) : q;
  }
}

Sample Estimator::SampleGroup::Mean() const {
  Sample m = first;
  const double n = static_cast<double>(count);
  m.t = t_sum / n;
  for (int h = 0; h < 2; ++h) {
    m.hand[h].position = position_sum[h] / n;
    m.hand[h].force = force_sum[h] / n;
    m.hand[h].torque = torque_sum[h] / n;
    // The normalised sum: the chordal mean, which for rotations a few mrad apart (20 ms of a
    // pivot) is the mean rotation to well below the sensors' noise.
    m.hand[h].orientation.coeffs() = quaternion_sum[h].normalized();
  }
  return m;
}

void Estimator::SampleGroup::Clear() { *this = SampleGroup(); }

void Estimator::AddToWindow(const Sample& s) {
  ++kept_;

  const HandData right = MakeHandData(model_, kRight, s.hand[kRight]);
  const HandData left = MakeHandData(model_, kLeft, s.hand[kLeft]);
  auto ws = std::make_unique<WindowSample>();
  ws->t = s.t;
  ws->phase = s.phase;
  const double ps = options_.position_std_m;
  bool pivoting = s.phase == Phase::kInclined || s.phase == Phase::kRotating;
  bool lifted = false;
  Vertex v = Vertex::kNearRight;
  if (pivoting) {
    if (s.vertex.has_value()) {
      v = *s.vertex;
    } else if (!LowestVertex(s, &v)) {
      // Nearly flat (start of an incline): which vertex carries the box is not clear yet, so
      // use the sample for the grasp consistency only.
      pivoting = false;
    }
  }
  if (pivoting && options_.lifted_vertex_height_m > 0.0) {
    const Eigen::Isometry3d T_WB = BoxPoseThroughHands(right, left);
    double z_min = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& b : bottom_vertices_) z_min = std::min(z_min, (T_WB * b).z());
    if (z_min > options_.lifted_vertex_height_m) {
      pivoting = false;
      lifted = true;
    }
  }
  if (pivoting) {
    if (open_episode_ < 0 || open_vertex_ != v || episodes_.count(open_episode_) == 0) {
      auto e = std::make_unique<Episode>();
      e->id = next_episode_id_++;
      e->vertex = v;
      // Start nu where the current estimate puts the vertex.
      const Eigen::Vector3d nu_w = BoxPoseThroughHands(right, left) * model_.BottomVertex(v);
      e->nu[0] = nu_w.x();
      e->nu[1] = nu_w.y();
      problem_->AddParameterBlock(e->nu, 2);
      open_episode_ = e->id;
      open_vertex_ = v;
      episodes_[e->id] = std::move(e);
    }
    Episode* e = episodes_[open_episode_].get();
    ws->episode = e->id;
    ++e->live;
    const Eigen::Vector3d v_B = model_.BottomVertex(v);
    AddBlock(ws.get(),
             new ceres::AutoDiffCostFunction<PivotPointResidual, 3, 6, 2>(
                 new PivotPointResidual(right, v_B, ps)),
             {grasp_[kRight], e->nu});
    AddBlock(ws.get(),
             new ceres::AutoDiffCostFunction<PivotPointResidual, 3, 6, 2>(
                 new PivotPointResidual(left, v_B, ps)),
             {grasp_[kLeft], e->nu});
    AddBlock(ws.get(),
             new ceres::AutoDiffCostFunction<PivotMomentResidual, 2, 1, 3, 6, 2>(
                 new PivotMomentResidual(right, left, model_.gravity, options_.use_hand_torques,
                                         options_.moment_std_nm)),
             {mass_, com_, grasp_[kRight], e->nu});
  } else {
    open_episode_ = -1;
    if (s.phase == Phase::kResting) {
      AddBlock(ws.get(),
               new ceres::AutoDiffCostFunction<RestingFloorResidual, 4, 6>(
                   new RestingFloorResidual(right, bottom_vertices_, ps)),
               {grasp_[kRight]});
      AddBlock(ws.get(),
               new ceres::AutoDiffCostFunction<RestingFloorResidual, 4, 6>(
                   new RestingFloorResidual(left, bottom_vertices_, ps)),
               {grasp_[kLeft]});
    } else if (s.phase == Phase::kFree || lifted) {
      AddBlock(ws.get(),
               new ceres::AutoDiffCostFunction<FreeBalanceResidual, 6, 1, 3, 6>(
                   new FreeBalanceResidual(right, left, model_.gravity, options_.use_hand_torques,
                                           options_.force_std_n, options_.moment_std_nm)),
               {mass_, com_, grasp_[kRight]});
    }
  }
  if (options_.unilateral_floor && s.phase != Phase::kFree && !lifted) {
    AddBlock(ws.get(),
             new ceres::AutoDiffCostFunction<UnilateralFloorResidual, 1, 1>(
                 new UnilateralFloorResidual(right, left, model_.gravity, options_.force_std_n)),
             {mass_});
  }
  // The hands' relative pose carries the same information in every sample: a subset suffices.
  if ((kept_ - 1) % options_.consistency_decimation == 0) {
    AddBlock(ws.get(),
             new ceres::AutoDiffCostFunction<GraspConsistencyResidual, 9, 6, 6>(
                 new GraspConsistencyResidual(right, left, ps, options_.rotation_std_rad)),
             {grasp_[kRight], grasp_[kLeft]});
  }
  window_.push_back(std::move(ws));

  while (!window_.empty() && window_.front()->t < s.t - options_.window_duration_s) DropOldest();
}

// ---- window sliding and marginalisation -----------------------------------------------------

int Estimator::MarginalIndex(double* block, int size) {
  for (size_t k = 0; k < marg_blocks_.size(); ++k) {
    if (marg_blocks_[k] == block) return marg_offsets_[k];
  }
  const int off = static_cast<int>(marg_H_.rows());
  marg_blocks_.push_back(block);
  marg_sizes_.push_back(size);
  marg_offsets_.push_back(off);
  marg_H_.conservativeResize(off + size, off + size);
  marg_H_.rightCols(size).setZero();
  marg_H_.bottomRows(size).setZero();
  marg_b_.conservativeResize(off + size);
  marg_b_.tail(size).setZero();
  return off;
}

void Estimator::Marginalize(const WindowSample& ws) {
  for (const Block& b : ws.blocks) {
    const int nr = b.cost->num_residuals();
    const std::vector<int32_t>& sizes = b.cost->parameter_block_sizes();
    Eigen::VectorXd r(nr);
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
        sizes.size());
    std::vector<double*> jac_ptrs(sizes.size());
    for (size_t k = 0; k < sizes.size(); ++k) {
      J[k].resize(nr, sizes[k]);
      jac_ptrs[k] = J[k].data();
    }
    if (!b.cost->Evaluate(b.params.data(), r.data(), jac_ptrs.data()) || !r.allFinite()) continue;
    // Robust loss as iteratively reweighted least squares: weight rho'(|r|^2).
    double w = 1.0;
    if (loss_ != nullptr) {
      double rho[3];
      loss_->Evaluate(r.squaredNorm(), rho);
      w = rho[1];
    }
    std::vector<int> idx(sizes.size());
    for (size_t k = 0; k < sizes.size(); ++k) idx[k] = MarginalIndex(b.params[k], sizes[k]);
    // Linearised residual r(x) ~ r0 + J (x - xbar): 0.5 w |.|^2 = 0.5 x^T (w J^T J) x +
    // (w J^T (r0 - J xbar))^T x + const.
    Eigen::VectorXd r_lin = r;
    for (size_t k = 0; k < sizes.size(); ++k) {
      r_lin -= J[k] * Eigen::Map<const Eigen::VectorXd>(b.params[k], sizes[k]);
    }
    for (size_t a = 0; a < sizes.size(); ++a) {
      marg_b_.segment(idx[a], sizes[a]) += w * J[a].transpose() * r_lin;
      for (size_t c = 0; c < sizes.size(); ++c) {
        marg_H_.block(idx[a], idx[c], sizes[a], sizes[c]) += w * J[a].transpose() * J[c];
      }
    }
  }
  marg_dirty_ = true;
  ++marginalized_;
}

void Estimator::MarginalizeOutEpisode(Episode* e) {
  int k = -1;
  for (size_t i = 0; i < marg_blocks_.size(); ++i) {
    if (marg_blocks_[i] == e->nu) k = static_cast<int>(i);
  }
  if (k < 0) return;
  if (marg_block_ != nullptr) {
    problem_->RemoveResidualBlock(marg_block_);
    marg_block_ = nullptr;
  }
  const int n = static_cast<int>(marg_H_.rows());
  const int off = marg_offsets_[k], sz = marg_sizes_[k];
  std::vector<int> keep;
  for (int i = 0; i < n; ++i) {
    if (i < off || i >= off + sz) keep.push_back(i);
  }
  const int nk = static_cast<int>(keep.size());
  Eigen::MatrixXd Hkk(nk, nk), Hkm(nk, sz);
  Eigen::VectorXd bk(nk);
  for (int i = 0; i < nk; ++i) {
    bk[i] = marg_b_[keep[i]];
    for (int j = 0; j < nk; ++j) Hkk(i, j) = marg_H_(keep[i], keep[j]);
    for (int j = 0; j < sz; ++j) Hkm(i, j) = marg_H_(keep[i], off + j);
  }
  const Eigen::MatrixXd Hmm = marg_H_.block(off, off, sz, sz);
  const Eigen::VectorXd bm = marg_b_.segment(off, sz);
  // Pseudo-inverse of the small block (it can be singular if the episode saw little data).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (Hmm + Hmm.transpose()));
  Eigen::VectorXd inv = es.eigenvalues();
  const double tol = 1e-12 * std::max(1.0, inv.cwiseAbs().maxCoeff());
  for (int i = 0; i < sz; ++i) inv[i] = inv[i] > tol ? 1.0 / inv[i] : 0.0;
  const Eigen::MatrixXd Hmm_inv = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  marg_H_ = Hkk - Hkm * Hmm_inv * Hkm.transpose();
  marg_b_ = bk - Hkm * Hmm_inv * bm;
  marg_blocks_.erase(marg_blocks_.begin() + k);
  marg_sizes_.erase(marg_sizes_.begin() + k);
  marg_offsets_.clear();
  int o = 0;
  for (int s : marg_sizes_) {
    marg_offsets_.push_back(o);
    o += s;
  }
  marg_dirty_ = true;
}

void Estimator::ReleaseEpisodeIfDead(int id) {
  auto it = episodes_.find(id);
  if (it == episodes_.end() || it->second->live > 0) return;
  Episode* e = it->second.get();
  MarginalizeOutEpisode(e);
  problem_->RemoveParameterBlock(e->nu);
  if (open_episode_ == id) open_episode_ = -1;
  episodes_.erase(it);
}

void Estimator::DropOldest() {
  std::unique_ptr<WindowSample> ws = std::move(window_.front());
  window_.pop_front();
  if (options_.marginalize) Marginalize(*ws);
  for (const Block& b : ws->blocks) {
    problem_->RemoveResidualBlock(b.id);
    --data_blocks_;
  }
  if (ws->episode >= 0) {
    --episodes_[ws->episode]->live;
    ReleaseEpisodeIfDead(ws->episode);
  }
}

void Estimator::RefreshMarginalPrior() {
  if (!marg_dirty_) return;
  marg_dirty_ = false;
  if (marg_block_ != nullptr) {
    problem_->RemoveResidualBlock(marg_block_);
    marg_block_ = nullptr;
  }
  const Eigen::MatrixXd H = 0.5 * (marg_H_ + marg_H_.transpose());
  if (H.rows() == 0) return;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
  const Eigen::VectorXd& lambda = es.eigenvalues();
  const double tol = 1e-10 * std::max(1.0, lambda.maxCoeff());
  std::vector<int> kept;
  for (int i = 0; i < lambda.size(); ++i) {
    if (lambda[i] > tol) kept.push_back(i);
  }
  if (kept.empty()) return;
  const int n = static_cast<int>(H.rows());
  const int rank = static_cast<int>(kept.size());
  Eigen::MatrixXd S(rank, n);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  for (int r = 0; r < rank; ++r) {
    const Eigen::VectorXd v = es.eigenvectors().col(kept[r]);
    S.row(r) = std::sqrt(lambda[kept[r]]) * v.transpose();
    x0 -= v * (v.dot(marg_b_) / lambda[kept[r]]);  // x0 = -H^+ b
  }
  marg_block_ = problem_->AddResidualBlock(new LinearPriorCost(S, x0, marg_sizes_), nullptr,
                                           marg_blocks_);
}

// ---- solve -----------------------------------------------------------------------------------

EstimateSummary Estimator::Update() {
  const auto t_start = std::chrono::steady_clock::now();
  EstimateSummary out;
  out.window_samples = static_cast<int>(window_.size());
  out.residual_blocks = data_blocks_;
  out.marginalized_samples = marginalized_;
  if (!window_.empty()) {
    out.window_start_t = window_.front()->t;
    out.window_end_t = window_.back()->t;
  }
  if (window_.empty() && marginalized_ == 0) {
    out.status = EstimateStatus::kEmptyWindow;
    out.message = "no samples yet: the estimate is the nominal prior and nothing is excited";
    out.estimate = current_;
    out.update_time_s = Seconds(t_start, std::chrono::steady_clock::now());
    return out;
  }
  RefreshMarginalPrior();

  ceres::Solver::Options so;
  so.linear_solver_type = options_.linear_solver_type;
  so.max_num_iterations = options_.max_num_iterations;
  so.function_tolerance = options_.function_tolerance;
  so.gradient_tolerance = options_.gradient_tolerance;
  so.parameter_tolerance = options_.parameter_tolerance;
  so.num_threads = options_.num_threads;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary cs;
  ceres::Solve(so, problem_.get(), &cs);
  out.iterations = static_cast<int>(cs.iterations.size()) - 1;
  out.initial_cost = cs.initial_cost;
  out.final_cost = cs.final_cost;
  out.solve_time_s = cs.total_time_in_seconds;
  out.converged = cs.termination_type == ceres::CONVERGENCE;
  const bool usable = cs.IsSolutionUsable() && std::isfinite(mass_[0]) &&
                      Eigen::Map<const Eigen::VectorXd>(&grasp_[0][0], 12).allFinite() &&
                      Eigen::Map<const Eigen::Vector3d>(com_).allFinite();
  if (!usable) {
    LoadParameters(current_);  // keep the last good solution
    out.status = EstimateStatus::kSolverFailed;
    out.message = cs.message;
    out.estimate = current_;
    out.update_time_s = Seconds(t_start, std::chrono::steady_clock::now());
    return out;
  }
  StoreCurrent();
  out.status = EstimateStatus::kOk;
  out.message = cs.BriefReport();
  out.estimate = current_;

  // RMS of the whitened data residuals (no loss) over the window: each block's cost function on
  // doubles (cheaper than Problem::Evaluate, which builds a program per call).
  {
    double s2 = 0.0;
    long count = 0;
    std::vector<double> r;
    for (const auto& ws : window_) {
      for (const Block& b : ws->blocks) {
        r.resize(b.cost->num_residuals());
        if (!b.cost->Evaluate(b.params.data(), r.data(), nullptr)) continue;
        for (double v : r) s2 += v * v;
        count += static_cast<long>(r.size());
      }
    }
    if (count > 0) out.residual_rms = std::sqrt(s2 / static_cast<double>(count));
  }

  const bool cov_due = !have_cov_ || updates_ % options_.covariance_every_n_updates == 0;
  ++updates_;
  if (options_.compute_covariance && cov_due) {
    const auto t_cov = std::chrono::steady_clock::now();
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::SPARSE_QR;
    co.num_threads = options_.num_threads;
    std::vector<std::pair<const double*, const double*>> blocks = {
        {mass_, mass_}, {mass_, com_}, {com_, com_}, {grasp_[0], grasp_[0]},
        {grasp_[1], grasp_[1]}};
    // Sparse QR first: the dense SVD factors the whole tall Jacobian (a few hundred rows per
    // second of window) and took 1.6 ms at the default window, 8 ms at 401 samples, against
    // 1.3 and 6 ms (bench_estimation). The weak priors keep the Jacobian full rank; if QR
    // still fails (rank deficiency), the dense SVD with its null-space handling is the fallback.
    auto cov = std::make_unique<ceres::Covariance>(co);
    bool computed = cov->Compute(blocks, problem_.get());
    if (!computed) {
      co.algorithm_type = ceres::DENSE_SVD;
      co.null_space_rank = -1;
      cov = std::make_unique<ceres::Covariance>(co);
      computed = cov->Compute(blocks, problem_.get());
    }
    if (computed) {
      double cm = 0.0;
      Eigen::Matrix<double, 1, 3> cmh;
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> chh;
      Eigen::Matrix<double, 6, 6, Eigen::RowMajor> cg[2];
      bool ok = cov->GetCovarianceBlock(mass_, mass_, &cm) &&
                cov->GetCovarianceBlock(mass_, com_, cmh.data()) &&
                cov->GetCovarianceBlock(com_, com_, chh.data()) &&
                cov->GetCovarianceBlock(grasp_[0], grasp_[0], cg[0].data()) &&
                cov->GetCovarianceBlock(grasp_[1], grasp_[1], cg[1].data());
      if (ok) {
        out.covariance_available = true;
        out.covariance_fresh = true;
        out.std.mass = std::sqrt(std::max(0.0, cm));
        // p_g = h / M: first-order propagation of the (M, h) covariance.
        Eigen::Matrix4d C;
        C(0, 0) = cm;
        C.block<1, 3>(0, 1) = cmh;
        C.block<3, 1>(1, 0) = cmh.transpose();
        C.block<3, 3>(1, 1) = chh;
        const double M = current_.mass;
        Eigen::Matrix<double, 3, 4> J;
        J.col(0) = -current_.com / M;
        J.rightCols<3>() = Eigen::Matrix3d::Identity() / M;
        const Eigen::Matrix3d Cg = J * C * J.transpose();
        out.std.com = Cg.diagonal().cwiseMax(0.0).cwiseSqrt();
        for (int h = 0; h < 2; ++h) out.std.grasp[h] = cg[h].diagonal().cwiseMax(0.0).cwiseSqrt();
        out.excited.mass = out.std.mass < options_.mass_excited_std_kg;
        for (int i = 0; i < 3; ++i) out.excited.com[i] = out.std.com[i] < options_.com_excited_std_m;
        for (int h = 0; h < 2; ++h) {
          for (int i = 0; i < 3; ++i) {
            out.excited.grasp[h][i] = out.std.grasp[h][i] < options_.grasp_position_excited_std_m;
            out.excited.grasp[h][3 + i] =
                out.std.grasp[h][3 + i] < options_.grasp_rotation_excited_std_rad;
          }
        }
      }
    }
    out.covariance_time_s = Seconds(t_cov, std::chrono::steady_clock::now());
    if (out.covariance_fresh) {
      have_cov_ = true;
      last_std_ = out.std;
      last_excited_ = out.excited;
    }
  } else if (options_.compute_covariance && have_cov_) {
    out.covariance_available = true;
    out.std = last_std_;
    out.excited = last_excited_;
  }
  out.update_time_s = Seconds(t_start, std::chrono::steady_clock::now());
  return out;
}

}  // namespace pivot::estimation
