#include "estimate_messages.h"

#include <cmath>

namespace pivot::pivot_control {
namespace {

bool Finite3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

void GraspFromIdl(const pivot::estimator::GraspOffset& g, int hand, control::ObjectEstimateInput* e) {
  const bool finite = Finite3(g.position()) && Finite3(g.rotation());
  e->grasp_observable[hand] = g.observable() && finite;
  e->grasp_position[hand] = finite ? Eigen::Vector3d(g.position()[0], g.position()[1], g.position()[2])
                                   : Eigen::Vector3d::Zero();
  e->grasp_rotation[hand] = finite ? Eigen::Vector3d(g.rotation()[0], g.rotation()[1], g.rotation()[2])
                                   : Eigen::Vector3d::Zero();
}

}  // namespace

TimedEstimate EstimateFromIdl(const pivot::estimator::ObjectEstimate& msg) {
  TimedEstimate t;
  t.step = msg.step();
  t.stamp = msg.stamp();
  control::ObjectEstimateInput& e = t.estimate;
  e.valid = msg.valid() && std::isfinite(msg.residual_rms());
  e.residual_rms = msg.residual_rms();
  e.mass_observable = msg.mass_observable() && std::isfinite(msg.mass());
  e.mass = std::isfinite(msg.mass()) ? msg.mass() : 0.0;
  GraspFromIdl(msg.grasp_right(), 0, &e);
  GraspFromIdl(msg.grasp_left(), 1, &e);
  return t;
}

void EstimateSchedule::Push(const TimedEstimate& e) {
  if (any_pushed_ && e.step <= newest_pushed_) {
    ++dropped_;  // out of order or repeated: the newer one already waits or was applied
    return;
  }
  any_pushed_ = true;
  newest_pushed_ = e.step;
  if (have_last_ && e.step + delay_steps_ <= last_step_seen_) ++late_;  // due before this cycle
  if (count_ == kCapacity) {
    head_ = (head_ + 1) % kCapacity;
    --count_;
    ++dropped_;
  }
  ring_[static_cast<std::size_t>((head_ + count_) % kCapacity)] = e;
  ++count_;
}

bool EstimateSchedule::Take(std::uint64_t step, TimedEstimate* out) {
  have_last_ = true;
  last_step_seen_ = step;
  bool got = false;
  while (count_ > 0) {
    const TimedEstimate& front = ring_[static_cast<std::size_t>(head_)];
    if (front.step + delay_steps_ > step) break;
    *out = front;
    got = true;
    head_ = (head_ + 1) % kCapacity;
    --count_;
  }
  return got;
}

}  // namespace pivot::pivot_control
