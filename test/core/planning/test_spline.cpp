// Minimum-derivative spline (thesis eq. 5.12): constraints, continuity, optimality.
#include <gtest/gtest.h>

#include <random>

#include "planning/spline.h"

using namespace dr;

namespace {

template <int S>
struct Problem {
  typename MinDerivativeSpline<S>::State start, end;
  Eigen::Matrix3Xd points;
  Eigen::VectorXd T;
};

template <int S>
Problem<S> randomProblem(int N, unsigned seed, double tmin = 0.5, double tmax = 2.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ut(tmin, tmax);
  Problem<S> pr;
  pr.start.setZero();
  pr.end.setZero();
  for (int k = 0; k < S; ++k)
    for (int d = 0; d < 3; ++d) {
      pr.start(d, k) = (k == 0 ? 5.0 : 2.0) * u(rng);
      pr.end(d, k) = (k == 0 ? 5.0 : 2.0) * u(rng) + (k == 0 ? 10.0 : 0.0);
    }
  pr.points.resize(3, N - 1);
  for (int i = 0; i < N - 1; ++i) pr.points.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 4.0 + Eigen::Vector3d(i, 0, 0);
  pr.T.resize(N);
  for (int i = 0; i < N; ++i) pr.T[i] = ut(rng);
  return pr;
}

double pieceStart(const Trajectory& tr, int i) {
  double t = tr.t0();
  for (int k = 0; k < i; ++k) t += tr.durations()[k];
  return t;
}

// Dense KKT reference: pieces of degree D >= 2S-1 (more freedom than the
// solution needs), positions at the joints, continuity of derivatives 1..S-1 only
// (the constraints of eq. 5.12), boundary derivatives; minimise int |p^(S)|^2.
// Returns coefficients [piece][dim] (D+1 each) and the cost.
template <int S>
std::vector<Eigen::VectorXd> denseKkt(const Problem<S>& pr, int D, double* cost) {
  const int N = pr.T.size();
  const int nc = D + 1;
  std::vector<Eigen::VectorXd> result(N * 3);
  *cost = 0.0;
  auto row = [&](double t, int k) {  // k-th derivative of the monomials at t
    Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(nc);
    for (int j = k; j <= D; ++j) {
      double f = 1.0;
      for (int q = 0; q < k; ++q) f *= (j - q);
      r(j) = f * std::pow(t, j - k);
    }
    return r;
  };
  for (int d = 0; d < 3; ++d) {
    const int nv = N * nc;
    std::vector<Eigen::RowVectorXd> A;
    std::vector<double> b;
    auto add = [&](int piece, const Eigen::RowVectorXd& r, int piece2, const Eigen::RowVectorXd& r2, double rhs) {
      Eigen::RowVectorXd full = Eigen::RowVectorXd::Zero(nv);
      full.segment(piece * nc, nc) += r;
      if (piece2 >= 0) full.segment(piece2 * nc, nc) -= r2;
      A.push_back(full);
      b.push_back(rhs);
    };
    for (int k = 0; k < S; ++k) add(0, row(0, k), -1, {}, pr.start(d, k));
    for (int k = 0; k < S; ++k) add(N - 1, row(pr.T[N - 1], k), -1, {}, pr.end(d, k));
    for (int i = 1; i < N; ++i) {
      add(i - 1, row(pr.T[i - 1], 0), -1, {}, pr.points(d, i - 1));
      add(i, row(0, 0), -1, {}, pr.points(d, i - 1));
      for (int k = 1; k < S; ++k) add(i - 1, row(pr.T[i - 1], k), i, row(0, k), 0.0);
    }
    const int nk = A.size();
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nv + nk, nv + nk);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nv + nk);
    for (int i = 0; i < N; ++i) {
      for (int j = S; j <= D; ++j)
        for (int k = S; k <= D; ++k) {
          double fj = 1, fk = 1;
          for (int q = 0; q < S; ++q) { fj *= (j - q); fk *= (k - q); }
          K(i * nc + j, i * nc + k) = 2.0 * fj * fk * std::pow(pr.T[i], j + k - 2 * S + 1) / (j + k - 2 * S + 1);
        }
    }
    for (int r = 0; r < nk; ++r) {
      K.block(nv + r, 0, 1, nv) = A[r];
      K.block(0, nv + r, nv, 1) = A[r].transpose();
      rhs(nv + r) = b[r];
    }
    const Eigen::VectorXd x = K.partialPivLu().solve(rhs);
    const Eigen::VectorXd c = x.head(nv);
    *cost += 0.5 * c.dot(K.topLeftCorner(nv, nv) * c);
    for (int i = 0; i < N; ++i) result[i * 3 + d] = c.segment(i * nc, nc);
  }
  return result;
}

