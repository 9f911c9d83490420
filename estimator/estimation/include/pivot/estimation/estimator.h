#pragma once
// Sliding-window identification of a pivoted box's mass, CoM and grasp offsets (DESIGN §6),
// Ceres-style: EstimatorOptions (documented defaults, IsValid), EstimateSummary.
//
// Usage (one thread; the estimator is not thread-safe and not meant for the 5 ms loop thread):
//   Estimator est(model, options);            // throws std::invalid_argument on bad config
//   for each 5 ms sample:  est.AddSample(s, &why);     // cheap; rejects bad samples
//   at >= 10 Hz:           EstimateSummary sum = est.Update();
//
// Window: each `decimation` consecutive accepted samples of one contact state (phase and
// vertex) are averaged into one window sample (a state change closes a group early), and window
// samples are kept for `window_duration_s` of sample time. Averaging rather than dropping keeps
// every sample's information (the noise of a group of 4 falls by 2) at a quarter of the
// residual blocks: a 2 s window of the 200 Hz stream is 400 samples in about 100 groups. One ceres::Problem lives for the estimator's lifetime:
// residual blocks are added as samples arrive and removed as they leave. With
// `marginalize = true` (default) a sample leaving the window is not forgotten: its residuals
// are linearised at the current estimate and folded into one Gaussian prior on the unknowns
// (the classical sliding-window filter), so information from an earlier pivot (e.g. the other
// vertex, which is what separates M from M*p_g) survives the window. Each Update warm-starts
// from the previous solution.

#include <array>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/ceres.h>

#include "pivot/estimation/model.h"
#include "pivot/estimation/sample.h"

namespace pivot::estimation {

struct HandData;  // residuals.h

enum class LossType { kNone, kHuber, kCauchy };

struct EstimatorOptions {
  // ---- window ----
  // Sample time kept in the window, seconds. Default 2 s.
  double window_duration_s = 2.0;
  // Average each N consecutive accepted samples (of one contact state) into one window sample.
  // Default 4 (5 ms samples -> 20 ms groups, 100 per 2 s). 1: one residual set per sample.
  int decimation = 4;
  // Add the rigid-grasp consistency residual on every N-th kept sample (the hands' relative
  // pose says the same thing in every sample). Default 5.
  int consistency_decimation = 5;
  // Fold samples leaving the window into a linearised prior instead of forgetting them.
  bool marginalize = true;

  // ---- measurement noise (standard deviations; residuals are whitened by them) ----
  double moment_std_nm = 1.0;      // moment balance about nu, N m. Default 1 N m.
  double force_std_n = 2.0;        // free-phase force balance, N. Default 2 N.
  double position_std_m = 0.002;   // vertex on floor / fixed nu / grasp consistency. Default 2 mm.
  double rotation_std_rad = 0.003; // grasp consistency rotation. Default 3 mrad.
  // Bound the hands' total lift by the weight (UnilateralFloorResidual) in every sample with a
  // floor contact possible.
  bool unilateral_floor = true;
  // Include the measured hand torques in the moment balances (rubber pads transmit torque).
  bool use_hand_torques = true;

  // ---- robust loss on every data residual block (not on priors) ----
  LossType loss = LossType::kHuber;
  double loss_scale = 2.0;  // in units of sigma (residuals are whitened). Default 2.

  // ---- weak priors (d), centred on EstimationModel::Nominal() ----
  double mass_prior_std_kg = 2.0;
  double com_prior_std_m = 0.1;
  double grasp_position_prior_std_m = 0.03;
  double grasp_rotation_prior_std_rad = 0.05;

  // ---- solver ----
  int max_num_iterations = 20;
  double function_tolerance = 1e-8;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  ceres::LinearSolverType linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  int num_threads = 1;

