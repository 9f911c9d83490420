#include "pivot/pivot_estimator/step_joiner.h"

#include <stdexcept>

namespace pivot::pivot_estimator {

StepJoiner::StepJoiner(int capacity) {
  if (capacity < 1) throw std::invalid_argument("StepJoiner capacity must be >= 1");
  slots_.resize(static_cast<std::size_t>(capacity));
}

StepJoiner::Slot& StepJoiner::Claim(std::uint64_t step) {
  Slot& s = slots_[step % slots_.size()];
  if ((s.has_state || s.has_status) && s.step != step) {
    ++unmatched_;  // the partner of the older step never came
    s.has_state = s.has_status = false;
  }
  s.step = step;
  return s;
}

bool StepJoiner::Complete(Slot& slot, JoinedSample* out) {
  if (!(slot.has_state && slot.has_status)) return false;
  *out = slot.pair;
  slot.has_state = slot.has_status = false;
  return true;
}

bool StepJoiner::AddState(const StateInput& state, JoinedSample* out) {
  Slot& s = Claim(state.step);
  s.pair.state = state;  // a re-sent state replaces the first copy
  s.has_state = true;
  return Complete(s, out);
}

bool StepJoiner::AddStatus(const StatusInput& status, JoinedSample* out) {
  Slot& s = Claim(status.step);
  s.pair.status = status;
  s.has_status = true;
  return Complete(s, out);
}

void StepJoiner::Clear() {
  for (Slot& s : slots_) s.has_state = s.has_status = false;
}

}  // namespace pivot::pivot_estimator
