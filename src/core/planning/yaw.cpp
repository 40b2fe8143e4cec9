#include "planning/yaw.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dr {

void assignYawFromVelocity(Trajectory* tr, double yaw0, const YawParams& p, const YawGuide& guide) {
  const int N = tr->pieces();
  if (N == 0) return;
  const int order = tr->order();
  // Sample grid: K_i steps per piece; samples shared at the joints. Bounded work: a trajectory longer
  // than kMaxYawSamples x sample_dt is sampled more coarsely.
  constexpr double kMaxYawSamples = 200000;
  const double dt_sample = std::max(p.sample_dt, tr->duration() / kMaxYawSamples);
  if (!(dt_sample > 0) || !std::isfinite(dt_sample)) return;
  std::vector<int> K(N), first(N + 1);  // first[0] = 0
  for (int i = 0; i < N; ++i) {
    K[i] = static_cast<int>(std::clamp(std::ceil(tr->durations()[i] / dt_sample), 3.0, kMaxYawSamples));
    first[i + 1] = first[i] + K[i];
  }
  const int M = first[N] + 1;
  if (guide.gaze && static_cast<int>(guide.gaze->size()) != N)
    throw std::invalid_argument("assignYawFromVelocity: " + std::to_string(guide.gaze->size()) + " gaze points for " +
                                std::to_string(N) + " pieces");
  const bool gaze = guide.gaze != nullptr, keep_pos = p.look_ahead > 0.0 || gaze;
  // Sample times (trajectory-relative, t[0] = 0) and, with a look-ahead or gaze, every sample's position (then a
  // cursor to the first sample L later).
  std::vector<double> t(M), psi(M);
  std::vector<Eigen::Vector3d> pos;
  if (keep_pos) pos.assign(1, tr->pieceDerivative(0, 0.0, 0));
  for (int i = 0; i < N; ++i)
    for (int k = 1; k <= K[i]; ++k) {
      t[first[i] + k] = t[first[i]] + tr->durations()[i] * k / K[i];
      if (keep_pos) pos.push_back(tr->pieceDerivative(i, tr->durations()[i] * k / K[i], 0));
    }
  int ahead = 0;
  psi[0] = std::isfinite(yaw0) ? yaw0 : 0.0;
  for (int i = 0; i < N; ++i) {
    for (int k = 1; k <= K[i]; ++k) {
      const int q = first[i] + k;
      const double dt = t[q] - t[q - 1];
      Eigen::Vector3d v = tr->pieceDerivative(i, tr->durations()[i] * k / K[i], 1);
      if (p.look_ahead > 0.0) {  // the chord to a later sample turns the camera into a turn earlier
        while (ahead + 1 < M && t[ahead] < t[q] + p.look_ahead) ++ahead;
        const Eigen::Vector3d c = pos[ahead] - pos[q];
        if (std::hypot(c.x(), c.y()) > p.min_speed * p.look_ahead) v = c;
      }
      if (gaze && (*guide.gaze)[i].allFinite()) {
        const Eigen::Vector3d c = (*guide.gaze)[i] - pos[q];
        // Moving: the same test as the heading's below (on the look-ahead chord when there is one).
        if (std::hypot(c.x(), c.y()) > p.gaze_min_distance && std::hypot(v.x(), v.y()) > p.min_speed) v = c;
      }
      double target = psi[q - 1];  // hold the last yaw when (nearly) hovering
      if (guide.follow && !guide.follow->empty()) {
        const double y = guide.follow->yaw(std::clamp(guide.follow_t + t[q], guide.follow->t0(), guide.follow->endTime()));
        if (std::isfinite(y)) target = psi[q - 1] + wrapAngle(y - psi[q - 1]);
      } else if (std::hypot(v.x(), v.y()) > p.min_speed) {
        target = psi[q - 1] + wrapAngle(std::atan2(v.y(), v.x()) - psi[q - 1]);  // eq. 6.2, unwrapped
      }
      const double step = p.yaw_rate_max * dt;
      psi[q] = psi[q - 1] + std::clamp(target - psi[q - 1], -step, step);
    }
  }
  auto rateAt = [&](int q) {  // central difference, one-sided at the ends
    const int lo = std::max(q - 1, 0), hi = std::min(q + 1, M - 1);
    return (psi[hi] - psi[lo]) / (t[hi] - t[lo]);
  };
  const int dg = std::min(order, 5);
  for (int i = 0; i < N; ++i) {
    const double T = tr->durations()[i];
    double* c = tr->coeffs(i, Trajectory::kYaw);
    for (int k = 0; k <= order; ++k) c[k] = 0.0;
    const int a = first[i], b = first[i + 1];
    const double y0 = psi[a], y1 = psi[b], r0 = rateAt(a) * T, r1 = rateAt(b) * T;  // in sigma = s / T
    Eigen::VectorXd ct = Eigen::VectorXd::Zero(dg + 1);
    if (dg < 3) {  // linear (order 0: constant)
      ct[0] = y0;
      if (dg >= 1) ct[1] = y1 - y0;
    } else {
      // KKT: min sum (P(sigma_k) - psi_k)^2  s.t. P(0), P(1), P'(0), P'(1). A cubic keeps only P(0) and P(1) (the
      // Hermite cubic overshoots a rate-limited turn that settles within the piece); its rate may step at a joint.
      const int nv = dg + 1, nk = dg == 3 ? 2 : 4;
      Eigen::MatrixXd Kt = Eigen::MatrixXd::Zero(nv + nk, nv + nk);
      Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nv + nk);
      for (int q = a; q <= b; ++q) {
        const double sg = (t[q] - t[a]) / T;
        Eigen::VectorXd row(nv);
        double pw = 1.0;
        for (int k = 0; k < nv; ++k, pw *= sg) row[k] = pw;
        Kt.topLeftCorner(nv, nv) += 2.0 * row * row.transpose();
        rhs.head(nv) += 2.0 * row * psi[q];
      }
      Eigen::MatrixXd C = Eigen::MatrixXd::Zero(nk, nv);
      C(0, 0) = 1.0;
      for (int k = 0; k < nv; ++k) C(1, k) = 1.0;
      if (nk == 4) {
        C(2, 1) = 1.0;
        for (int k = 1; k < nv; ++k) C(3, k) = k;
      }
      rhs.tail(nk) = Eigen::Vector4d(y0, y1, r0, r1).head(nk);
      Kt.block(nv, 0, nk, nv) = C;
      Kt.block(0, nv, nv, nk) = C.transpose();
      ct = Kt.fullPivLu().solve(rhs).head(nv);
    }
    double f = 1.0;
    for (int k = 0; k <= dg; ++k, f /= T) c[k] = ct[k] * f;
  }
}

}  // namespace dr
