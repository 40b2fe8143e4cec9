#include "planning/min_time.h"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace dr {

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const Eigen::Vector3d kGz(0.0, 0.0, kGravity);

// h(z) = max(0, z)^3 and h'(z).
inline double hinge(double z) { return z > 0.0 ? z * z * z : 0.0; }
inline double dhinge(double z) { return z > 0.0 ? 3.0 * z * z : 0.0; }

// The optimiser's view of the allocator (Ceres owns this adapter, not the allocator).
class Objective : public ceres::FirstOrderFunction {
 public:
  explicit Objective(MinTimeAllocator* a) : a_(a), x_(a->numVariables()), g_(a->numVariables()) {}
  int NumParameters() const override { return static_cast<int>(x_.size()); }
  bool Evaluate(const double* x, double* cost, double* grad) const override {
    x_ = Eigen::Map<const Eigen::VectorXd>(x, x_.size());
    *cost = a_->valueOf(x_, grad ? &g_ : nullptr);
    ++evaluations;
    if (!std::isfinite(*cost) || (grad && !g_.allFinite())) return false;
    if (grad) Eigen::Map<Eigen::VectorXd>(grad, g_.size()) = g_;
    return true;
  }
  mutable int evaluations = 0;

 private:
  MinTimeAllocator* a_;
  mutable Eigen::VectorXd x_, g_;
};

}  // namespace

std::string MinTimeAllocator::setProblem(const State& start, const State& end, const Eigen::Matrix3Xd& points,
                                         const std::vector<CrossingGroup>& groups) {
  const DynamicLimits& l = limits_;
  const MinTimeParams& p = params_;
  if (!(l.v_max > 0 && l.a_max > 0 && l.thrust_accel_min >= 0 && l.thrust_accel_max > l.thrust_accel_min &&
        l.roll_pitch_rate_max > 0 && l.tilt_max_deg > 0 && l.drag_coefficient >= 0))
    return "limits: v_max, a_max, thrust_accel_max > thrust_accel_min >= 0, roll_pitch_rate_max and tilt_max_deg must be "
           "positive, drag_coefficient not negative";
  if (!(p.samples_per_piece >= 1 && p.samples_per_piece <= 1000 && p.margin > 0 && p.margin <= 1 &&
        p.effort_weight >= 0 && p.penalty_weight >= 0 && p.min_duration >= MinAccelerationSpline::kMinDuration &&
        p.max_iterations >= 0 && p.max_seconds > 0 && p.check_samples >= 1 && p.init_speed_ratio > 0 &&
        std::isfinite(p.floor_z) && std::isfinite(p.effort_weight) && std::isfinite(p.penalty_weight)))
    return "min-time parameters out of range (samples_per_piece 1..1000, margin (0, 1], weights >= 0, "
           "min_duration >= 1e-3 s, max_seconds > 0)";
  const int N = static_cast<int>(points.cols()) + 1;
  if (N > MinAccelerationSpline::kMaxPieces) return std::to_string(N) + " pieces: more than the spline's limit";
  auto bounded = [](const auto& m) {
    return m.allFinite() && (m.size() == 0 || m.cwiseAbs().maxCoeff() <= MinAccelerationSpline::kMaxValue);
  };
  free_end_ = MinAccelerationSpline::freeEnd(end);
  if (!bounded(start) || !bounded(end.col(0)) || (!free_end_ && !bounded(end)))
    return "start or end state not finite (or beyond 1e9)";
  if (!bounded(points)) return "a waypoint is not finite (or beyond 1e9)";
  for (size_t g = 0; g < groups.size(); ++g) {
    const CrossingGroup& c = groups[g];
    if (c.points.empty()) return "crossing group " + std::to_string(g) + " has no waypoint";
    for (int i : c.points)
      if (i < 0 || i >= N - 1) return "crossing group " + std::to_string(g) + ": waypoint index out of range";
    if (!c.axes.allFinite() || !c.lo.allFinite() || !c.hi.allFinite() || (c.lo.array() > 0.0).any() ||
        (c.hi.array() < 0.0).any())
      return "crossing group " + std::to_string(g) + ": axes or bounds not finite, or lo > 0 or hi < 0";
  }
  n_ = N;
  start_ = start;
  end_ = end;
  if (free_end_) end_.col(1).setZero();  // the boundary's speed below raises no limit
  centres_ = points;
  groups_ = groups;
  // Thresholds at margin * limit, the limits raised (as the thesis allocation) to what the boundary imposes.
  const double m = p.margin;
  const DynamicLimits bl = boundaryLimits(l, start.col(1), end_.col(1), m);
  vl_ = m * bl.v_max;
  tail_vl_ = Eigen::VectorXd::Constant(N, vl_);
  held_.assign(N, false);
  al_ = m * l.a_max;
  fmax_ = m * bl.thrust_accel_max;
  fmin_ = l.thrust_accel_min / m;
  cos_tilt_ = bl.tilt_max_deg < 90.0 ? std::cos(m * bl.tilt_max_deg * M_PI / 180.0) : -2.0;
  const double gate_deg = l.tilt_gate_deg + (bl.tilt_max_deg - l.tilt_max_deg);
  cos_tilt_gate_ = l.tilt_gate_deg > 0.0 && l.tilt_gate_distance > 0.0 && gate_deg < 90.0
                       ? std::max(cos_tilt_, std::cos(m * gate_deg * M_PI / 180.0))
                       : cos_tilt_;
  tilt_gate_distance_ = l.tilt_gate_distance;
  wl_ = m * l.roll_pitch_rate_max;
  for (Eigen::Matrix3Xd* b : {&pos_, &vel_, &mu_, &gpos_, &gvel_}) b->resize(3, N + 1);
  piv_.resize(N + 1);
  low_.resize(N + 1);
  coef_.resize(N);
  gcoef_.resize(N);
  gT_.resize(N);
  return "";
}

