// What the simulator bridge accepts as a rate + thrust command, decided in one place (ROS-free):
//  - finite, thrust >= 0 (else NotFinite, dropped);
//  - stamped for the current control period: in lockstep within tol of the period's start, in realtime no later
//    than the sim clock + tol and no older than realtime_window, and never older than the last accepted command
//    (else Future / Past, dropped). One forged stamp far ahead is dropped and leaves the pacing as it was;
//  - thrust clamped to [0, max_thrust] (the rotors' limit), each body rate to +-max_rate (Clamped, then accepted).
#pragma once
#include <cstdint>

#include "common/types.h"
#include "dynamics/vehicle_params.h"

namespace dr {

struct CommandGateParams {
  double max_thrust = 0;        // N, 4 k_f w_max^2
  double max_rate = 0;          // rad/s, per axis
  double tol = 0;               // s, stamp tolerance (a quarter of a physics step)
  double realtime_window = 0.1; // s, how old a command may be in realtime pacing
  static CommandGateParams forVehicle(const VehicleParams& v);  // tol: a quarter of a physics step
};

class CommandGate {
 public:
  enum class Verdict { Accepted, Clamped, NotFinite, Future, Past };
  explicit CommandGate(const CommandGateParams& p) : p_(p) {}
  // `now`: the start of the control period being waited for (lockstep) or the sim clock (realtime).
  // Clamps *c in place when it returns Clamped; *c is to be used for Accepted and Clamped only.
  Verdict check(RateThrustCommand* c, double now, bool lockstep);
  static const char* name(Verdict v);

  uint64_t count(Verdict v) const { return counts_[static_cast<int>(v)]; }
  double lastAccepted() const { return last_; }

 private:
  CommandGateParams p_;
  double last_ = -1e300;
  uint64_t counts_[5] = {0, 0, 0, 0, 0};
};

}  // namespace dr
