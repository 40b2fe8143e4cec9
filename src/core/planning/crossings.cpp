#include "planning/crossings.h"

#include <algorithm>

namespace dr {

Eigen::Matrix3Xd splineCostGradient(const Trajectory& tr) {
  const int N = tr.pieces(), k = tr.order();
  Eigen::Matrix3Xd g(3, std::max(0, N - 1));
  for (int i = 0; i + 1 < N; ++i)
    g.col(i) = 2.0 * (tr.pieceDerivative(i + 1, 0.0, k) - tr.pieceDerivative(i, tr.durations()[i], k));
  return g;
}

Eigen::Matrix2Xd optimizeCrossings(MinAccelerationSpline* spline, const MinAccelerationSpline::State& start,
                                   const MinAccelerationSpline::State& end, Eigen::Matrix3Xd* points,
                                   const Eigen::VectorXd& T, const std::vector<CrossingGroup>& groups, int sweeps) {
  const int G = static_cast<int>(groups.size()), n = 2 * G;
  Eigen::Matrix2Xd out = Eigen::Matrix2Xd::Zero(2, G);
  if (G == 0) return out;
  Trajectory tr;
  // The cost's gradient in the offsets at waypoints P.
  auto gradient = [&](const Eigen::Matrix3Xd& P, Eigen::VectorXd* gx) {
    if (!spline->solve(start, end, P, T, &tr)) return false;
    const Eigen::Matrix3Xd gp = splineCostGradient(tr);
    gx->setZero(n);
    for (int g = 0; g < G; ++g)
      for (int i : groups[g].points) gx->segment<2>(2 * g) += groups[g].axes.transpose() * gp.col(i);
    return true;
  };
  Eigen::VectorXd b(n), gk(n);
  if (!gradient(*points, &b)) return out;
  Eigen::MatrixXd H(n, n);
  for (int k = 0; k < n; ++k) {  // the cost is quadratic: a unit offset's gradient change is a Hessian column
    Eigen::Matrix3Xd P = *points;
    for (int i : groups[k / 2].points) P.col(i) += groups[k / 2].axes.col(k % 2);
    if (!gradient(P, &gk)) return out;
    H.col(k) = gk - b;
  }
  H = 0.5 * (H + H.transpose()).eval();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), grad = b;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    double moved = 0.0;
    for (int k = 0; k < n; ++k) {
      const double lo = groups[k / 2].lo[k % 2], hi = groups[k / 2].hi[k % 2];
      if (!(H(k, k) > 0.0) || !(lo <= 0.0 && hi >= 0.0 && hi > lo)) continue;
      const double xk = std::clamp(x[k] - grad[k] / H(k, k), lo, hi), d = xk - x[k];
      if (d == 0.0) continue;
      x[k] = xk;
      grad += H.col(k) * d;
      moved = std::max(moved, std::abs(d));
    }
    if (moved < 1e-4) break;
  }
  for (int g = 0; g < G; ++g) {
    out.col(g) = x.segment<2>(2 * g);
    for (int i : groups[g].points) points->col(i) += groups[g].axes * out.col(g);
  }
  return out;
}

}  // namespace dr
