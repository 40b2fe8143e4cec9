#include "sim/race_session.h"

#include <string>

namespace dr {

void RaceSession::Params::check() const {
  if (control_period_steps < 1 || control_period_steps > 96)
    throw ConfigError("control_period_steps: value " + std::to_string(control_period_steps) + " outside [1, 96]");
  if (!(max_time >= 0.0)) throw ConfigError("max_sim_time: value " + std::to_string(max_time) + " must be >= 0");
  if (!(linger >= 0.0 && linger <= 10.0))
    throw ConfigError("linger: value " + std::to_string(linger) + " outside [0, 10] s");
}

RaceSession::RaceSession(const SimParams& sim, const Course& course, uint64_t noise_seed, const Params& params)
    : p_(params), sim_(sim, course, noise_seed), gate_(CommandGateParams::forVehicle(sim.vehicle)) {
  p_.check();
}

CommandGate::Verdict RaceSession::offer(RateThrustCommand* c, double now) {
  const CommandGate::Verdict v = gate_.check(c, now, p_.lockstep);
  if (v == CommandGate::Verdict::Accepted || v == CommandGate::Verdict::Clamped) pending_ = *c, have_pending_ = true;
  return v;
}

bool RaceSession::takeCommand() {
  const bool taken = have_pending_ && sim_.setCommand(pending_);
  have_pending_ = false;
  return taken;
}

Simulator::StepOutput RaceSession::step() {
  Simulator::StepOutput out = sim_.step();
  if (p_.max_time > 0 && sim_.time() >= p_.max_time && !out.finished) sim_.interrupt(), out.finished = true;
  if (lingering()) {
    done_ = sim_.time() >= linger_end_ - 0.5 * sim_.params().vehicle.dt || !sim_.collisionAfterFinish().empty();
  } else if (out.finished) {
    done_ = !(p_.linger > 0.0);
    if (!done_) linger_end_ = sim_.time() + p_.linger, sim_.goOn();
  }
  return out;
}

}  // namespace dr
