#include "pivot/control/force_averager.h"

#include <stdexcept>

namespace pivot::control {

bool ForceAveragerOptions::IsValid(std::string* why) const {
  if (window < 1 || window > ForceAverager::kMaxWindow) {
    if (why != nullptr) {
      *why = "ForceAveragerOptions.window must be in [1, " +
             std::to_string(ForceAverager::kMaxWindow) + "], got " + std::to_string(window);
    }
    return false;
  }
  if (why != nullptr) why->clear();
  return true;
}

ForceAverager::ForceAverager(const ForceAveragerOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  window_ = options.window;
  Reset();
}

bool ForceAverager::Add(const Vector6d& sample) {
  if (!sample.allFinite()) {
    ++rejected_;
    return false;
  }
  ring_[head_] = sample;
  head_ = (head_ + 1) % window_;
  if (count_ < window_) ++count_;
  return true;
}

Vector6d ForceAverager::Mean() const {
  Vector6d sum = Vector6d::Zero();
  if (count_ == 0) return sum;
  // The newest `count_` samples end just before head_.
  for (int i = 0; i < count_; ++i) sum += ring_[(head_ - 1 - i + window_) % window_];
  return sum / static_cast<double>(count_);
}

void ForceAverager::Reset() {
  for (auto& s : ring_) s.setZero();
  head_ = 0;
  count_ = 0;
}

}  // namespace pivot::control
