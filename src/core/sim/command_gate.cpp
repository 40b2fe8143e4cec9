#include "sim/command_gate.h"

#include <algorithm>
#include <cmath>

namespace dr {

CommandGateParams CommandGateParams::forVehicle(const VehicleParams& v) {
  CommandGateParams p;
  p.max_thrust = v.maxThrust();
  p.max_rate = v.rate_input_max;
  p.tol = 0.25 * v.dt;
  return p;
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
  bool clamped = false;
  if (c->thrust > p_.max_thrust) {
    c->thrust = p_.max_thrust;
    clamped = true;
  }
  for (int i = 0; i < 3; ++i) {
    const double r = std::clamp(c->rates[i], -p_.max_rate, p_.max_rate);
    clamped |= r != c->rates[i];
    c->rates[i] = r;
  }
  return verdict(clamped ? Verdict::Clamped : Verdict::Accepted);
}

const char* CommandGate::name(Verdict v) {
  switch (v) {
    case Verdict::Accepted: return "accepted";
    case Verdict::Clamped: return "clamped";
    case Verdict::NotFinite: return "not finite";
    case Verdict::Future: return "stamped in the future";
    case Verdict::Past: return "stamped in the past";
  }
  return "?";
}

}  // namespace dr
