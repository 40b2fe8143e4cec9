#include "planning/time_allocation.h"

#include <algorithm>
#include <cmath>

namespace dr {

namespace {

const Eigen::Vector3d kG(0.0, 0.0, kGravity);

struct SampleValues {
  Eigen::Vector3d a;  // drag-corrected: the thrust's share of the acceleration
  double speed, accel, thrust, rate;
};
// With drag c (a_drag = -c |v| v) the thrust must supply a + c |v| v + g z; a below is that drag-corrected
// acceleration (it scales with time like a: v / alpha, so |v| v / alpha^2), j its rate.
SampleValues sampleAt(const Trajectory& tr, int piece, double s, double drag) {
  const Eigen::Vector3d v = tr.pieceDerivative(piece, s, 1);
  const double vn = v.norm();
  Eigen::Vector3d a = tr.pieceDerivative(piece, s, 2), j = tr.pieceDerivative(piece, s, 3);
  const double accel = a.norm();
  if (drag > 0.0 && vn > 1e-9) {
    j += drag * (vn * a + v * (v.dot(a) / vn));
    a += drag * vn * v;
  }
  const Eigen::Vector3d f = a + kG;
  const double fn = f.norm();
  const Eigen::Vector3d b = f / fn;
  // |d/dt (f/|f|)|: roll/pitch rate of the flat outputs (0 where |f| ~ 0).
  const double rate = fn > 1e-9 ? (j - j.dot(b) * b).norm() / fn : 0.0;
  return {a, vn, accel, fn, rate};
}

// The smallest time scale alpha (a -> a / alpha^2) that brings a + g z within the thrust limit flim and
// within tilt_max of world z: both exact for one sample (a quadratic, and a linear condition, in 1/alpha^2).
double thrustTiltRatio(const Eigen::Vector3d& a, double flim, double tilt_max) {
  const double g = kGravity, aa = a.squaredNorm();
  double r = 0.0;
  if ((a + kG).norm() > flim && aa > 0.0) {  // |u a + g z| = flim, u = 1 / alpha^2
    const double disc = a.z() * a.z() * g * g - aa * (g * g - flim * flim);
    const double u = (-a.z() * g + std::sqrt(std::max(0.0, disc))) / aa;
    r = std::max(r, u > 0.0 ? 1.0 / std::sqrt(u) : 1e3);
  }
  if (tilt_max < M_PI / 2) {  // u |a_xy| <= tan(tilt) (u a_z + g); 90 deg and more: not limited
    const double need = a.head<2>().norm() / std::tan(tilt_max) - a.z();
    if (need > 0.0) r = std::max(r, std::sqrt(need / g));
  }
  return r;
}

// Per-piece worst violation ratio for (1): max(|v|/v_lim, sqrt(|a|/a_lim)); with lim (all_limits) also
// the thrust and tilt (thrustTiltRatio) and the body rate (rate / w_lim: about 1/alpha).
// vtail: a speed limit on the second half of the piece (the approach to its end waypoint).
double pieceRatio(const Trajectory& tr, int piece, int K, double vlim, double alim, const DynamicLimits* lim,
                  double vtail, double drag) {
  double r = 0.0;
  const double T = tr.durations()[piece];
  for (int k = 0; k <= K; ++k) {
    const SampleValues sv = sampleAt(tr, piece, T * k / K, drag);
    r = std::max({r, sv.speed / (2 * k >= K ? std::min(vlim, vtail) : vlim), std::sqrt(sv.accel / alim)});
    if (lim)
      r = std::max({r, thrustTiltRatio(sv.a, lim->thrust_accel_max, lim->tilt_max_deg * M_PI / 180.0),
                    sv.rate / lim->roll_pitch_rate_max});
  }
  return r;
}

}  // namespace

DynamicLimits boundaryLimits(const DynamicLimits& l, const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                             double margin) {
  DynamicLimits b = l;
  b.v_max = std::max({l.v_max, v0.norm(), v1.norm()});
  for (const Eigen::Vector3d& vb : {v0, v1}) {
    const Eigen::Vector3d f = l.drag_coefficient * vb.norm() * vb + kG;
    b.thrust_accel_max = std::max(b.thrust_accel_max, 1.05 * f.norm() / margin);
    if (b.tilt_max_deg < 90.0)
      b.tilt_max_deg = std::max(b.tilt_max_deg, 1.05 * std::atan2(f.head<2>().norm(), f.z()) * 180.0 / M_PI / margin);
  }
  return b;
}

bool LimitReport::speedAccelWithin(const DynamicLimits& l, double tol) const {
  return max_speed <= l.v_max * (1 + tol) && max_accel <= l.a_max * (1 + tol);
}

bool LimitReport::notWorseThan(const LimitReport& o, const DynamicLimits& l, bool all, double tol) const {
  auto ok = [&](double mine, double theirs, double lim) { return mine <= std::max(lim, theirs) * (1 + tol); };
  return ok(max_speed, o.max_speed, l.v_max) && ok(max_accel, o.max_accel, l.a_max) &&
         (!all || (ok(max_thrust_accel, o.max_thrust_accel, l.thrust_accel_max) &&
                   ok(max_body_rate, o.max_body_rate, l.roll_pitch_rate_max) &&
                   (l.tilt_max_deg >= 90.0 || ok(max_tilt_deg, o.max_tilt_deg, l.tilt_max_deg))));
}

bool LimitReport::allWithin(const DynamicLimits& l, double tol) const {
  return speedAccelWithin(l, tol) && max_thrust_accel <= l.thrust_accel_max * (1 + tol) &&
         min_thrust_accel >= l.thrust_accel_min * (1 - tol) && max_body_rate <= l.roll_pitch_rate_max * (1 + tol) &&
         (l.tilt_max_deg >= 90.0 || max_tilt_deg <= l.tilt_max_deg * (1 + tol));
}

LimitReport evaluateLimits(const Trajectory& tr, int K, double drag, int pieces) {
  LimitReport r;
  for (int i = 0; i < (pieces >= 0 ? std::min(pieces, tr.pieces()) : tr.pieces()); ++i) {
    const double T = tr.durations()[i];
    for (int k = 0; k <= K; ++k) {
      const SampleValues sv = sampleAt(tr, i, T * k / K, drag);
      r.max_speed = std::max(r.max_speed, sv.speed);
      r.max_accel = std::max(r.max_accel, sv.accel);
      r.min_thrust_accel = std::min(r.min_thrust_accel, sv.thrust);
      r.max_thrust_accel = std::max(r.max_thrust_accel, sv.thrust);
      r.max_body_rate = std::max(r.max_body_rate, sv.rate);
      const Eigen::Vector3d f = sv.a + kG;
      r.max_tilt_deg = std::max(r.max_tilt_deg, std::atan2(f.head<2>().norm(), f.z()) * 180.0 / M_PI);
    }
  }
  return r;
}

template <int S>
AllocationResult TimeAllocator<S>::thesis(const State& start, const State& end, const Eigen::Matrix3Xd& points,
                                          Trajectory* out, double t0, Eigen::VectorXd* durations_out,
                                          const Eigen::VectorXd* piece_vmax, double first_duration) {
  AllocationResult res;
  const int N = static_cast<int>(points.cols()) + 1;
  if (N > MinDerivativeSpline<S>::kMaxPieces) {
    res.error = std::to_string(N) + " pieces: more than the spline's limit of " +
                std::to_string(MinDerivativeSpline<S>::kMaxPieces);
    return res;
  }
  if (piece_vmax && (piece_vmax->size() != N || !(piece_vmax->array() > 0.0).all())) {
    res.error = "piece speed limits: " + std::to_string(piece_vmax->size()) + " values for " + std::to_string(N) +
                " pieces, or not positive";
    return res;
  }
  Eigen::VectorXd d(N), T(N), alpha = Eigen::VectorXd::Ones(N);
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d a = i == 0 ? Eigen::Vector3d(start.col(0)) : Eigen::Vector3d(points.col(i - 1));
    const Eigen::Vector3d b = i == N - 1 ? Eigen::Vector3d(end.col(0)) : Eigen::Vector3d(points.col(i));
    d[i] = (b - a).norm();  // eq. 5.14: straight-line length of piece i
  }
  // Boundary values beyond a limit cannot be fixed by time: judge against the larger of the limit and them (a
  // free end has none).
  State endb = end;
  if (MinDerivativeSpline<S>::freeEnd(end)) endb.rightCols(S - 1).setZero();
  const DynamicLimits blim = boundaryLimits(limits_, start.col(1), endb.col(1));
  const double vlim = blim.v_max;
  const double alim = S > 2 ? std::max({limits_.a_max, start.col(2).norm(), endb.col(2).norm()}) : limits_.a_max;
  const DynamicLimits* lim = params_.all_limits ? &blim : nullptr;
  // Two ways to raise alpha (eq. 5.15): per piece (the thesis's: the violating pieces by their ratio; it can diverge
  // on minimum-snap splines), and uniformly (every alpha by the worst ratio: speed scales with 1/alpha, acceleration
  // with 1/alpha^2, so it always converges); the feasible result with the shorter total time is kept.
  auto vtail = [&](int i) { return piece_vmax ? (*piece_vmax)[i] : 1e300; };  // the approach to an unseen gate
  Trajectory best, tr;
  bool best_ok = false;
  std::string refused;
  for (int mode = 0; mode < 2; ++mode) {
    alpha.setOnes();
    bool ok = false;
    for (int it = 0; it < params_.max_iterations && !ok; ++it) {
      for (int i = 0; i < N; ++i)  // eq. 5.13: T_i = alpha_i d_i / v_m
        T[i] = alpha[i] * std::max(d[i] / params_.nominal_speed, params_.min_piece_duration);
      if (first_duration > 0.0) T[0] = first_duration;
      if (!spline_.solve(start, end, points, T, &tr, t0)) {
        refused = "spline solve refused the durations or waypoints (outside its limits or not finite)";
        res.error = refused;
        if (!res.solved) return res;  // the waypoints themselves: nothing to allocate
        break;                        // this mode diverged (durations beyond the spline's limits)
      }
      res.solved = true;
      ++res.iterations;
      ok = true;
      double rmax = 0.0;
      Eigen::VectorXd grow_next = Eigen::VectorXd::Ones(N);
      for (int i = 0; i < N; ++i) {
        const double r = pieceRatio(tr, i, params_.samples_per_piece, vlim, alim,
                                    lim, vtail(i), limits_.drag_coefficient);
        if (i == 0 && first_duration > 0.0) continue;  // fixed: not judged
        rmax = std::max(rmax, r);
        if (r > 1.0) {
          ok = false;
          if (mode == 0) alpha[i] *= std::clamp(r, params_.alpha_growth, 2.0);
          // A piece over its speed cap (into a gate not yet seen) shares the gate's speed with the piece after
          // it: lengthening it alone cannot slow a junction the next, shorter piece sets.
          if (mode == 0 && piece_vmax && (*piece_vmax)[i] < 1e299 && i + 1 < N && (*piece_vmax)[i + 1] >= 1e299)
            grow_next[i + 1] = std::max(grow_next[i + 1], std::clamp(r, params_.alpha_growth, 2.0));
        }
      }
      if (!ok && mode == 0) alpha = alpha.cwiseProduct(grow_next);
      if (!ok && mode == 1) alpha *= std::clamp(rmax, params_.alpha_growth, 2.0);
    }
    if ((ok && (!best_ok || tr.duration() < best.duration())) || (!best_ok && mode == 1)) {
      best = tr;
      best_ok = ok;
    }
  }
  // Coordinate descent: shorten one piece at a time while every piece stays within the limits.
  if (best_ok && params_.tighten_passes > 0) {
    Eigen::VectorXd Tb = Eigen::Map<const Eigen::VectorXd>(best.durations().data(), N);
    auto feasible = [&](const Trajectory& c) {
      for (int i = (first_duration > 0.0 ? 1 : 0); i < N; ++i)
        if (pieceRatio(c, i, params_.samples_per_piece, vlim, alim, lim, vtail(i), limits_.drag_coefficient) > 1.0)
          return false;
      return true;
    };
    for (int pass = 0; pass < params_.tighten_passes; ++pass) {
      bool improved = false;
      for (int i = (first_duration > 0.0 ? 1 : 0); i < N; ++i) {
        // A piece into a gate not yet seen keeps its time (the camera's time to find the gate); the piece
        // before it is tightened while the cap on the capped piece's second half holds (feasible()).
        if (piece_vmax && (*piece_vmax)[i] < 1e299) continue;
        Eigen::VectorXd Tc = Tb;
        Tc[i] = std::max(Tb[i] * params_.tighten_step, params_.min_piece_duration);
        if (Tc[i] >= Tb[i]) continue;
        if (!spline_.solve(start, end, points, Tc, &tr, t0) || !feasible(tr)) continue;
        Tb = Tc;
        best = tr;
        improved = true;
      }
      if (!improved) break;
    }
  }
  res.within_limits = best_ok;
  res.error = best_ok ? "" : refused;
  *out = std::move(best);
  res.total_time = out->duration();
  if (durations_out) *durations_out = Eigen::Map<const Eigen::VectorXd>(out->durations().data(), N);
  return res;
}

template class TimeAllocator<2>;
template class TimeAllocator<4>;

}  // namespace dr
