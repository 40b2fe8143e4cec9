#include "race/planning_stages.h"

#include <stdexcept>

namespace dr {

LongHorizonStage::LongHorizonStage(LongHorizon* planner, const std::vector<std::string>& race_gates)
    : planner_(planner) {
  for (size_t i = 0; i < race_gates.size(); ++i) slots_[race_gates[i]].push_back(static_cast<int>(i));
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
  if (gates_pending_) {
    gates_pending_ = false;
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
