#pragma once
// Everything pivot_estimator does between the topics, on one thread, without DDS:
// states + statuses + plans in, object estimates out.
//
//   plans    --AddPlan-->   known plans (plan_id -> box, nominal mass, grasp height)
//   states   --AddState-->  StepJoiner --pair k--> Process(k)
//   statuses --AddStatus--/
//
// Process(k), strictly in step order:
//  * status.plan_id empty: no plan is running; the sample is skipped.
//  * plan_id not yet received: the pair waits (in order) until the plan arrives; more than
//    max_pending waiting pairs drop the oldest (counted in no_plan).
//  * plan_id differs from the current plan: a new estimation::Estimator for that plan's box
//    (a full reset: window, marginal prior, update count); step order restarts with it.
//  * a pair not newer than the last processed step of the same plan is dropped (stale).
//  * MapPhase: while the hands hold the box, SampleAdapter; the sample waits
//    inertia_stencil_steps in a delay line (look-ahead of the inertia compensation), then
//    Estimator::AddSample (a rejected sample is counted and changes nothing); otherwise skipped.
//  * Every time the fed sample's step enters a new block of update_every steps
//    (floor(step / update_every) changes), Estimator::Update runs (unless nothing changed since the last Update and its
//    covariance is current: then the last estimate is repeated) and one EstimateOutput is
//    emitted, stamped with the step and stamp of this sample (every sample up to it was seen).
// The output depends only on the sequence of pairs and plans, never on arrival timing, so a
// lockstep run and a replay of its recorded state + status give the same estimates.

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pivot/estimation/estimator.h"
#include "pivot/pivot_estimator/sample_adapter.h"
#include "pivot/pivot_estimator/step_joiner.h"

namespace pivot::pivot_estimator {

struct PipelineOptions {
  estimation::EstimatorOptions estimator;  // window, decimation, noise, solver (library defaults)
  AdapterOptions adapter;
  // Steps (5 ms each) per Update. Default 20: 10 Hz of sim time.
  int update_every = 20;
  // StepJoiner ring. Default 64.
  int join_capacity = 64;
  // Pairs kept while their plan has not arrived. Default 2000 (10 s).
  int max_pending = 2000;
  // Box inertia (d'Alembert) compensation. The estimator's model is static; at the paper's
  // primitive speeds (5 deg in 1 s) the box's inertial moment about nu is ~15 % of the gravity
  // moment at the incline's peak acceleration and, being correlated with the tilt, biases M
  // and the CoM height (+6 % mass on the synthetic paper run). With this on, each holding
  // sample's right-hand wrench gets the inertial wrench -M a_g at the CoM and
  // -(I alpha + w x I w), from central differences of the box pose the kinematics give (hand
  // poses and the current grasp-offset estimate) over +-inertia_stencil_steps, and the current
  // mass/CoM estimate (I: uniform box of that mass). Costs a delay of inertia_stencil_steps.
  bool compensate_box_inertia = true;
  int inertia_stencil_steps = 8;  // 40 ms each side
  // Optional: called with one line for notable events (plan switch, first rejection ...).
  std::function<void(const std::string&)> on_note;
  bool IsValid(std::string* why) const;
};

// One pivot/estimator/object message, as plain C++.
struct EstimateOutput {
  std::uint64_t step = 0;  // newest sample fed to the estimator (all before it were seen)
  double stamp = 0.0;
  std::string plan_id;
  bool valid = false;      // the last Update solved (values are the current solution)
  estimation::ObjectParameters params;  // current values (also for unobservable parameters)
  // The plan's nominal contact points (box frame): ObjectEstimate's grasp position is
  // params.grasp[h].contact_point minus this (the offset from the nominal grasp point).
  std::array<Eigen::Vector3d, 2> nominal_contact = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  // Posterior std where the covariance is available, else the prior std of the options.
  estimation::ParameterStd std;
  bool mass_observable = false;
  bool com_observable = false;  // horizontal CoM components determined
  std::array<bool, 2> grasp_observable = {false, false};  // all 6 components of the hand
  double residual_rms = 0.0;
  int window_samples = 0;
  double solve_time_ms = 0.0;   // wall time of the Update (not deterministic)
  std::uint64_t samples_rejected = 0;  // since start
  std::string message;          // why not valid / what is not observable
};

struct PipelineCounters {
  std::uint64_t joined = 0;    // state/status pairs completed
  std::uint64_t samples = 0;   // accepted by Estimator::AddSample
  std::uint64_t rejected = 0;  // refused by Estimator::AddSample (non-finite, spike, ...)
  std::uint64_t skipped = 0;   // hands not holding the box, or no plan running
  std::uint64_t stale = 0;     // pairs not newer than the last processed step
  std::uint64_t no_plan = 0;   // pairs dropped while waiting for their plan
  std::uint64_t updates = 0;   // Estimator::Update calls
  std::uint64_t compensated = 0;  // samples fed with the inertial wrench added
  std::uint64_t estimates = 0; // EstimateOutputs emitted
};

class EstimatorPipeline {
 public:
  // `model` must outlive the pipeline. Throws std::invalid_argument for invalid options or a
  // model without the adapter's frames.
  EstimatorPipeline(const robot_model::Model& model, const PipelineOptions& options);
  ~EstimatorPipeline();

