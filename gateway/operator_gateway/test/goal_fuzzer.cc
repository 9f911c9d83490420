// libFuzzer target (clang builds only): arbitrary bytes decoded as MoveBoxGoal CDR, then
// validated. Any crash, sanitizer report or accepted non-finite goal is a finding.
//   operator_goal_fuzzer -max_total_time=60
#include <cmath>
#include <cstdlib>

#include "pivot/operator_gateway/idl_adapters.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace og = pivot::operator_gateway;
  const auto goal = og::DecodeMoveBoxGoal(data, size);
  if (!goal) return 0;
  const og::GoalRequest req = og::FromIdl(*goal);
  og::ValidationContext c;
  c.box_pose = pivot::pivot_geometry::FloorPose{0.38, 0.0, 0.0};
  const og::ValidationResult r = og::ValidateGoal(req, og::GatewayModel(), c);
  const bool finite = std::isfinite(req.target.x) && std::isfinite(req.target.y) &&
                      std::isfinite(req.target.yaw) && std::isfinite(req.position_tolerance) &&
                      std::isfinite(req.yaw_tolerance);
  if (r.ok && !finite) std::abort();
  return 0;
}