  // ---- covariance and excitation ----
  bool compute_covariance = true;
  // Recompute the covariance on every N-th Update only (it costs more than the warm-started
  // solve); in between the summary repeats the last std/excitation with covariance_fresh =
  // false. Default 5 (2 Hz at 10 Hz updates).
  int covariance_every_n_updates = 5;
  // A scalar parameter counts as excited (determined by the data) when its posterior standard
  // deviation is below its threshold. Each threshold must be below the matching prior std, so a
  // prior alone never makes a parameter "excited".
  double mass_excited_std_kg = 0.1;
  double com_excited_std_m = 0.005;
  double grasp_position_excited_std_m = 0.003;
  double grasp_rotation_excited_std_rad = 0.01;

  // ---- input validation ----
  double max_force_n = 500.0;    // |f| per hand above this: spike, sample rejected
  double max_torque_nm = 100.0;  // |tau| per hand
  double max_position_m = 50.0;  // |p| per hand
  // Pivot samples without a vertex label: the lowest bottom vertex (current estimate) is taken
  // as nu once it is this much lower than the next one; before that (nearly flat) the sample
  // is used for grasp consistency only. Default 5 mm (about 1.4 deg of tilt on the paper box).
  double vertex_inference_margin_m = 0.005;
  // A pivot sample whose lowest bottom vertex (current estimate) is higher than this above the
  // floor is taken as a free (lifted) one: force and moment balance with no floor force. 0: off.
  double lifted_vertex_height_m = 0.0;

  bool IsValid(std::string* why) const;
};

// Standard deviations of the unknowns (sqrt of the covariance diagonal), same layout.
struct ParameterStd {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  std::array<Eigen::Matrix<double, 6, 1>, 2> grasp = {Eigen::Matrix<double, 6, 1>::Zero(),
                                                      Eigen::Matrix<double, 6, 1>::Zero()};
};

// Which scalar unknowns the data determine (std below the EstimatorOptions threshold).
struct Excitation {
  bool mass = false;
  std::array<bool, 3> com = {false, false, false};
  // per hand: contact point x, y, z, rotation x, y, z
  std::array<std::array<bool, 6>, 2> grasp = {};
  bool ComHorizontal() const { return com[0] && com[1]; }
  bool AllGrasp() const;
  bool All() const { return mass && com[0] && com[1] && com[2] && AllGrasp(); }
};

enum class EstimateStatus {
  kOk,            // solved; `estimate` is the new solution
  kEmptyWindow,   // no data at all (nothing in the window, nothing marginalised): priors only
  kSolverFailed,  // Ceres reported failure; `estimate` is the previous solution
};
const char* EstimateStatusName(EstimateStatus s);

struct EstimateSummary {
  EstimateStatus status = EstimateStatus::kEmptyWindow;
  std::string message;  // why, for anything but kOk; Ceres' brief report otherwise
  ObjectParameters estimate;
  bool covariance_available = false;
  bool covariance_fresh = false;  // computed in this Update (else repeated from an earlier one)
  ParameterStd std;      // valid when covariance_available
  Excitation excited;    // all false unless covariance_available
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  bool converged = false;        // Ceres termination CONVERGENCE
  double solve_time_s = 0.0;     // Ceres Solve
  double covariance_time_s = 0.0;
  double update_time_s = 0.0;    // whole Update (solve + covariance + bookkeeping)
  int window_samples = 0;        // samples in the window now
  int residual_blocks = 0;       // data residual blocks in the Problem
  double window_start_t = 0.0, window_end_t = 0.0;
  int marginalized_samples = 0;  // total samples folded into the prior so far
  double residual_rms = 0.0;     // RMS of the whitened data residuals in the window (sigma units)
  std::string BriefReport() const;
};

class Estimator {
 public:
  // Throws std::invalid_argument (message names the field) if model or options are invalid.
  Estimator(const EstimationModel& model, const EstimatorOptions& options);
  ~Estimator();
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;

  // Validates a sample and adds it to the open group; a full group (or one closed by a change
  // of phase or vertex) joins the window as its mean, sliding the window. Returns false and
  // says why (non-finite value, non-increasing time, force/torque spike, bad quaternion, unknown
  // phase) if rejected; a rejected sample changes nothing.
  bool AddSample(const Sample& sample, std::string* why = nullptr);

