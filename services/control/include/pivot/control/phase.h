#pragma once
// The pivot controller's phases, on their own so that processes which only follow the
// controller (the operator gateway) share the one enum without linking the controller.
// Target `pivot_control_phase` (header only).

namespace pivot::control {

enum class Phase { kIdle, kApproach, kGrasp, kManipulate, kStep, kRelease, kDone, kFault };

inline const char* PhaseName(Phase p) {
  switch (p) {
    case Phase::kIdle: return "idle";
    case Phase::kApproach: return "approach";
    case Phase::kGrasp: return "grasp";
    case Phase::kManipulate: return "manipulate";
    case Phase::kStep: return "step";
    case Phase::kRelease: return "release";
    case Phase::kDone: return "done";
    case Phase::kFault: return "fault";
  }
  return "?";
}

}  // namespace pivot::control
