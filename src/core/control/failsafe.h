// Controller watchdog fail-safe: what to fly when an input falls silent.
//  - No state (the estimator is silent): dead reckoning from the last state with the commands sent (the rate loop
//    taken to track them, drag ignored): rates that bring the thrust axis back to vertical, thrust that cancels the
//    predicted vertical velocity, after hover_time a descent at descent_speed to land_height, then minimum thrust.
//  - State but no reference (the planners are silent): closed loop on the state, holding the position and yaw
//    where the reference stopped, after hover_time descending at descent_speed to land_height.
#pragma once
#include "control/limits.h"

namespace dr {

struct FailSafeParams {
  double hover_time = 1.0;     // s of level hover before the descent
  double descent_speed = 0.5;  // m/s
  double land_height = 0.2;    // m, height where the descent ends (floor z = 0)
  double level_gain = 5.0;     // 1/s, body rate per rad of tilt (dead reckoning)
  double vertical_gain = 2.0;  // 1/s, vertical acceleration per m/s of vertical velocity error
  static FailSafeParams fromYaml(const YamlFile& controller);  // section failsafe
};

class FailSafe {
 public:
  FailSafe(const FailSafeParams& p, const ControlLimits& limits) : p_(p), limits_(limits) {}
  // Blind: the first call after `last` (the last good state) starts the dead reckoning.
  RateThrustCommand blind(double t, const VehicleState& last);
  // Hold-and-descend reference for a known state; the first call fixes the hold point.
  FlatReference hold(double t, const VehicleState& s);
  void reset() { blind_ = hold_ = false; }
  bool blindActive() const { return blind_; }
  bool holdActive() const { return hold_; }

 private:
  FailSafeParams p_;
  ControlLimits limits_;
  bool blind_ = false, hold_ = false;
  double t_start_ = 0, t_hold_ = 0;
  VehicleState pred_;
  RateThrustCommand last_cmd_;
  FlatReference hold_ref_;
};

}  // namespace dr
