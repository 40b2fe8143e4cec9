#include "planning/short_horizon.h"

#include <algorithm>
#include <cmath>

#include "planning/yaw.h"

namespace dr {

void ShortHorizonPlanner::reset() {
  have_tc_ = false;
  last_ = Trajectory();
}

double ShortHorizonPlanner::closestTime(const Trajectory& tr, const Eigen::Vector3d& p, double lo, double hi) const {
  const double step = params_.short_horizon.search_step;
  double best = lo, bd = (tr.position(lo) - p).squaredNorm();
  for (double t = lo + step; t < hi + 0.5 * step; t += step) {
    const double tt = std::min(t, hi);
    const double d = (tr.position(tt) - p).squaredNorm();
    if (d < bd) {
      bd = d;
      best = tt;
    }
  }
  // Golden-section refinement within one step either side.
  double a = std::max(lo, best - step), b = std::min(hi, best + step);
  const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - gr * (b - a), d = a + gr * (b - a);
  double fc = (tr.position(c) - p).squaredNorm(), fd = (tr.position(d) - p).squaredNorm();
  for (int k = 0; k < 30; ++k) {
    if (fc < fd) {
      b = d; d = c; fd = fc; c = b - gr * (b - a); fc = (tr.position(c) - p).squaredNorm();
    } else {
      a = c; c = d; fc = fd; d = a + gr * (b - a); fd = (tr.position(d) - p).squaredNorm();
    }
  }
  const double tm = 0.5 * (a + b);
  return (tr.position(tm) - p).squaredNorm() < bd ? tm : best;
}

bool ShortHorizonPlanner::update(const Trajectory& lt, const VehicleState& state, Trajectory* out) {
  if (lt.empty() || !isValid(state) || !state.a.allFinite()) return false;
  const ShortHorizonParams& sp = params_.short_horizon;
  const double t0 = lt.t0(), tend = lt.endTime();
  if (!have_tc_ || lt.id() != long_id_) {  // new long trajectory: restart the search (6.3.2)
    t_c_ = std::clamp(state.t, t0, tend);
    long_id_ = lt.id();
    have_tc_ = true;
  }
  const double guess = t_c_;
  // Start state: the drone's p, v, a (thesis 6.3), or, while the drone is within max_deviation of it, the last
  // short horizon's p, v, a, j at state.t (the plan stays continuous and the feedback is left to the controller).
  const bool have_last = !last_.empty() && state.t >= last_.t0() && state.t <= last_.endTime();
  MinSnapSpline::State start, end;
  if (have_last && sp.max_deviation > 0 && (last_.position(state.t) - state.p).norm() <= sp.max_deviation) {
    for (int k = 0; k < 4; ++k) start.col(k) = last_.derivative(state.t, k);
  } else {
    const Eigen::Vector3d j0 = have_last ? last_.derivative(state.t, 3) : lt.derivative(guess, 3);
    start << state.p, state.v, state.a, j0;
  }
  const Eigen::Vector3d p_start = start.col(0);
  const double lo = std::max(t0, guess - sp.search_window), hi = std::min(tend, guess + sp.search_window);
  t_c_ = closestTime(lt, p_start, lo, hi);

  // Horizon [t_c, t_c + span] sampled every t_d (clipped at the long trajectory's end).
  const double span = std::max(std::min(sp.horizon, tend - t_c_), sp.sample_interval);
  const int M = std::max(1, static_cast<int>(std::lround(span / sp.sample_interval)));
  const double dt = span / M;
  Eigen::Matrix3Xd points(3, M - 1);
  for (int k = 1; k < M; ++k) points.col(k - 1) = lt.position(t_c_ + k * dt);
  // Merge: the start is off the long trajectory by e (position) and e_v (velocity); the waypoints carry that
  // offset, fading to zero over merge_time along a cubic Hermite h00(x) e + h10(x) merge_time e_v (x = time /
  // merge_time), so the spline need not be back on the long trajectory one sample interval later.
  const double tm = sp.merge_time;
  if (tm > 0.0) {
    const Eigen::Vector3d e = p_start - lt.position(t_c_), e_v = start.col(1) - lt.derivative(t_c_, 1);
    for (int k = 1; k < M && k * dt < tm; ++k) {
      const double x = k * dt / tm;
      points.col(k - 1) += (2 * x - 3) * x * x * e + ((x - 2) * x + 1) * x * tm * e_v + e;
    }
  }
  const double te = std::min(t_c_ + span, tend);
  end << lt.derivative(te, 0), lt.derivative(te, 1), lt.derivative(te, 2), lt.derivative(te, 3);
  Trajectory tr;
  if (!spline_.solve(start, end, points, Eigen::VectorXd::Constant(M, dt), &tr, state.t)) return false;
  YawGuide guide;
  if (params_.yaw.gaze != YawParams::Gaze::None) {  // the long plan's heading (gaze at its gates)
    guide.follow = &lt;
    guide.follow_t = t_c_;
  }
  assignYawFromVelocity(&tr, have_last ? last_.yaw(state.t) : yawOf(state.q), params_.yaw, guide);
  last_ = tr;
  *out = std::move(tr);
  return true;
}

}  // namespace dr