// A(T) over the unknown joints j = 1..J (R_j = dE/dv_j = A v - b; J = N - 1, or N with a free end):
//   A_jj = 8 / T_{j-1} + 8 / T_j (no T_N),   A_{j,j+1} = 4 / T_j.   LDL^T: piv_ (D), low_ (L's sub-diagonal).
void MinTimeAllocator::factor(const Eigen::VectorXd& T) {
  for (int j = 1; j <= lastUnknown(); ++j) {
    double d = 8.0 / T[j - 1] + (j < n_ ? 8.0 / T[j] : 0.0);
    if (j > 1) {
      low_[j] = (4.0 / T[j - 1]) / piv_[j - 1];
      d -= low_[j] * (4.0 / T[j - 1]);
    }
    piv_[j] = d;
  }
}

void MinTimeAllocator::solveFactored(const Eigen::VectorXd& T, Eigen::Matrix3Xd* r) const {
  const int J = lastUnknown();
  if (J < 1) return;
  for (int j = 2; j <= J; ++j) r->col(j) -= low_[j] * r->col(j - 1);
  r->col(J) /= piv_[J];
  for (int j = J - 1; j >= 1; --j) r->col(j) = (r->col(j) - (4.0 / T[j]) * r->col(j + 1)) / piv_[j];
}

