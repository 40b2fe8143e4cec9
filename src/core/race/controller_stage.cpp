#include "race/controller_stage.h"

#include <cmath>
#include <stdexcept>

namespace dr {

ControllerStageParams ControllerStageParams::fromYaml(const YamlFile& controller) {
  ControllerStageParams p;
  p.timeout = controller.child("failsafe").getDouble("timeout", p.timeout, 1e-3, 10.0);
  p.arm_duration = controller.child("limits").getDouble("arm_duration", p.arm_duration, 0.0, 10.0);
  p.failsafe = FailSafeParams::fromYaml(controller);
  return p;
}

ControllerStage::ControllerStage(std::unique_ptr<Controller> controller, const ControllerStageParams& params)
    : controller_(std::move(controller)), params_(params), failsafe_(params.failsafe, controller_->limits()) {}

void ControllerStage::replace(std::unique_ptr<Controller> controller, const ControllerStageParams& params) {
  controller_ = std::move(controller);
  params_ = params;
  failsafe_ = FailSafe(params.failsafe, controller_->limits());
}

RateThrustCommand ControllerStage::compute(const VehicleState& s, const FlatReference& r) {
  error_.clear();
  try {
    return applyLimits(controller_->compute(s, r), limits());
  } catch (const std::exception& e) {
    error_ = e.what();
    return hoverCommand(limits(), s.t);
  }
}

RateThrustCommand ControllerStage::command(double t, double now, const VehicleState* s) {
  RateThrustCommand cmd;
  if (!(s && isValid(*s) && !(now > 0.0 && now - s->t > params_.timeout))) {
    if (!have_state_) cmd = hoverCommand(limits(), t);
    else {
      mode_ = Mode::StateLost;
      state_problem_ = s && !isValid(*s) ? "not finite" : "silent";
      cmd = failsafe_.blind(t, last_good_);
    }
  } else {
    if (failsafe_.blindActive()) failsafe_.reset();
    have_state_ = true;
    last_good_ = *s;
    if (std::isnan(first_t_)) first_t_ = s->t;
    if (!have_ref_) {
      if (!have_hold_) hold_ = dr::holdReference(*s), have_hold_ = true;
      mode_ = Mode::Holding;
      cmd = compute(*s, hold_);
    } else if (!isValid(ref_) || s->t - ref_.t > params_.timeout) {
      mode_ = Mode::ReferenceLost;
      cmd = compute(*s, failsafe_.hold(t, *s));
    } else {
      if (failsafe_.holdActive()) failsafe_.reset();
      mode_ = Mode::Tracking;
      cmd = compute(*s, ref_);
    }
    if (mode_ != Mode::ReferenceLost)
      cmd.thrust = armingThrust(cmd.thrust, s->t - first_t_, params_.arm_duration, limits());
  }
  cmd.t = t;
  return isValid(cmd) ? cmd : hoverCommand(limits(), t);
}

}  // namespace dr
