// ObjectEstimate (idl/estimator.idl, pivot/estimator/object) -> the controller's
// ObjectEstimateInput, and the schedule that decides at which control step an estimate takes
// effect.
//
// Why a schedule: an estimate arrives over DDS at a wall-clock moment, which in a lockstep run
// falls at no particular step. Applied on arrival, the controller's behaviour would depend on
// thread timing and lockstep runs would stop repeating. Each estimate instead takes effect at
// the first control step at or after its own `step` (the newest robot-state step in its window)
// plus `delay_steps`; the estimator publishes within about ten steps of that (20-step update
// period, 8-step look-ahead), so with the default delay (200 steps, 1 s) it has arrived long
// before in any healthy run. One that arrives later is applied on arrival and counted as late.
#pragma once

#include <array>
#include <cstdint>

#include <pivot_idl/estimator.h>

#include "pivot/control/pivot_controller.h"

namespace pivot::pivot_control {

struct TimedEstimate {
  std::uint64_t step = 0;  // ObjectEstimate.step
  double stamp = 0.0;      // ObjectEstimate.stamp [s]
  control::ObjectEstimateInput estimate;
};

// Field by field; a part the estimator does not report observable keeps its flag false (its
// numbers are not meant, estimator.idl). Non-finite numbers make the part unusable.
TimedEstimate EstimateFromIdl(const pivot::estimator::ObjectEstimate& msg);

// Fixed capacity, no allocation: the loop thread's side (Push from a lock-free queue it drains,
// Take each cycle). Estimates are expected in step order; an older one than the newest held is
// dropped.
class EstimateSchedule {
 public:
  static constexpr int kCapacity = 16;
  explicit EstimateSchedule(std::uint64_t delay_steps = 200) : delay_steps_(delay_steps) {}

  // Queues an estimate; the oldest waiting one is dropped if the schedule is full (counted).
  void Push(const TimedEstimate& e);
  // The newest estimate due at control step `step` (its step + delay <= step), if any became
  // due since the last call; true and *out set then. Estimates already past due when pushed
  // (late) are taken at the next call and counted.
  bool Take(std::uint64_t step, TimedEstimate* out);

  std::uint64_t late() const { return late_; }
  std::uint64_t dropped() const { return dropped_; }
  int waiting() const { return count_; }

 private:
  std::uint64_t delay_steps_;
  std::array<TimedEstimate, kCapacity> ring_{};
  int head_ = 0, count_ = 0;
  bool have_last_ = false;
  std::uint64_t last_step_seen_ = 0;   // newest control step given to Take
  std::uint64_t newest_pushed_ = 0;
  bool any_pushed_ = false;
  std::uint64_t late_ = 0, dropped_ = 0;
};

}  // namespace pivot::pivot_control
