// The controller stage: odometry and the flat reference in, rate + thrust out. Around the control law (built-in
// or a plugin: control/controller.h Controller) it keeps the rules of a command: a level hover before any state;
// before any reference, a hold of the first state; a stale or non-finite reference: the fail-safe hold, then a
// descent; a stale, silent or non-finite state: the fail-safe's dead-reckoned level hover, then a descent; the
// arming thrust after the first state; every command clamped to the limits, never non-finite.
#pragma once
#include <limits>

#include "control/controller.h"
#include "control/failsafe.h"

namespace dr {

struct ControllerStageParams {
  double timeout = 0.05;      // s: a state or reference older than this fails safe
  double arm_duration = 0.2;  // s after the first state with the thrust at least the vehicle's arming thrust
  FailSafeParams failsafe;
  static ControllerStageParams fromYaml(const YamlFile& controller);  // config/controller.yaml
};

class ControllerStage {
 public:
  ControllerStage(std::unique_ptr<Controller> controller, const ControllerStageParams& params);
  // A new control law and its limits (run-time gains, a reload); a fail-safe under way starts again.
  void replace(std::unique_ptr<Controller> controller, const ControllerStageParams& params);

  void reference(const FlatReference& r) { ref_ = r, have_ref_ = true; }
  // The command at time t for state *s (nullptr: none), staleness judged at `now`.
  RateThrustCommand command(double t, double now, const VehicleState* s);

  enum class Mode { Waiting, Holding, Tracking, ReferenceLost, StateLost };
  Mode mode() const { return mode_; }
  const char* stateProblem() const { return state_problem_; }  // StateLost: "silent" or "not finite"
  double lastStateTime() const { return last_good_.t; }
  const FlatReference& lastReference() const { return ref_; }
  const FlatReference& holdReference() const { return hold_; }
  const std::string& error() const { return error_; }  // the control law's last exception ("" if none)
  const Controller& controller() const { return *controller_; }
  const ControlLimits& limits() const { return controller_->limits(); }
  const ControllerStageParams& params() const { return params_; }

 private:
  RateThrustCommand compute(const VehicleState& s, const FlatReference& r);
  std::unique_ptr<Controller> controller_;
  ControllerStageParams params_;
  FailSafe failsafe_;
  Mode mode_ = Mode::Waiting;
  const char* state_problem_ = "";
  bool have_state_ = false, have_ref_ = false, have_hold_ = false;
  VehicleState last_good_;
  FlatReference ref_, hold_;
  double first_t_ = std::numeric_limits<double>::quiet_NaN();
  std::string error_;
};

}  // namespace dr
