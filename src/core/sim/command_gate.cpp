#include "sim/command_gate.h"

#include <algorithm>
#include <cmath>

namespace dr {

CommandGateParams CommandGateParams::forVehicle(const VehicleParams& v) {
  return {v.maxThrust(), v.rate_input_max, 0.25 * v.dt};
}

CommandGate::Verdict CommandGate::check(RateThrustCommand* c, double now, bool lockstep) {
  auto verdict = [&](Verdict v) {
    ++counts_[static_cast<int>(v)];
    return v;
  };
  if (!isValid(*c) || !std::isfinite(c->t)) return verdict(Verdict::NotFinite);
  const double lo = lockstep ? now - p_.tol : now - p_.realtime_window;
  if (c->t > now + p_.tol) return verdict(Verdict::Future);
  if (c->t < lo || c->t < last_ - p_.tol) return verdict(Verdict::Past);
  last_ = std::max(last_, c->t);
  const Eigen::Vector3d rates = c->rates.cwiseMax(-p_.max_rate).cwiseMin(p_.max_rate);
  const bool clamped = c->thrust > p_.max_thrust || rates != c->rates;
  c->thrust = std::min(c->thrust, p_.max_thrust);
  c->rates = rates;
  return verdict(clamped ? Verdict::Clamped : Verdict::Accepted);
}

const char* CommandGate::name(Verdict v) {
  static const char* const names[] = {"accepted", "clamped", "not finite", "stamped in the future",
                                      "stamped in the past"};
  return names[static_cast<int>(v)];
}

}  // namespace dr