double MinTimeAllocator::value(const Eigen::VectorXd& T, const Eigen::Matrix3Xd& P, Eigen::VectorXd* gT_out,
                               Eigen::Matrix3Xd* gP_out) {
  const int N = n_;
  if (N < 1 || T.size() != N || P.cols() != N - 1 || !P.allFinite() ||
      !(T.array() > 0.0 && T.array() <= MinAccelerationSpline::kMaxDuration).all())
    return kNaN;
  const bool grad = gT_out || gP_out;
  const MinTimeParams& pr = params_;
  const double we = pr.effort_weight, wp = pr.penalty_weight, c = limits_.drag_coefficient;

  // Joint positions and velocities: the inner velocities solve A v = b (the spline's C2 condition).
  pos_.col(0) = start_.col(0);
  if (N > 1) pos_.middleCols(1, N - 1) = P;
  pos_.col(N) = end_.col(0);
  vel_.col(0) = start_.col(1);
  vel_.col(N) = end_.col(1);
  factor(T);
  for (int j = 1; j <= lastUnknown(); ++j) {
    const double a = T[j - 1];
    vel_.col(j) = 12.0 * (pos_.col(j) - pos_.col(j - 1)) / (a * a);
    if (j < N) vel_.col(j) += 12.0 * (pos_.col(j + 1) - pos_.col(j)) / (T[j] * T[j]);
    if (j == 1) vel_.col(j) -= 4.0 / a * vel_.col(0);
    if (j == N - 1 && !free_end_) vel_.col(j) -= 4.0 / T[j] * vel_.col(N);
  }
  solveFactored(T, &vel_);

  terms_ = MinTimeTerms();
  gT_.setZero();
  gpos_.setZero();
  gvel_.setZero();
  double E = 0.0, Pen = 0.0;
  const int K = pr.samples_per_piece;
  for (int i = 0; i < N; ++i) {
    const double Ti = T[i], iT = 1.0 / Ti, iT2 = iT * iT, iT3 = iT2 * iT;
    const Eigen::Vector3d dp = pos_.col(i + 1) - pos_.col(i), v0 = vel_.col(i), v1 = vel_.col(i + 1);
    // Hermite form: p(t) = c0 + c1 t + c2 t^2 + c3 t^3.
    Eigen::Matrix<double, 4, 3>& C = coef_[i];
    C.row(0) = pos_.col(i).transpose();
    C.row(1) = v0.transpose();
    C.row(2) = (3.0 * dp * iT2 - (2.0 * v0 + v1) * iT).transpose();
    C.row(3) = (-2.0 * dp * iT3 + (v0 + v1) * iT2).transpose();
    // E_i = 4/T (v0^2 + v0.v1 + v1^2) - 12/T^2 dp.(v0 + v1) + 12/T^3 |dp|^2 and its partials at fixed v.
    const double vv = v0.squaredNorm() + v0.dot(v1) + v1.squaredNorm(), ds = dp.dot(v0 + v1), dd = dp.squaredNorm();
    E += 4.0 * iT * vv - 12.0 * iT2 * ds + 12.0 * iT3 * dd;
    if (grad) {
      gT_[i] += we * (-4.0 * iT2 * vv + 24.0 * iT3 * ds - 36.0 * iT3 * iT * dd);
      const Eigen::Vector3d gdp = we * (-12.0 * iT2 * (v0 + v1) + 24.0 * iT3 * dp);
      gpos_.col(i + 1) += gdp;
      gpos_.col(i) -= gdp;
    }

    // Penalties on K + 1 samples, each weighted by T / K (a time integral, independent of K).
    Eigen::Matrix<double, 4, 3>& G = gcoef_[i];
    G.setZero();
    const double w = Ti / K, pen_before = Pen;
    const Eigen::Vector3d c1 = C.row(1).transpose(), c2 = C.row(2).transpose(), c3 = C.row(3).transpose();
    for (int k = 0; k <= K; ++k) {
      const double r = static_cast<double>(k) / K, t = r * Ti;
      const Eigen::Vector3d p = C.row(0).transpose() + t * (c1 + t * (c2 + t * c3));
      const Eigen::Vector3d v = c1 + t * (2.0 * c2 + 3.0 * t * c3);
      const Eigen::Vector3d a = 2.0 * c2 + 6.0 * t * c3;
      const Eigen::Vector3d j = 6.0 * c3;
      Eigen::Vector3d gp = Eigen::Vector3d::Zero(), gv = gp, ga = gp, gf = gp, gjf = gp;
      double pen = 0.0;
      auto add = [&](int bit, double z) {  // records h(z) of a term, returns h'(z)
        const double h = hinge(z);
        terms_.penalty[bit] += w * h;
        pen += h;
        return dhinge(z);
      };
      auto above = [&](int bit, const Eigen::Vector3d& x, double l, Eigen::Vector3d* g) {  // |x| > l
        const double z = x.squaredNorm() / (l * l) - 1.0;
        if (z > 0) *g += add(bit, z) * 2.0 / (l * l) * x;
      };
      if (pr.terms & MinTimeParams::kSpeed) above(0, v, 2 * k >= K ? tail_vl_[i] : vl_, &gv);
      if (pr.terms & MinTimeParams::kAccel) above(1, a, al_, &ga);
      // f = a + c |v| v + g z, j_f = j + D a with D = c (|v| I + v v^T / |v|) = d(c |v| v)/dv (symmetric).
      const double s = v.norm();
      const bool drag = c > 0.0 && s > 1e-9;
      auto Dx = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d {  // D x without forming D
        return drag ? Eigen::Vector3d(c * (s * x + v * (v.dot(x) / s))) : Eigen::Vector3d::Zero();
      };
      const Eigen::Vector3d f = a + (drag ? Eigen::Vector3d(c * s * v) : Eigen::Vector3d::Zero()) + kGz;
      const Eigen::Vector3d jf = j + Dx(a);
      const double ff = f.squaredNorm(), fn = std::sqrt(ff);
      if (pr.terms & MinTimeParams::kThrustMax) above(2, f, fmax_, &gf);
      if ((pr.terms & MinTimeParams::kThrustMin) && fmin_ > 0.0) {
        const double z = 1.0 - ff / (fmin_ * fmin_);
        if (z > 0) gf -= add(3, z) * 2.0 / (fmin_ * fmin_) * f;
      }
      if ((pr.terms & MinTimeParams::kTilt) && cos_tilt_ > -1.0 && fn > 1e-9) {
        const bool near_waypoint = cos_tilt_gate_ > cos_tilt_ && ((p - pos_.col(i)).norm() < tilt_gate_distance_ ||
                                                                  (p - pos_.col(i + 1)).norm() < tilt_gate_distance_);
        // cos of the tilt below cos of its limit (the threshold's step at the distance has no gradient)
        const double z = (near_waypoint ? cos_tilt_gate_ : cos_tilt_) - f.z() / fn;
        if (z > 0) gf -= add(4, z) * (Eigen::Vector3d::UnitZ() / fn - f.z() / (ff * fn) * f);
      }
      if ((pr.terms & MinTimeParams::kRate) && fn > 1e-9) {
        // w^2 = (|j_f|^2 |f|^2 - (j_f.f)^2) / |f|^4, the squared rate of f / |f|.
        const double jj = jf.squaredNorm(), jd = jf.dot(f), num = jj * ff - jd * jd, w2 = num / (ff * ff);
        const double z = w2 / (wl_ * wl_) - 1.0;
        if (z > 0) {
          const double e = add(5, z) / (wl_ * wl_);
          gjf += e * (2.0 * ff * jf - 2.0 * jd * f) / (ff * ff);
          gf += e * ((2.0 * jj * f - 2.0 * jd * jf) / (ff * ff) - 4.0 * num / (ff * ff * ff) * f);
        }
      }
      if (pr.terms & MinTimeParams::kFloor) {
        const double z = pr.floor_z - p.z();
        if (z > 0) gp.z() -= add(6, z);
      }
      Pen += w * pen;
      if (!grad || pen == 0.0) continue;
      // Back to v, a, j: f depends on a (I) and v (D); j_f on j (I), a (D) and v (dj_f/dv below).
      ga += gf + Dx(gjf);
      gv += Dx(gf);
      if (drag) {  // (dj_f/dv)^T g, dj_f/dv = c/s (a v^T + (v.a) I + v a^T - (v.a) v v^T / s^2)
        const double va = v.dot(a);
        gv += c / s * (v * a.dot(gjf) + va * gjf + a * v.dot(gjf) - va * v.dot(gjf) / (s * s) * v);
      }
      // Through the coefficients: dp/dc_k = t^k, dv/dc_k = k t^(k-1), da/dc_k = k (k-1) t^(k-2), dj/dc_3 = 6.
      G.row(0) += w * gp.transpose();
      G.row(1) += w * (gp * t + gv).transpose();
      G.row(2) += w * (gp * t * t + 2.0 * t * gv + 2.0 * ga).transpose();
      G.row(3) += w * (gp * t * t * t + 3.0 * t * t * gv + 6.0 * t * ga + 6.0 * gjf).transpose();
      // Through the sample time t = r T (the snap of a cubic is zero) and the weight T / K.
      gT_[i] += wp * (w * r * (gp.dot(v) + gv.dot(a) + ga.dot(j)));
    }
    // The weight T / K: d/dT (T / K sum h) = (1 / K) sum h.
    if (grad) gT_[i] += wp * (Pen - pen_before) / Ti;
  }
  const double J = T.sum() + we * E + wp * Pen;
  terms_.time = T.sum();
  terms_.effort = E;
  if (!grad) return J;

  for (int i = 0; i < N; ++i) {
    const double Ti = T[i], iT = 1.0 / Ti, iT2 = iT * iT, iT3 = iT2 * iT, iT4 = iT3 * iT;
    const Eigen::Vector3d dp = pos_.col(i + 1) - pos_.col(i), v0 = vel_.col(i), v1 = vel_.col(i + 1);
    const Eigen::Matrix<double, 4, 3>& G = gcoef_[i];
    const Eigen::Vector3d G0 = G.row(0).transpose(), G1 = G.row(1).transpose(), G2 = G.row(2).transpose(),
                          G3 = G.row(3).transpose();
    // c0 = p0, c1 = v0, c2 = 3 dp / T^2 - (2 v0 + v1) / T, c3 = -2 dp / T^3 + (v0 + v1) / T^2.
    const Eigen::Vector3d gdp = wp * (3.0 * iT2 * G2 - 2.0 * iT3 * G3);
    gpos_.col(i) += wp * G0 - gdp;
    gpos_.col(i + 1) += gdp;
    gvel_.col(i) += wp * (G1 - 2.0 * iT * G2 + iT2 * G3);
    gvel_.col(i + 1) += wp * (-iT * G2 + iT2 * G3);
    gT_[i] += wp * (G2.dot(-6.0 * iT3 * dp + (2.0 * v0 + v1) * iT2) + G3.dot(6.0 * iT4 * dp - 2.0 * iT3 * (v0 + v1)));
  }
  // Adjoint: A mu = dP/dv at the unknown joints (the fixed boundary velocities have none).
  mu_.setZero();
  if (lastUnknown() >= 1) mu_.middleCols(1, lastUnknown()) = gvel_.middleCols(1, lastUnknown());
  solveFactored(T, &mu_);
  mu_.col(0).setZero();
  if (!free_end_) mu_.col(N).setZero();
  // d/dtheta -= mu^T dR/dtheta, R_j = sum of the pieces' g0 = dE_i/dv0 (at j = i) and g1 = dE_i/dv1 (j = i + 1):
  //   g0 = 4/T (2 v0 + v1) - 12/T^2 dp,   g1 = 4/T (v0 + 2 v1) - 12/T^2 dp.
  for (int i = 0; i < N; ++i) {
    const double Ti = T[i], iT2 = 1.0 / (Ti * Ti), iT3 = iT2 / Ti;
    const Eigen::Vector3d dp = pos_.col(i + 1) - pos_.col(i), v0 = vel_.col(i), v1 = vel_.col(i + 1);
    const Eigen::Vector3d m0 = mu_.col(i), m1 = mu_.col(i + 1);
    gT_[i] -= m0.dot(-4.0 * iT2 * (2.0 * v0 + v1) + 24.0 * iT3 * dp) + m1.dot(-4.0 * iT2 * (v0 + 2.0 * v1) + 24.0 * iT3 * dp);
    const Eigen::Vector3d gdp = -12.0 * iT2 * (m0 + m1);
    gpos_.col(i + 1) -= gdp;
    gpos_.col(i) += gdp;
    gT_[i] += 1.0;
  }
  if (gT_out) *gT_out = gT_;
  if (gP_out) *gP_out = N > 1 ? Eigen::Matrix3Xd(gpos_.middleCols(1, N - 1)) : Eigen::Matrix3Xd(3, 0);
  return J;
}