  // Each appends the estimates the input completed (0 or more, in step order) to *out.
  void AddPlan(const PlanInfo& plan, std::vector<EstimateOutput>* out);
  void AddState(const StateInput& state, std::vector<EstimateOutput>* out);
  void AddStatus(const StatusInput& status, std::vector<EstimateOutput>* out);

  const PipelineCounters& counters() const { return counters_; }
  std::uint64_t unmatched() const { return joiner_.unmatched(); }
  std::size_t pending() const { return pending_.size(); }
  const std::string& current_plan() const { return plan_id_; }
  const std::string& last_rejection() const { return last_rejection_; }
  // The estimator of the current plan (null before the first plan or for an invalid plan).
  const estimation::Estimator* estimator() const { return estimator_.get(); }

 private:
  void Enqueue(const JoinedSample& pair, std::vector<EstimateOutput>* out);
  void DrainPending(std::vector<EstimateOutput>* out);
  void Process(const JoinedSample& pair, std::vector<EstimateOutput>* out);
  void StartPlan(const std::string& plan_id);
  // One joined sample of the current plan, converted when holding.
  struct Delayed {
    std::uint64_t step = 0;
    double stamp = 0.0;
    bool holding = false;
    estimation::Sample sample;
  };
  std::size_t Lookahead() const;
  void Feed(std::size_t i, std::vector<EstimateOutput>* out);
  void FlushDelay(std::vector<EstimateOutput>* out);
  bool InertialWrench(std::size_t i, Eigen::Vector3d* force, Eigen::Vector3d* torque_about_right) const;
  void Emit(std::uint64_t step, double stamp, std::vector<EstimateOutput>* out);
  void Note(const std::string& line) const;

  const robot_model::Model& model_;
  PipelineOptions options_;
  SampleAdapter adapter_;
  StepJoiner joiner_;
  std::map<std::string, PlanInfo> plans_;
  std::deque<JoinedSample> pending_;

  std::string plan_id_;         // current plan ("" before the first)
  std::string plan_error_;      // why the current plan has no estimator
  std::unique_ptr<estimation::Estimator> estimator_;
  bool have_last_step_ = false;
  std::uint64_t last_step_ = 0;
  bool have_block_ = false;
  std::uint64_t last_block_ = 0;
  std::uint64_t samples_since_update_ = 0;
  std::uint64_t plan_samples_ = 0;  // accepted samples of the current plan
  bool have_summary_ = false;
  bool covariance_current_ = false;
  estimation::EstimateSummary summary_;
  std::deque<Delayed> delay_;  // look-back (fed) + look-ahead (not yet fed) samples
  std::size_t next_ = 0;       // index in delay_ of the next sample to feed
  std::string last_rejection_;
  PipelineCounters counters_;
};

}  // namespace pivot::pivot_estimator
