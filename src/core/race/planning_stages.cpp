#include "race/planning_stages.h"

#include <stdexcept>

namespace dr {

LongHorizonStage::LongHorizonStage(LongHorizon* planner, const std::vector<std::string>& race_gates,
                                   const PlannerParams& params)
    : planner_(planner) {
  for (size_t i = 0; i < race_gates.size(); ++i) slots_[race_gates[i]].push_back(static_cast<int>(i));
  const LongHorizonParams& lh = params.long_horizon;
  if (lh.drag_prior_std > 0.0)
    drag_estimator_.emplace(DragEstimatorParams{params.limits.drag_coefficient, lh.drag_prior_std, lh.drag_force_std,
                                                lh.drag_step, lh.drag_hold});
}

bool LongHorizonStage::imu(double t, const Eigen::Vector3d& accel) {
  if (!std::isfinite(t) || !accel.allFinite()) return false;
  if (!drag_estimator_) return true;
  imu_.emplace_back(t, accel);
  if (imu_.size() > kMaxImu) imu_.pop_front();
  return true;
}

void LongHorizonStage::odometry(const VehicleState& s) {
  latest_ = s, have_latest_ = true;
  if (!drag_estimator_) return;
  for (; !imu_.empty() && imu_.front().first <= s.t; imu_.pop_front()) drag_estimator_->add(imu_.front().second, s.v, s.q);
  const double c = drag_estimator_->planned(s.t);
  if (c != (std::isnan(drag_) ? drag_estimator_->prior() : drag_) && planner_->setDragCoefficient(c)) {
    drag_ = c;
    drag_pending_ = true;
  }
}

std::vector<std::string> LongHorizonStage::gates(const std::vector<GateEstimateView>& estimates) {
  std::vector<std::string> refused;
  for (const GateEstimateView& e : estimates) {
    auto it = slots_.find(e.name);
    if (it == slots_.end()) continue;
    bool ok = true;
    for (int slot : it->second) ok = planner_->setGateCorners(slot, e.corners, e.uncertainty) && ok;
    if (!ok) refused.push_back(e.name);
  }
  gates_pending_ = true;
  return refused;
}

LongHorizonStage::Outcome LongHorizonStage::plan() {
  error_.clear();
  if (!planner_->haveState()) return last_ = Outcome::NoState;
  const bool finished = planner_->finished();  // a planner may still plan the stop after the last gate
  bool ok = false;
  try {
    ok = planner_->plan();
  } catch (const std::exception& e) {
    error_ = std::string("the planner threw: ") + e.what();
  }
  if (finished && !ok && error_.empty()) return last_ = Outcome::Finished;
  ++(ok ? replans_ : failed_);
  return last_ = ok ? Outcome::Planned : Outcome::Failed;
}

bool LongHorizonStage::tick() {
  bool planned = false;
  if (gates_pending_ || drag_pending_) {
    gates_pending_ = drag_pending_ = false;
    advance();
    planned = plan() == Outcome::Planned;
  }
  if (have_latest_ && (advance() || planner_->trajectory().empty())) planned = plan() == Outcome::Planned || planned;
  return planned;
}

ShortHorizonStage::Outcome ShortHorizonStage::reference(VehicleState s, FlatReference* ref) {
  error_.clear();
  if (long_.empty()) return Outcome::None;
  const bool in_short = !short_.empty() && s.t >= short_.t0() && s.t <= short_.endTime();
  s.a = in_short ? short_.derivative(s.t, 2) : long_.derivative(s.t, 2);
  Trajectory out;
  bool ok = false;
  try {
    ok = planner_->update(long_, s, &out);
  } catch (const std::exception& e) {
    error_ = std::string("the planner threw: ") + e.what();
  }
  if (ok) short_ = std::move(out);
  if (short_.empty()) return Outcome::None;
  *ref = short_.reference(s.t);
  ref->t = s.t;
  if (!isValid(*ref)) return Outcome::None;
  return ok ? Outcome::Updated : Outcome::Kept;
}

}  // namespace dr
