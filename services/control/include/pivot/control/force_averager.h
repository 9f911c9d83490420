// Moving average of the last N wrench samples (paper §5: "we use an average value of the last 20
// samplings measured every 5 ms"). Fixed ring, no allocation after construction.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

namespace pivot::control {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct ForceAveragerOptions {
  // Samples averaged. Default 20 (paper §5). Valid [1, ForceAverager::kMaxWindow].
  int window = 20;
  bool IsValid(std::string* why) const;
};

class ForceAverager {
 public:
  static constexpr int kMaxWindow = 256;

  // Throws std::invalid_argument when the options are invalid.
  explicit ForceAverager(const ForceAveragerOptions& options = ForceAveragerOptions());

  // Adds one sample. A sample with a non-finite component is rejected (returns false, counted in
  // rejected()) so one bad packet cannot poison the next `window` averages.
  bool Add(const Vector6d& sample);
  // Mean of the samples held (up to `window`, fewer right after Reset); zero when empty.
  // Summed afresh each call (window * 6 additions), so no running-sum drift.
  Vector6d Mean() const;
  int count() const { return count_; }
  int window() const { return window_; }
  bool full() const { return count_ == window_; }
  long rejected() const { return rejected_; }
  void Reset();

 private:
  std::array<Vector6d, kMaxWindow> ring_;
  int window_ = 20;
  int head_ = 0;   // next slot to write
  int count_ = 0;
  long rejected_ = 0;
};

}  // namespace pivot::control
