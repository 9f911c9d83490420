#include "pivot/pivot_estimator/pipeline.h"

#include <sstream>
#include <stdexcept>

namespace pivot::pivot_estimator {

using estimation::EstimateStatus;

bool PipelineOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (update_every < 1) return fail("update_every must be >= 1 (steps per Update)");
  if (join_capacity < 1) return fail("join_capacity must be >= 1");
  if (inertia_stencil_steps < 1) return fail("inertia_stencil_steps must be >= 1");
  if (max_pending < 0) return fail("max_pending must be >= 0");
  std::string sub;
  if (!adapter.IsValid(&sub)) return fail(sub);
  if (!estimator.IsValid(&sub)) return fail("estimator options: " + sub);
  return true;
}

namespace {
PipelineOptions Checked(const PipelineOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("pipeline options: " + why);
  return o;
}
}  // namespace

EstimatorPipeline::EstimatorPipeline(const robot_model::Model& model, const PipelineOptions& options)
    : model_(model), options_(Checked(options)), adapter_(model), joiner_(options.join_capacity) {}

EstimatorPipeline::~EstimatorPipeline() = default;

void EstimatorPipeline::Note(const std::string& line) const {
  if (options_.on_note) options_.on_note(line);
}

void EstimatorPipeline::AddPlan(const PlanInfo& plan, std::vector<EstimateOutput>* out) {
  auto it = plans_.find(plan.plan_id);
  if (it != plans_.end()) {
    // The latched and the event reader may both deliver it; a changed plan under the same
    // id takes effect at the next switch to it.
    it->second = plan;
  } else {
    plans_.emplace(plan.plan_id, plan);
  }
  DrainPending(out);
}

void EstimatorPipeline::AddState(const StateInput& state, std::vector<EstimateOutput>* out) {
  JoinedSample pair;
  if (joiner_.AddState(state, &pair)) Enqueue(pair, out);
}

void EstimatorPipeline::AddStatus(const StatusInput& status, std::vector<EstimateOutput>* out) {
  JoinedSample pair;
  if (joiner_.AddStatus(status, &pair)) Enqueue(pair, out);
}

void EstimatorPipeline::Enqueue(const JoinedSample& pair, std::vector<EstimateOutput>* out) {
  ++counters_.joined;
  const bool unknown_plan = !pair.status.plan_id.empty() && plans_.count(pair.status.plan_id) == 0;
  if (pending_.empty() && !unknown_plan) {
    Process(pair, out);
    return;
  }
  if (pending_.empty()) {
    Note("plan '" + pair.status.plan_id + "' not received yet (pivot/control/plan): holding its samples");
  }
  pending_.push_back(pair);
  while (static_cast<int>(pending_.size()) > options_.max_pending) {
    pending_.pop_front();
    ++counters_.no_plan;
  }
  DrainPending(out);
}

void EstimatorPipeline::DrainPending(std::vector<EstimateOutput>* out) {
  while (!pending_.empty()) {
    const std::string& id = pending_.front().status.plan_id;
    if (!id.empty() && plans_.count(id) == 0) return;
    const JoinedSample pair = pending_.front();
    pending_.pop_front();
    Process(pair, out);
  }
}

void EstimatorPipeline::StartPlan(const std::string& plan_id) {
  plan_id_ = plan_id;
  plan_error_.clear();
  estimator_.reset();
  have_last_step_ = false;
  have_block_ = false;
  samples_since_update_ = 0;
  plan_samples_ = 0;
  have_summary_ = false;
  covariance_current_ = false;
  const PlanInfo& plan = plans_.at(plan_id);
  try {
    estimator_ = std::make_unique<estimation::Estimator>(ModelForPlan(plan), options_.estimator);
    std::ostringstream os;
    os << "plan '" << plan_id << "': new estimator for box " << plan.box_size[0] << " x "
       << plan.box_size[1] << " x " << plan.box_size[2] << " m, nominal " << plan.box_mass
       << " kg, grasp height " << plan.grasp_height << " m";
    Note(os.str());
  } catch (const std::exception& e) {
    plan_error_ = std::string("plan '") + plan_id + "' unusable: " + e.what();
    Note(plan_error_);
  }
}

