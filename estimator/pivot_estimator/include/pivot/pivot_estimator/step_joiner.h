#pragma once
// Pairs robot states and controller statuses by `step`.
//
// The two topics come from different writers through different readers, so status k may
// arrive before or after state k, and the gateway may re-send a state while it waits in
// lockstep. The joiner keeps a fixed ring of `capacity` slots indexed by step % capacity; a
// state or status waits in its slot until its partner arrives (then the pair is returned and
// the slot freed) or until a different step claims the slot (then it is dropped and counted as
// unmatched). Each stream on its own arrives in order (reliable, one writer), so pairs complete
// in step order; the pipeline still drops any pair that is not newer than the last one.

#include <cstdint>
#include <vector>

#include "pivot/pivot_estimator/sample_adapter.h"

namespace pivot::pivot_estimator {

struct JoinedSample {
  StateInput state;
  StatusInput status;
};

class StepJoiner {
 public:
  // capacity >= 1 (throws std::invalid_argument otherwise). Default 64 steps (0.32 s).
  explicit StepJoiner(int capacity = 64);

  // Each returns true and fills *out when this input completes a pair.
  bool AddState(const StateInput& state, JoinedSample* out);
  bool AddStatus(const StatusInput& status, JoinedSample* out);

  // Inputs dropped because a different step claimed their slot before the partner came.
  std::uint64_t unmatched() const { return unmatched_; }
  int capacity() const { return static_cast<int>(slots_.size()); }
  void Clear();

 private:
  struct Slot {
    bool has_state = false;
    bool has_status = false;
    std::uint64_t step = 0;
    JoinedSample pair;
  };
  Slot& Claim(std::uint64_t step);
  bool Complete(Slot& slot, JoinedSample* out);

  std::vector<Slot> slots_;
  std::uint64_t unmatched_ = 0;
};

}  // namespace pivot::pivot_estimator
