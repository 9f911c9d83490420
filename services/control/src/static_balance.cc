#include "pivot/control/static_balance.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pivot::control {

StaticBalanceResult ComputeStaticBalancePoint(const Eigen::Vector3d& com, double robot_mass,
                                              const HandForce* hands, int num_hands,
                                              double gravity) {
  StaticBalanceResult r;
  if (!com.allFinite() || !(robot_mass > 0.0) || !(gravity > 0.0) || num_hands < 0 ||
      (num_hands > 0 && hands == nullptr)) {
    return r;
  }
  const double mg = robot_mass * gravity;
  double load = mg;
  double sx = mg * com.x();
  double sy = mg * com.y();
  for (int i = 0; i < num_hands; ++i) {
    const Eigen::Vector3d& p = hands[i].position;
    const Eigen::Vector3d& f = hands[i].force;
    if (!p.allFinite() || !f.allFinite()) return r;
    load += f.z();
    sx += -p.z() * f.x() + p.x() * f.z();
    sy += -p.z() * f.y() + p.y() * f.z();
  }
  if (!(load > 1e-9 * mg)) return r;
  r.p_s = Eigen::Vector2d(sx / load, sy / load);
  r.normal_load = load;
  r.valid = true;
  return r;
}

bool BalanceOptions::IsValid(std::string* why) const {
  std::ostringstream err;
  if (!(std::isfinite(gain) && gain >= 0.0)) err << "BalanceOptions.gain must be >= 0; ";
  if (!(std::isfinite(max_offset) && max_offset >= 0.0)) err << "BalanceOptions.max_offset must be >= 0; ";
  if (!(std::isfinite(max_rate) && max_rate > 0.0)) err << "BalanceOptions.max_rate must be > 0; ";
  if (!(std::isfinite(dt) && dt > 0.0)) err << "BalanceOptions.dt must be > 0; ";
  if (gain * dt >= 1.0) err << "BalanceOptions.gain * dt must be < 1 (the loop would overshoot); ";
  if (why != nullptr) *why = err.str();
  return err.str().empty();
}

WaistShiftController::WaistShiftController(const BalanceOptions& options) : options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
}

const Eigen::Vector2d& WaistShiftController::Update(const Eigen::Vector2d& p_s,
                                                    const Eigen::Vector2d& p_desired) {
  if (!p_s.allFinite() || !p_desired.allFinite()) return offset_;
  const double step_max = options_.max_rate * options_.dt;
  for (int a = 0; a < 2; ++a) {
    const double step =
        std::clamp(options_.gain * options_.dt * (p_desired[a] - p_s[a]), -step_max, step_max);
    offset_[a] = std::clamp(offset_[a] + step, -options_.max_offset, options_.max_offset);
  }
  return offset_;
}

}  // namespace pivot::control