  // Solves the window problem (warm start), then the covariance and excitation.
  EstimateSummary Update();

  // Latest solution (the nominal parameters before the first Update).
  const ObjectParameters& estimate() const { return current_; }
  const EstimationModel& model() const { return model_; }
  const EstimatorOptions& options() const { return options_; }
  int window_samples() const { return static_cast<int>(window_.size()); }
  int rejected_samples() const { return rejected_; }
  // Forget all data (window, marginal prior, episodes) and return to the nominal parameters.
  void Reset();

 private:
  struct Episode;
  struct WindowSample;
  struct Block {
    ceres::ResidualBlockId id = nullptr;
    ceres::CostFunction* cost = nullptr;  // owned by the Problem
    std::vector<double*> params;
  };
  // Running sums of the samples of one group (see the class comment).
  struct SampleGroup {
    int count = 0;
    Sample first;  // phase, vertex, and the side of the quaternion sums
    double t_sum = 0.0;
    std::array<Eigen::Vector3d, 2> position_sum = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    std::array<Eigen::Vector3d, 2> force_sum = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    std::array<Eigen::Vector3d, 2> torque_sum = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    std::array<Eigen::Vector4d, 2> quaternion_sum = {Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
    void Add(const Sample& s);
    Sample Mean() const;
    void Clear();
  };
  void BuildProblem();
  // Adds one (averaged) window sample's residual blocks and slides the window.
  void AddToWindow(const Sample& s);
  void AddBlock(WindowSample* ws, ceres::CostFunction* cost, std::vector<double*> params);
  void DropOldest();
  void Marginalize(const WindowSample& ws);
  int MarginalIndex(double* block, int size);
  void MarginalizeOutEpisode(Episode* e);
  void RefreshMarginalPrior();
  void ReleaseEpisodeIfDead(int id);
  void StoreCurrent();
  void LoadParameters(const ObjectParameters& p);
  // Bottom vertex lowest in the current box-pose estimate; false if it is not lower than the
  // others by vertex_inference_margin_m.
  bool LowestVertex(const Sample& s, Vertex* vertex) const;
  // The box pose the current grasp estimate gives through both hands of one sample.
  Eigen::Isometry3d BoxPoseThroughHands(const HandData& right, const HandData& left) const;

  EstimationModel model_;
  EstimatorOptions options_;
  std::array<Eigen::Vector3d, 4> bottom_vertices_;
  // Shared by all data blocks, not owned by the Problem; declared first so it outlives it.
  std::unique_ptr<ceres::LossFunction> loss_;
  std::unique_ptr<ceres::Problem> problem_;
  // Parameter blocks (stable addresses).
  double mass_[1];
  double com_[3];  // first mass moment h = M p_g (box frame), not p_g itself
  double grasp_[2][6];
  ObjectParameters current_;

  std::deque<std::unique_ptr<WindowSample>> window_;
  std::map<int, std::unique_ptr<Episode>> episodes_;
  int next_episode_id_ = 0;
  int open_episode_ = -1;          // episode of the newest kept pivot sample, -1 if none
  Vertex open_vertex_ = Vertex::kNearRight;
  bool have_last_t_ = false;
  double last_t_ = 0.0;
  long accepted_ = 0;
  long kept_ = 0;
  SampleGroup group_;
  int rejected_ = 0;
  int data_blocks_ = 0;
  int marginalized_ = 0;
  long updates_ = 0;
  bool have_cov_ = false;
  ParameterStd last_std_;
  Excitation last_excited_;

  // Marginal prior 0.5 x^T H x + b^T x over the blocks in marg_blocks_ (global blocks first).
  std::vector<double*> marg_blocks_;
  std::vector<int> marg_sizes_;
  std::vector<int> marg_offsets_;
  Eigen::MatrixXd marg_H_;
  Eigen::VectorXd marg_b_;
  bool marg_dirty_ = false;
  ceres::ResidualBlockId marg_block_ = nullptr;
};

}  // namespace pivot::estimation