double polyEval(const Eigen::VectorXd& c, double t, int k) {
  return polyDerivative(c.data(), c.size() - 1, t, k);
}

// int_piece |p^(S) + delta^(S)|^2 by Gauss-Legendre (exact for these degrees with 8 nodes... use many).
template <int S, class F>
double pieceCost(const Trajectory& tr, int i, F delta) {
  const double T = tr.durations()[i];
  const int n = 2000;
  double J = 0.0;
  for (int k = 0; k < n; ++k) {  // midpoint rule, fine enough for a strict-inequality check
    const double s = (k + 0.5) * T / n;
    const Eigen::Vector3d v = tr.pieceDerivative(i, s, S) + delta(s);
    J += v.squaredNorm() * T / n;
  }
  return J;
}

template <int S>
void checkConstraints(int N, unsigned seed) {
  const Problem<S> pr = randomProblem<S>(N, seed);
  MinDerivativeSpline<S> spline;
  Trajectory tr;
  ASSERT_TRUE(spline.solve(pr.start, pr.end, pr.points, pr.T, &tr, 3.0));
  ASSERT_EQ(tr.pieces(), N);
  EXPECT_EQ(tr.order(), 2 * S - 1);
  EXPECT_NEAR(tr.duration(), pr.T.sum(), 1e-12);
  // Boundary conditions.
  for (int k = 0; k < S; ++k) {
    EXPECT_LT((tr.pieceDerivative(0, 0.0, k) - pr.start.col(k)).norm(), 1e-9 * (1 + pr.start.col(k).norm())) << k;
    EXPECT_LT((tr.pieceDerivative(N - 1, pr.T[N - 1], k) - pr.end.col(k)).norm(), 1e-9 * (1 + pr.end.col(k).norm())) << k;
  }
  for (int i = 1; i < N; ++i) {
    // Waypoints met.
    EXPECT_LT((tr.pieceDerivative(i - 1, pr.T[i - 1], 0) - pr.points.col(i - 1)).norm(), 1e-9);
    EXPECT_LT((tr.pieceDerivative(i, 0.0, 0) - pr.points.col(i - 1)).norm(), 1e-9);
    EXPECT_LT((tr.position(pieceStart(tr, i)) - pr.points.col(i - 1)).norm(), 1e-9);
    // Continuity up to 2S-2 (C2 for min acceleration, C6 for min snap).
    for (int k = 1; k <= 2 * S - 2; ++k) {
      const Eigen::Vector3d a = tr.pieceDerivative(i - 1, pr.T[i - 1], k);
      const Eigen::Vector3d b = tr.pieceDerivative(i, 0.0, k);
      EXPECT_LT((a - b).norm(), 1e-7 * (1.0 + a.norm())) << "joint " << i << " derivative " << k;
    }
  }
}

}  // namespace

TEST(MinAccelerationSpline, ConstraintsAndC2) {
  for (int N : {1, 2, 3, 7, 20}) checkConstraints<2>(N, 10 + N);
}
TEST(MinSnapSpline, ConstraintsAndC6) {
  for (int N : {1, 2, 3, 7, 20}) checkConstraints<4>(N, 20 + N);
}
TEST(MinSnapSpline, ShortAndUnevenDurations) {
  // Short-horizon-like pieces (0.05 s) next to long ones: still C6 and exact waypoints.
  Problem<4> pr = randomProblem<4>(12, 5, 0.05, 0.1);
  pr.T[3] = 3.0;
  MinSnapSpline sp;
  Trajectory tr;
  ASSERT_TRUE(sp.solve(pr.start, pr.end, pr.points, pr.T, &tr));
  for (int i = 1; i < 12; ++i) {
    EXPECT_LT((tr.pieceDerivative(i, 0.0, 0) - pr.points.col(i - 1)).norm(), 1e-9);
    for (int k = 1; k <= 6; ++k) {
      const Eigen::Vector3d a = tr.pieceDerivative(i - 1, pr.T[i - 1], k), b = tr.pieceDerivative(i, 0.0, k);
      EXPECT_LT((a - b).norm(), 1e-6 * (1.0 + a.norm())) << i << " " << k;
    }
  }
}