Eigen::VectorXd MinTimeAllocator::encode(const Eigen::VectorXd& T, const Eigen::Matrix2Xd& off) const {
  const int G = static_cast<int>(groups_.size());
  Eigen::VectorXd x(numVariables());
  for (int i = 0; i < n_; ++i) x[i] = std::log(std::max(T[i] - params_.min_duration, 1e-6));
  for (int g = 0; g < G; ++g)
    for (int d = 0; d < 2; ++d) {
      const double lo = groups_[g].lo[d], hi = groups_[g].hi[d], mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
      const double y = off.cols() == G ? off(d, g) : 0.0;
      x[n_ + 2 * g + d] = (half > 0.0 ? std::asin(std::clamp((y - mid) / half, -0.999, 0.999)) : 0.0);
    }
  return x;
}

void MinTimeAllocator::decode(const Eigen::VectorXd& x, Eigen::VectorXd* T, Eigen::Matrix3Xd* P,
                              Eigen::Matrix2Xd* off) const {
  const int G = static_cast<int>(groups_.size());
  T->resize(n_);
  for (int i = 0; i < n_; ++i) (*T)[i] = params_.min_duration + std::exp(x[i]);
  *P = centres_;
  Eigen::Matrix2Xd o(2, G);
  for (int g = 0; g < G; ++g) {
    for (int d = 0; d < 2; ++d) {
      const double lo = groups_[g].lo[d], hi = groups_[g].hi[d];
      o(d, g) = 0.5 * (lo + hi) + 0.5 * (hi - lo) * std::sin(x[n_ + 2 * g + d]);
    }
    for (int i : groups_[g].points) P->col(i) += groups_[g].axes * o.col(g);
  }
  if (off) *off = o;
}

