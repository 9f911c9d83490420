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
  if (status.plan_id != plan_id_) StartPlan(status.plan_id);
  if (have_last_step_ && pair.state.step <= last_step_) {
    ++counters_.stale;
    return;
  }
  have_last_step_ = true;
  last_step_ = pair.state.step;

  const PhaseMapping mapping = MapPhase(status, options_.adapter);
  if (mapping.holding && estimator_) {
    adapter_.Convert(pair.state, status, mapping, &sample_);
    std::string why;
    if (estimator_->AddSample(sample_, &why)) {
      ++counters_.samples;
      ++plan_samples_;
      ++samples_since_update_;
      covariance_current_ = false;
    } else {
      ++counters_.rejected;
      if (counters_.rejected <= 10 || counters_.rejected % 100 == 0) {
        Note("step " + std::to_string(pair.state.step) + " rejected (" +
             std::to_string(counters_.rejected) + " so far): " + why);
      }
      last_rejection_ = why;
    }
  } else {
    ++counters_.skipped;
  }

  const std::uint64_t block = pair.state.step / static_cast<std::uint64_t>(options_.update_every);
  if (!have_block_ || block != last_block_) {
    have_block_ = true;
    last_block_ = block;
    Emit(pair, out);
  }
}

namespace {

std::string Truncated(std::string s, std::size_t n) {
  if (s.size() > n) s.resize(n);
  return s;
}

}  // namespace

void EstimatorPipeline::Emit(const JoinedSample& pair, std::vector<EstimateOutput>* out) {
  EstimateOutput e;
  e.step = pair.state.step;
  e.stamp = pair.state.stamp;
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