void EstimatorPipeline::Process(const JoinedSample& pair, std::vector<EstimateOutput>* out) {
  const StatusInput& status = pair.status;
  if (status.plan_id.empty()) {
    ++counters_.skipped;  // no plan running: nothing to identify
    return;
  }
  if (status.plan_id != plan_id_) {
    FlushDelay(out);  // the old plan's last samples, without look-ahead
    StartPlan(status.plan_id);
  }
  if (have_last_step_ && pair.state.step <= last_step_) {
    ++counters_.stale;
    return;
  }
  have_last_step_ = true;
  last_step_ = pair.state.step;

  Delayed d;
  d.step = pair.state.step;
  d.stamp = pair.state.stamp;
  const PhaseMapping mapping = MapPhase(status, options_.adapter);
  d.holding = mapping.holding && estimator_ != nullptr;
  if (d.holding) adapter_.Convert(pair.state, status, mapping, &d.sample);
  delay_.push_back(d);
  // A sample is fed once h newer ones exist (the look-ahead of the central differences); the
  // line keeps h fed ones as the look-back.
  const std::size_t h = Lookahead();
  while (next_ < delay_.size() && delay_.size() - 1 - next_ >= h) Feed(next_++, out);
  while (next_ > h) {
    delay_.pop_front();
    --next_;
  }
}

std::size_t EstimatorPipeline::Lookahead() const {
  return options_.compensate_box_inertia ? static_cast<std::size_t>(options_.inertia_stencil_steps) : 0;
}

void EstimatorPipeline::FlushDelay(std::vector<EstimateOutput>* out) {
  while (next_ < delay_.size()) Feed(next_++, out);
  delay_.clear();
  next_ = 0;
}