template <int S>
void checkAgainstKkt(int N, unsigned seed) {
  const Problem<S> pr = randomProblem<S>(N, seed);
  MinDerivativeSpline<S> spline;
  Trajectory tr;
  ASSERT_TRUE(spline.solve(pr.start, pr.end, pr.points, pr.T, &tr));
  double Jref = 0.0;
  const auto ref = denseKkt<S>(pr, 2 * S + 1, &Jref);
  EXPECT_NEAR(spline.cost(), Jref, 1e-6 * Jref);
  for (int i = 0; i < N; ++i)
    for (int q = 0; q <= 10; ++q) {
      const double s = pr.T[i] * q / 10.0;
      for (int k = 0; k <= S; ++k)
        for (int d = 0; d < 3; ++d) {
          const double a = tr.pieceDerivative(i, s, k)(d), b = polyEval(ref[i * 3 + d], s, k);
          EXPECT_NEAR(a, b, 1e-6 * (1.0 + std::abs(b))) << "piece " << i << " k " << k;
        }
    }
  // The extra degrees of the reference are (numerically) zero: the optimum is degree 2S-1.
  for (int i = 0; i < N; ++i)
    for (int d = 0; d < 3; ++d) EXPECT_LT(ref[i * 3 + d].tail(2).norm(), 1e-6);
}

TEST(MinAccelerationSpline, EqualsDenseKkt) {
  for (int N : {1, 2, 4, 6}) checkAgainstKkt<2>(N, 100 + N);
}
TEST(MinSnapSpline, EqualsDenseKkt) {
  for (int N : {1, 2, 4, 6}) checkAgainstKkt<4>(N, 200 + N);
}

template <int S>
void checkPerturbationsRaiseCost() {
  const Problem<S> pr = randomProblem<S>(5, 7);
  MinDerivativeSpline<S> spline;
  Trajectory tr;
  ASSERT_TRUE(spline.solve(pr.start, pr.end, pr.points, pr.T, &tr));
  for (int i = 0; i < 5; ++i) {
    const double T = pr.T[i];
    const double J0 = pieceCost<S>(tr, i, [](double) { return Eigen::Vector3d::Zero(); });
    for (double eps : {1.0, -1.0, 1e-2, -1e-4})
      for (int d = 0; d < 3; ++d) {
        // delta(s) = eps s^S (T-s)^S: zero value and derivatives < S at both ends, so
        // waypoints, boundary conditions and C^{S-1} continuity still hold.
        auto delta = [&](double s) {
          // S-th derivative of s^S (T-s)^S by the Leibniz rule.
          double v = 0.0;
          for (int k = 0; k <= S; ++k) {
            double binom = 1;
            for (int q = 0; q < k; ++q) binom = binom * (S - q) / (q + 1);
            double da = 1, db = 1;  // d^k s^S, d^(S-k) (T-s)^S
            for (int q = 0; q < k; ++q) da *= (S - q);
            da *= std::pow(s, S - k);
            for (int q = 0; q < S - k; ++q) db *= -(S - q);
            db *= std::pow(T - s, k);
            v += binom * da * db;
          }
          Eigen::Vector3d out = Eigen::Vector3d::Zero();
          out(d) = eps * v;
          return out;
        };
        // J(p + delta) - J(p) = 2 int p^(S) delta^(S) + int |delta^(S)|^2, by quadrature.
        double cross = 0.0, sq = 0.0;
        const int n = 4000;
        for (int q = 0; q < n; ++q) {
          const double s = (q + 0.5) * T / n;
          const Eigen::Vector3d dd = delta(s);
          cross += tr.pieceDerivative(i, s, S).dot(dd) * T / n;
          sq += dd.squaredNorm() * T / n;
        }
        EXPECT_GT(2.0 * cross + sq, 0.0) << "piece " << i << " eps " << eps;
        EXPECT_GT(pieceCost<S>(tr, i, delta), J0 - 1e-9 * J0);
        // First-order optimality: the cross term vanishes (relative to the sizes involved).
        EXPECT_LT(std::abs(cross), 1e-3 * std::sqrt(J0 * sq)) << "piece " << i;
      }
  }
  EXPECT_NEAR(spline.cost(), [&] {
    double J = 0;
    for (int i = 0; i < 5; ++i) J += pieceCost<S>(tr, i, [](double) { return Eigen::Vector3d::Zero(); });
    return J;
  }(), 1e-4 * spline.cost());
}

TEST(MinAccelerationSpline, AdmissiblePerturbationsRaiseCost) { checkPerturbationsRaiseCost<2>(); }
TEST(MinSnapSpline, AdmissiblePerturbationsRaiseCost) { checkPerturbationsRaiseCost<4>(); }

