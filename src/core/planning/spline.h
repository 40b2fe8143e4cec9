// Minimum-derivative splines through fixed waypoints (thesis eq. 5.12):
//   minimise sum_i int_0^{T_i} |p^(S)(t)|^2 dt
//   s.t. p(t_i) = q_i at every waypoint, p^(k)(0), p^(k)(T) given for k < S,
// S = 2: minimum acceleration (cubic pieces, C2); S = 4: minimum snap (degree 7, C6).
//
// Solution (O(N)): the optimal pieces are degree 2S-1 and C^{2S-2} at the joints (MINCO's optimality
// conditions). Each piece is in Hermite form from its two end states (p, ..., p^(S-1)); the unknowns are the S-1
// free derivatives at each inner joint, whose stationarity (continuity of p^(S)..p^(2S-2)) is a symmetric
// positive-definite block-tridiagonal system with (S-1)x(S-1) blocks, factorised once by block LDL^T, the three
// axes as right-hand sides: (S-1)(N-1) unknowns instead of MINCO's 2SN coefficients, the same optimum.
#pragma once
#include <Eigen/StdVector>
#include <limits>

#include "planning/trajectory.h"

namespace dr {

template <int S>
class MinDerivativeSpline {
  static_assert(S == 2 || S == 4, "S = 2 (min acceleration) or 4 (min snap)");

 public:
  static constexpr int kOrder = 2 * S - 1;  // polynomial degree
  static constexpr int kFree = S - 1;       // free derivatives per inner joint
  // Boundary state: column k is the k-th derivative (k = 0 .. S-1), rows x, y, z.
  using State = Eigen::Matrix<double, 3, S>;

  // Limits of a well-posed solve (bounded work and finite coefficients): at most kMaxPieces pieces,
  // each duration within [kMinDuration, kMaxDuration] s, every boundary value and waypoint within
  // kMaxValue in magnitude.
  static constexpr int kMaxPieces = 100000;
  static constexpr double kMinDuration = 1e-3, kMaxDuration = 1e4, kMaxValue = 1e9;

  // A free end: every end derivative k = 1 .. S-1 NaN (freeEndAt); the spline then chooses them (natural end:
  // derivatives S .. 2S-2 vanish there) and reads only the position. Any other non-finite end is refused.
  static bool freeEnd(const State& end) { return end.rightCols(S - 1).array().isNaN().all(); }
  static State freeEndAt(const Eigen::Vector3d& p) {
    State s = State::Constant(std::numeric_limits<double>::quiet_NaN());
    s.col(0) = p;
    return s;
  }
  // points: 3 x (N-1) inner waypoints; durations: N > 0 values. Writes an N-piece trajectory starting at absolute
  // time t0 (yaw coefficients zero) into *out, reusing its memory. Returns false (out untouched) on bad input
  // (sizes, values outside the limits above, non-finite values) and if the solution is not finite.
  bool solve(const State& start, const State& end, const Eigen::Ref<const Eigen::Matrix3Xd>& points,
             const Eigen::Ref<const Eigen::VectorXd>& durations, Trajectory* out, double t0 = 0.0);

  // sum over x, y, z of int |p^(S)|^2 dt of the last solve.
  double cost() const;

  // Unit-interval Hermite data: c = hermiteInverse() * [x0 ; x1], x0 = p, ..., p^(S-1) at s = 0, x1 at s = 1.
  static const Eigen::Matrix<double, 2 * S, 2 * S>& hermiteInverse();
  static const Eigen::Matrix<double, 2 * S, 2 * S>& unitCostHessian();

 private:
  using Block = Eigen::Matrix<double, kFree, kFree>;
  using Rhs = Eigen::Matrix<double, kFree, 3>;
  using Square = Eigen::Matrix<double, 2 * S, 2 * S>;
  template <class T>
  using Vec = std::vector<T, Eigen::aligned_allocator<T>>;

  int n_ = 0;
  double tbar_ = 1.0;
  Vec<Block> dinv_, upper_;  // per joint: inverse pivot block, coupling to the next joint
  Vec<Rhs> rhs_;             // per joint: right-hand side, then the solution (scaled)
  std::vector<double> tn_;   // normalised durations
  Eigen::Matrix3Xd pos_;     // joint positions 0..N
  Rhs z0_, zN_;              // scaled boundary free derivatives
  // Piece i's Hermite end states in normalised time (rows p, p', ..., p^(S-1) at its start, then at its end).
  Eigen::Matrix<double, 2 * S, 3> endStates(int i) const;
};

extern template class MinDerivativeSpline<2>;
extern template class MinDerivativeSpline<4>;
using MinAccelerationSpline = MinDerivativeSpline<2>;
using MinSnapSpline = MinDerivativeSpline<4>;

}  // namespace dr