namespace {

Eigen::Vector3d LogRotation(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Isometry3d HandPose(const estimation::HandMeasurement& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = m.position;
  T.linear() = m.orientation.normalized().toRotationMatrix();
  return T;
}

bool Finite(const estimation::Sample& s) {
  for (const auto& m : s.hand) {
    if (!m.position.allFinite() || !m.orientation.coeffs().allFinite()) return false;
  }
  return true;
}

}  // namespace

bool EstimatorPipeline::InertialWrench(std::size_t i, Eigen::Vector3d* force, Eigen::Vector3d* torque_about_right) const {
  const std::size_t h = static_cast<std::size_t>(options_.inertia_stencil_steps);
  if (!options_.compensate_box_inertia || i < h || i + h >= delay_.size()) return false;
  const Delayed& m = delay_[i - h];
  const Delayed& c = delay_[i];
  const Delayed& p = delay_[i + h];
  if (!(m.holding && c.holding && p.holding) || m.step + h != c.step || c.step + h != p.step) return false;
  if (!Finite(m.sample) || !Finite(c.sample) || !Finite(p.sample)) return false;
  const double dt = 0.5 * (p.stamp - m.stamp);
  if (!(dt > 0.0)) return false;
  const estimation::ObjectParameters& est = estimator_->estimate();
  const estimation::EstimationModel& model = estimator_->model();
  auto box = [&](const Delayed& d) {
    return estimation::BoxPoseFromHands(model, HandPose(d.sample.hand[0]), HandPose(d.sample.hand[1]), est.grasp);
  };
  const Eigen::Isometry3d Bm = box(m), Bc = box(c), Bp = box(p);
  // Central differences of the box motion the kinematics report (the hands hold it rigidly).
  const Eigen::Vector3d a = (Bp * est.com - 2.0 * (Bc * est.com) + Bm * est.com) / (dt * dt);
  const Eigen::Vector3d w = LogRotation(Bp.linear() * Bm.linear().transpose()) / (2.0 * dt);
  const Eigen::Vector3d alpha =
      (LogRotation(Bp.linear() * Bc.linear().transpose()) - LogRotation(Bc.linear() * Bm.linear().transpose())) / (dt * dt);
  // Inertia about the CoM: a uniform box of the estimated mass (not identified).
  const double M = est.mass;
  const double dx = model.box_dx, dy = model.box_dy, dz = model.box_dz;
  const Eigen::Vector3d I_diag = M / 12.0 * Eigen::Vector3d(dy * dy + dz * dz, dx * dx + dz * dz, dx * dx + dy * dy);
  const Eigen::Matrix3d I_W = Bc.linear() * I_diag.asDiagonal() * Bc.linear().transpose();
  // d'Alembert: -M a at the CoM and -(I alpha + w x I w) make the static balance hold.
  const Eigen::Vector3d f = -M * a;
  const Eigen::Vector3d p_g = Bc * est.com;
  *force = f;
  *torque_about_right = (p_g - c.sample.hand[0].position).cross(f) - (I_W * alpha + w.cross(I_W * w));
  return force->allFinite() && torque_about_right->allFinite();
}

void EstimatorPipeline::Feed(std::size_t i, std::vector<EstimateOutput>* out) {
  Delayed& d = delay_[i];
  if (d.holding && estimator_) {
    estimation::Sample s = d.sample;
    Eigen::Vector3d f, tau;
    if (InertialWrench(i, &f, &tau)) {
      s.hand[0].force += f;
      s.hand[0].torque += tau;
      ++counters_.compensated;
    }
    std::string why;
    if (estimator_->AddSample(s, &why)) {
      ++counters_.samples;
      ++plan_samples_;
      ++samples_since_update_;
      covariance_current_ = false;
    } else {
      ++counters_.rejected;
      if (counters_.rejected <= 10 || counters_.rejected % 100 == 0) {
        Note("step " + std::to_string(d.step) + " rejected (" + std::to_string(counters_.rejected) +
             " so far): " + why);
      }
      last_rejection_ = why;
    }
  } else {
    ++counters_.skipped;
  }
  const std::uint64_t block = d.step / static_cast<std::uint64_t>(options_.update_every);
  if (!have_block_ || block != last_block_) {
    have_block_ = true;
    last_block_ = block;
    Emit(d.step, d.stamp, out);
  }
}

namespace {

std::string Truncated(std::string s, std::size_t n) {
  if (s.size() > n) s.resize(n);
  return s;
}

}  // namespace

void EstimatorPipeline::Emit(std::uint64_t step, double stamp, std::vector<EstimateOutput>* out) {
  EstimateOutput e;
  e.step = step;
  e.stamp = stamp;
  e.plan_id = plan_id_;
  const estimation::EstimatorOptions& o = options_.estimator;
  // Prior std until a covariance exists.
  e.std.mass = o.mass_prior_std_kg;
  e.std.com.setConstant(o.com_prior_std_m);
  for (auto& g : e.std.grasp) {
    g.head<3>().setConstant(o.grasp_position_prior_std_m);
    g.tail<3>().setConstant(o.grasp_rotation_prior_std_rad);
  }
  if (!estimator_) {
    e.valid = false;
    e.message = Truncated(plan_error_.empty() ? "no estimator" : plan_error_, 127);
    e.samples_rejected = counters_.rejected;
    out->push_back(e);
    ++counters_.estimates;
    return;
  }
  const bool fresh_needed = !have_summary_ || samples_since_update_ > 0 ||
                            (o.compute_covariance && !covariance_current_);
  if (fresh_needed) {
    summary_ = estimator_->Update();
    ++counters_.updates;
    have_summary_ = true;
    samples_since_update_ = 0;
    covariance_current_ = !o.compute_covariance || summary_.covariance_fresh;
    e.solve_time_ms = summary_.update_time_s * 1e3;
  }
  const estimation::EstimateSummary& s = summary_;
  e.valid = s.status == EstimateStatus::kOk;
  e.params = s.estimate;
  for (int h = 0; h < 2; ++h) {
    e.nominal_contact[h] = estimator_->model().NominalContactPoint(static_cast<estimation::Hand>(h));
  }
  if (s.covariance_available) {
    e.std = s.std;
    e.mass_observable = s.excited.mass;
    e.com_observable = s.excited.ComHorizontal();
    for (int h = 0; h < 2; ++h) {
      bool all = true;
      for (bool b : s.excited.grasp[h]) all = all && b;
      e.grasp_observable[h] = all;
    }
  }
  e.residual_rms = s.residual_rms;
  e.window_samples = s.window_samples;
  e.samples_rejected = counters_.rejected;
  if (!e.valid) {
    if (s.status == EstimateStatus::kEmptyWindow && plan_samples_ == 0) {
      e.message = "not observable: no data yet (the hands are not holding the box)";
    } else {
      e.message = std::string(estimation::EstimateStatusName(s.status)) + ": " + s.message;
    }
  } else {
    std::string missing;
    auto add = [&](bool observable, const char* name) {
      if (observable) return;
      if (!missing.empty()) missing += ", ";
      missing += name;
    };
    add(e.mass_observable, "mass");
    add(e.com_observable, "com");
    add(e.grasp_observable[0], "grasp_right");
    add(e.grasp_observable[1], "grasp_left");
    if (missing.empty()) {
      e.message = "all observable";
    } else if (!s.covariance_available) {
      e.message = "not observable yet (no covariance yet): " + missing;
    } else {
      e.message = "not observable yet: " + missing +
                  (e.mass_observable ? "" : " (mass needs pivots on two vertices)");
    }
  }
  e.message = Truncated(e.message, 127);
  out->push_back(e);
  ++counters_.estimates;
}

}  // namespace pivot::pivot_estimator