TEST(MinSnapSpline, RejectsBadInput) {
  const Problem<4> pr = randomProblem<4>(3, 1);
  MinSnapSpline sp;
  Trajectory tr;
  Eigen::VectorXd T = pr.T;
  T[1] = 0.0;
  EXPECT_FALSE(sp.solve(pr.start, pr.end, pr.points, T, &tr));
  T[1] = std::nan("");
  EXPECT_FALSE(sp.solve(pr.start, pr.end, pr.points, T, &tr));
  EXPECT_FALSE(sp.solve(pr.start, pr.end, pr.points.leftCols(1), pr.T, &tr));  // size mismatch
  Eigen::Matrix3Xd bad = pr.points;
  bad(0, 0) = INFINITY;
  EXPECT_FALSE(sp.solve(pr.start, pr.end, bad, pr.T, &tr));
  // A non-finite end that is not a free end (freeEndAt: every derivative NaN) is refused, not taken as free.
  MinSnapSpline::State end = pr.end;
  end(1, 1) = std::nan("");
  EXPECT_FALSE(sp.solve(pr.start, end, pr.points, pr.T, &tr));
  end = MinSnapSpline::freeEndAt(pr.end.col(0));
  end(0, 2) = INFINITY;
  EXPECT_FALSE(sp.solve(pr.start, end, pr.points, pr.T, &tr));
  end = MinSnapSpline::freeEndAt(Eigen::Vector3d(std::nan(""), 0, 0));
  EXPECT_FALSE(sp.solve(pr.start, end, pr.points, pr.T, &tr));
  EXPECT_TRUE(tr.empty());
}

TEST(Trajectory, EvaluationAndClamping) {
  // p(s) = 1 + 2 s + 3 s^2 in x on [0, 2], t0 = 10.
  std::vector<double> c(1 * 4 * 3, 0.0);
  c[0] = 1; c[1] = 2; c[2] = 3;
  Trajectory tr(10.0, 2, {2.0}, c);
  EXPECT_DOUBLE_EQ(tr.position(11.0).x(), 6.0);
  EXPECT_DOUBLE_EQ(tr.derivative(11.0, 1).x(), 8.0);
  EXPECT_DOUBLE_EQ(tr.derivative(11.0, 2).x(), 6.0);
  EXPECT_DOUBLE_EQ(tr.derivative(11.0, 3).x(), 0.0);
  EXPECT_DOUBLE_EQ(tr.position(5.0).x(), 1.0);    // before: start held
  EXPECT_DOUBLE_EQ(tr.position(20.0).x(), 17.0);  // after: end held
  EXPECT_DOUBLE_EQ(tr.reference(20.0).v.x(), 0.0);
  EXPECT_EQ(tr.sample(0.5).size(), 5u);
  EXPECT_THROW(Trajectory(0.0, 2, {1.0}, std::vector<double>(5)), std::invalid_argument);
  EXPECT_THROW(Trajectory(0.0, 2, {-1.0}, c), std::invalid_argument);
}

// A free end (a non-finite end velocity): the end derivatives S .. 2S-2 vanish (natural end), and the solution is
// the optimum over every end derivative: fixing them to the free solution's gives the same spline, any other
// costs more.
template <int S>
void checkFreeEnd(int N, unsigned seed) {
  const Problem<S> pr = randomProblem<S>(N, seed);
  const typename MinDerivativeSpline<S>::State end = MinDerivativeSpline<S>::freeEndAt(pr.end.col(0));
  MinDerivativeSpline<S> spline;
  Trajectory tr, fixed;
  ASSERT_TRUE(spline.solve(pr.start, end, pr.points, pr.T, &tr));
  const double J = spline.cost();
  const double Tn = pr.T[N - 1];
  EXPECT_LT((tr.pieceDerivative(N - 1, Tn, 0) - pr.end.col(0)).norm(), 1e-9);
  for (int k = S; k <= 2 * S - 2; ++k)
    EXPECT_LT(tr.pieceDerivative(N - 1, Tn, k).norm(), 1e-6 * (1.0 + tr.pieceDerivative(N - 1, Tn, S - 1).norm()))
        << "derivative " << k << " at a free end, N " << N;
  typename MinDerivativeSpline<S>::State same = pr.end;
  for (int k = 1; k < S; ++k) same.col(k) = tr.pieceDerivative(N - 1, Tn, k);
  ASSERT_TRUE(spline.solve(pr.start, same, pr.points, pr.T, &fixed));
  EXPECT_NEAR(spline.cost(), J, 1e-7 * J);
  for (int i = 0; i < N; ++i) {
    const double s = 0.5 * pr.T[i];
    EXPECT_LT((fixed.pieceDerivative(i, s, 1) - tr.pieceDerivative(i, s, 1)).norm(), 1e-6) << "piece " << i;
  }
  ASSERT_TRUE(spline.solve(pr.start, pr.end, pr.points, pr.T, &fixed));
  EXPECT_GT(spline.cost(), J);
}

TEST(MinAccelerationSpline, FreeEndIsNaturalAndOptimal) {
  for (int N : {1, 2, 5}) checkFreeEnd<2>(N, 300 + N);
}
TEST(MinSnapSpline, FreeEndIsNaturalAndOptimal) {
  for (int N : {1, 2, 5}) checkFreeEnd<4>(N, 400 + N);
}