double MinTimeAllocator::valueOf(const Eigen::VectorXd& x, Eigen::VectorXd* grad) {
  if (x.size() != numVariables() || !x.allFinite()) return kNaN;
  Eigen::VectorXd T, gT;
  Eigen::Matrix3Xd P, gP;
  decode(x, &T, &P, nullptr);
  const double J = value(T, P, grad ? &gT : nullptr, grad ? &gP : nullptr);
  if (!grad || !std::isfinite(J)) return J;
  grad->resize(x.size());
  // dT/dtau = exp(tau); zero for a held piece (L-BFGS moves no variable whose gradient is always zero).
  for (int i = 0; i < n_; ++i) (*grad)[i] = held_[i] ? 0.0 : gT[i] * (T[i] - params_.min_duration);
  for (size_t g = 0; g < groups_.size(); ++g)
    for (int d = 0; d < 2; ++d) {
      double s = 0.0;
      for (int i : groups_[g].points) s += groups_[g].axes.col(d).dot(gP.col(i));
      const double half = 0.5 * (groups_[g].hi[d] - groups_[g].lo[d]);
      (*grad)[n_ + 2 * g + d] = s * half * std::cos(x[n_ + 2 * g + d]);  // dy/ds = half cos s
    }
  return J;
}

MinTimeResult MinTimeAllocator::solve(const State& start, const State& end, const Eigen::Matrix3Xd& points,
                                      const std::vector<CrossingGroup>& groups, const Eigen::VectorXd& init,
                                      Trajectory* out, double t0, const Eigen::Matrix2Xd* init_offsets,
                                      const Eigen::VectorXd* piece_vmax, double first_duration,
                                      const std::vector<bool>* hold) {
  MinTimeResult res;
  auto refuse = [&res](const std::string& why) {
    res.error = why;
    return res;
  };
  res.error = setProblem(start, end, points, groups);
  if (!res.error.empty()) return res;
  if (piece_vmax && (piece_vmax->size() != n_ || !(piece_vmax->array() > 0.0).all()))
    return refuse("piece speed limits: " + std::to_string(piece_vmax->size()) + " values for " + std::to_string(n_) +
                  " pieces, or not positive");
  if (!(first_duration >= 0.0 && first_duration <= MinAccelerationSpline::kMaxDuration))
    return refuse("first duration " + std::to_string(first_duration) + " s not in [0, 1e4]");
  if (hold && static_cast<int>(hold->size()) != n_)
    return refuse("held pieces: " + std::to_string(hold->size()) + " flags for " + std::to_string(n_) + " pieces");
  if (!std::isfinite(t0) || std::abs(t0) > 1e9) return refuse("t0 not finite");
  auto constrain = [&] {  // on the problem set: the approach speed caps and the held pieces
    if (piece_vmax) tail_vl_ = tail_vl_.cwiseMin(params_.margin * *piece_vmax);
    if (hold) held_ = *hold;
    if (first_duration > 0.0) held_[0] = true;
  };
  constrain();
  const int N = n_, G = static_cast<int>(groups.size());
  Eigen::VectorXd T0(N);
  if (init.size() == 0) {  // cold start: the straight distance at a fraction of v_max
    for (int i = 0; i < N; ++i) {
      const Eigen::Vector3d a = i == 0 ? Eigen::Vector3d(start.col(0)) : Eigen::Vector3d(points.col(i - 1));
      const Eigen::Vector3d b = i == N - 1 ? Eigen::Vector3d(end.col(0)) : Eigen::Vector3d(points.col(i));
      T0[i] = std::max(0.1, (b - a).norm() / (params_.init_speed_ratio * limits_.v_max));
    }
  } else if (init.size() != N || !init.allFinite() || (init.array() <= 0.0).any() ||
             (init.array() > MinAccelerationSpline::kMaxDuration).any()) {
    return refuse("initial durations: " + std::to_string(init.size()) + " values for " + std::to_string(N) +
                  " pieces, or not in (0, 1e4] s");
  } else {
    T0 = init.cwiseMax(params_.min_duration * 1.05 + 1e-4);
  }
  // Cold start with free crossings: the durations alone first (the crossings at their centres), then all
  // variables from there (both at once creep for thousands of iterations).
  int phase_iterations = 0, phase_evaluations = 0;
  if (init.size() == 0 && G > 0 && !init_offsets) {
    const MinTimeResult r0 = solve(start, end, points, {}, init, out, t0, nullptr, piece_vmax, first_duration, hold);
    if (!r0.solved) return r0;
    phase_iterations = r0.iterations;
    phase_evaluations = r0.evaluations;
    setProblem(start, end, points, groups);
    constrain();
    T0 = r0.durations;
  }
  Eigen::Matrix2Xd off0 = Eigen::Matrix2Xd::Zero(2, G);
  if (init_offsets) {
    if (init_offsets->cols() != G || !init_offsets->allFinite())
      return refuse("initial offsets: " + std::to_string(init_offsets->cols()) + " for " + std::to_string(G) +
                    " groups");
    off0 = *init_offsets;
  }
  if (first_duration > 0.0) T0[0] = std::max(first_duration, params_.min_duration * 1.05 + 1e-4);
  Eigen::VectorXd x = encode(T0, off0);
  if (!std::isfinite(valueOf(x, nullptr))) return refuse("objective not finite at the initial durations");
  auto* fn = new Objective(this);  // owned by the problem
  ceres::GradientProblem problem(fn);
  ceres::GradientProblemSolver::Options opt;
  opt.line_search_direction_type = ceres::LBFGS;
  opt.max_num_iterations = params_.max_iterations;
  opt.max_solver_time_in_seconds = params_.max_seconds;
  opt.function_tolerance = opt.gradient_tolerance = opt.parameter_tolerance = 1e-10;
  opt.logging_type = ceres::SILENT;
  // A memory of 60 pairs (Ceres' default 20): at least a 12-gate course's variables (12 durations, 2 x 11 crossings).
  opt.max_lbfgs_rank = 60;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(opt, problem, x.data(), &summary);
  res.iterations = phase_iterations + static_cast<int>(summary.iterations.size());
  res.evaluations = phase_evaluations + fn->evaluations;

  decode(x, &res.durations, &res.points, &res.offsets);
  if (!spline_.solve(start, end, res.points, res.durations, out, t0))
    return refuse("spline solve refused the optimised durations");
  res.solved = true;
  res.total_time = out->duration();
  res.report = evaluateLimits(*out, params_.check_samples, limits_.drag_coefficient);
  res.within_limits = res.report.allWithin(limits_);
  return res;
}

}  // namespace dr
