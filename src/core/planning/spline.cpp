#include "planning/spline.h"

#include <algorithm>
#include <cmath>

namespace dr {

namespace {
double fallingFactorial(int k, int m) {  // k! / (k-m)!
  double f = 1.0;
  for (int i = 0; i < m; ++i) f *= (k - i);
  return f;
}
}  // namespace

template <int S>
const Eigen::Matrix<double, 2 * S, 2 * S>& MinDerivativeSpline<S>::hermiteInverse() {
  static const Square inv = [] {
    Square A = Square::Zero();
    for (int m = 0; m < S; ++m) {
      A(m, m) = fallingFactorial(m, m);                                  // p^(m)(0) = m! c_m
      for (int k = m; k < 2 * S; ++k) A(S + m, k) = fallingFactorial(k, m);  // p^(m)(1)
    }
    return Square(A.fullPivLu().inverse());
  }();
  return inv;
}

template <int S>
const Eigen::Matrix<double, 2 * S, 2 * S>& MinDerivativeSpline<S>::unitCostHessian() {
  // int_0^1 (P^(S))^2 ds = x^T Q x on the unit interval, x = end states (eq. 5.12 cost).
  static const Square q = [] {
    Square W = Square::Zero();
    for (int j = S; j < 2 * S; ++j)
      for (int k = S; k < 2 * S; ++k)
        W(j, k) = fallingFactorial(j, S) * fallingFactorial(k, S) / (j + k - 2 * S + 1);
    const Square& M = hermiteInverse();
    Square Q = M.transpose() * W * M;
    return Square(0.5 * (Q + Q.transpose()));
  }();
  return q;
}

template <int S>
bool MinDerivativeSpline<S>::solve(const State& start, const State& end,
                                   const Eigen::Ref<const Eigen::Matrix3Xd>& points,
                                   const Eigen::Ref<const Eigen::VectorXd>& durations,
                                   Trajectory* out, double t0) {
  const int N = static_cast<int>(durations.size());
  auto bounded = [](const auto& m) { return m.allFinite() && (m.size() == 0 || m.cwiseAbs().maxCoeff() <= kMaxValue); };
  const bool free_end = freeEnd(end);
  if (N < 1 || N > kMaxPieces || points.cols() != N - 1 || !bounded(start) || !bounded(end.col(0)) ||
      (!free_end && !bounded(end)) || !bounded(points) || !std::isfinite(t0) || std::abs(t0) > 1e9)
    return false;
  double sum = 0.0;
  for (int i = 0; i < N; ++i) {
    const double T = durations[i];
    if (!(T >= kMinDuration && T <= kMaxDuration)) return false;  // NaN fails too
    sum += T;
  }
  const Square& Qt = unitCostHessian();
  const Square& Minv = hermiteInverse();

  // Normalise time by the mean duration (conditioning); derivatives scale by tbar^k.
  n_ = N;
  tbar_ = sum / N;
  tn_.resize(N);
  for (int i = 0; i < N; ++i) tn_[i] = durations[i] / tbar_;
  pos_.resize(3, N + 1);
  pos_.col(0) = start.col(0);
  if (N > 1) pos_.middleCols(1, N - 1) = points;
  pos_.col(N) = end.col(0);
  double sc = 1.0;
  for (int m = 1; m < S; ++m) {
    sc *= tbar_;
    z0_.row(m - 1) = start.col(m).transpose() * sc;
    zN_.row(m - 1) = free_end ? Eigen::RowVector3d::Zero() : Eigen::RowVector3d(end.col(m).transpose() * sc);
  }
  dinv_.resize(N + 1);
  upper_.resize(N + 1);
  rhs_.resize(N + 1);

  // Per-piece Hessian blocks at normalised duration T: Q_ab = Qt_ab T^(1-2S+m_a+m_b).
  struct PieceBlocks {
    Block ss, se, ee;                              // free-free blocks
    Eigen::Matrix<double, kFree, 1> ss0, se0, ee0;  // free rows against start/end position
    Eigen::Matrix<double, kFree, 1> s0e;           // start position row against end free
    void setZero() {
      ss.setZero(), se.setZero(), ee.setZero(), ss0.setZero(), se0.setZero(), ee0.setZero(), s0e.setZero();
    }
  };
  auto blocks = [&](double T, PieceBlocks* b) {
    double pw[2 * S - 1];
    const double inv = 1.0 / T;
    pw[0] = std::pow(inv, 2 * S - 1);
    for (int e = 1; e < 2 * S - 1; ++e) pw[e] = pw[e - 1] * T;
    for (int m = 1; m < S; ++m) {
      for (int k = 1; k < S; ++k) {
        b->ss(m - 1, k - 1) = Qt(m, k) * pw[m + k];
        b->se(m - 1, k - 1) = Qt(m, S + k) * pw[m + k];
        b->ee(m - 1, k - 1) = Qt(S + m, S + k) * pw[m + k];
      }
      b->ss0(m - 1) = Qt(m, 0) * pw[m];
      b->se0(m - 1) = Qt(m, S) * pw[m];
      b->ee0(m - 1) = Qt(S + m, S) * pw[m];
      b->s0e(m - 1) = Qt(0, S + m) * pw[m];
    }
  };

  const int J = free_end ? N : N - 1;  // the last joint whose free derivatives are unknowns
  if (J >= 1) {
    // Forward sweep of block LDL^T over the joints j = 1..J (a free end: its stationarity has one piece).
    PieceBlocks prev, cur;
    blocks(tn_[0], &prev);
    for (int j = 1; j <= J; ++j) {
      if (j < N) blocks(tn_[j], &cur);
      else cur.setZero();  // past the free end: no piece
      Block D = prev.ee + cur.ss;
      Rhs r = -(prev.s0e * pos_.col(j - 1).transpose() + (prev.ee0 + cur.ss0) * pos_.col(j).transpose());
      if (j < N) r.noalias() -= cur.se0 * pos_.col(j + 1).transpose();
      if (j == 1) r.noalias() -= prev.se.transpose() * z0_;
      if (j == N - 1 && !free_end) r.noalias() -= cur.se * zN_;
      if (j > 1) {
        const Block G = prev.se.transpose() * dinv_[j - 1];  // L_j D'_{j-1}^{-1}
        D.noalias() -= G * prev.se;
        r.noalias() -= G * rhs_[j - 1];
      }
      dinv_[j] = D.inverse();
      rhs_[j] = r;
      upper_[j] = cur.se;
      prev = cur;
    }
    // Back substitution: rhs_[j] becomes z_j (scaled free derivatives at joint j).
    rhs_[J] = dinv_[J] * rhs_[J];
    for (int j = J - 1; j >= 1; --j) {
      const Rhs t = rhs_[j] - upper_[j] * rhs_[j + 1];
      rhs_[j].noalias() = dinv_[j] * t;
    }
  }
  rhs_[0] = z0_;
  if (!free_end) rhs_[N] = zN_;
  for (int j = 0; j <= N; ++j)
    if (!rhs_[j].allFinite()) return false;  // an ill-conditioned system: refuse rather than emit NaN

  // Coefficients of each piece from its Hermite end states (real time).
  out->reset(t0, kOrder, N);
  for (int i = 0; i < N; ++i) {
    const double T = durations[i];
    const Eigen::Matrix<double, 2 * S, 3> X = endStates(i);
    const Eigen::Matrix<double, S, 3> hi = Minv.template bottomRows<S>() * X;
    const double invT = 1.0 / T;
    for (int d = 0; d < 3; ++d) {
      double* c = out->coeffs(i, d);
      double f = 1.0;
      for (int k = 0; k < 2 * S; ++k, f *= invT)  // low coefficients: c_k = x0_k T^k / k! / T^k
        c[k] = (k < S ? X(k, d) * Minv(k, k) : hi(k - S, d)) * f;
    }
    std::fill_n(out->coeffs(i, Trajectory::kYaw), kOrder + 1, 0.0);
    out->setDuration(i, T);
  }
  out->finalize();
  return true;
}

template <int S>
Eigen::Matrix<double, 2 * S, 3> MinDerivativeSpline<S>::endStates(int i) const {
  Eigen::Matrix<double, 2 * S, 3> X;
  X.row(0) = pos_.col(i).transpose();
  X.row(S) = pos_.col(i + 1).transpose();
  double p = 1.0;
  for (int m = 1; m < S; ++m) {
    p *= tn_[i];  // normalised derivative * tn^m = real derivative * T^m
    X.row(m) = rhs_[i].row(m - 1) * p;
    X.row(S + m) = rhs_[i + 1].row(m - 1) * p;
  }
  return X;
}

template <int S>
double MinDerivativeSpline<S>::cost() const {
  if (n_ == 0) return 0.0;
  const Square& Qt = unitCostHessian();
  double J = 0.0;
  for (int i = 0; i < n_; ++i) {
    const Eigen::Matrix<double, 2 * S, 3> X = endStates(i);
    // Unit-interval cost of the piece in tau = s / tn, scaled back: tn^(1-2S).
    J += (X.transpose() * Qt * X).trace() * std::pow(tn_[i], 1 - 2 * S);
  }
  return J * std::pow(tbar_, 1 - 2 * S);
}

template class MinDerivativeSpline<2>;
template class MinDerivativeSpline<4>;

}  // namespace dr
