#include "pivot/control/impedance_grasp.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pivot::control {

bool ImpedanceOptions::IsValid(std::string* why) const {
  std::ostringstream err;
  if (!(std::isfinite(mass) && mass > 0.0)) err << "ImpedanceOptions.mass must be > 0; ";
  if (!(std::isfinite(damping) && damping >= 0.0)) err << "ImpedanceOptions.damping must be >= 0; ";
  if (!std::isfinite(desired_force)) err << "ImpedanceOptions.desired_force must be finite; ";
  if (!(std::isfinite(dt) && dt > 0.0)) err << "ImpedanceOptions.dt must be > 0; ";
  if (!(std::isfinite(min_position) && std::isfinite(max_position) && min_position < max_position))
    err << "ImpedanceOptions needs finite min_position < max_position; ";
  if (why != nullptr) *why = err.str();
  return err.str().empty();
}

ImpedanceGrasp::ImpedanceGrasp(const ImpedanceOptions& options) : options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  desired_force_ = options.desired_force;
  Reset(0.0);
}

void ImpedanceGrasp::Reset(double x0) {
  if (!std::isfinite(x0)) x0 = 0.0;
  x_ = std::clamp(x0, options_.min_position, options_.max_position);
  x_prev_ = x_;
}

double ImpedanceGrasp::Step(double f) {
  if (!std::isfinite(f)) return x_;
  const double dt = options_.dt;
  const double dx = x_ - x_prev_;  // x(t) - x(t - dt)
  // Eq. (2), term by term.
  double x_next = x_ + dt * dt / options_.mass * (desired_force_ - f - options_.damping * dx / dt) + dx;
  x_prev_ = x_;
  if (x_next <= options_.min_position || x_next >= options_.max_position) {
    x_next = std::clamp(x_next, options_.min_position, options_.max_position);
    x_prev_ = x_next;  // stop at the bound instead of integrating further into it
  }
  x_ = x_next;
  return x_;
}

}  // namespace pivot::control
