#include "planning/trajectory.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

namespace dr {

namespace {
std::atomic<uint64_t> g_next_id{1};
}

double polyDerivative(const double* c, int order, double s, int k) {
  if (k > order) return 0.0;
  // sum_{i>=k} c_i i!/(i-k)! s^(i-k), Horner from the top.
  double r = 0.0;
  for (int i = order; i >= k; --i) {
    double f = 1.0;
    for (int j = 0; j < k; ++j) f *= static_cast<double>(i - j);
    r = r * s + f * c[i];
  }
  return r;
}

Trajectory::Trajectory(double t0, int order, std::vector<double> durations,
                       std::vector<double> coefficients) {
  if (order < 0 || order > 15) throw std::invalid_argument("Trajectory: order out of range");
  if (durations.size() * kDims * (order + 1) != coefficients.size())
    throw std::invalid_argument("Trajectory: " + std::to_string(coefficients.size()) +
                                " coefficients do not match " + std::to_string(durations.size()) +
                                " pieces of order " + std::to_string(order));
  if (!std::isfinite(t0)) throw std::invalid_argument("Trajectory: t0 not finite");
  for (double T : durations)
    if (!(T > 0.0) || !std::isfinite(T))
      throw std::invalid_argument("Trajectory: duration " + std::to_string(T) + " not positive");
  for (double c : coefficients)
    if (!std::isfinite(c)) throw std::invalid_argument("Trajectory: coefficient not finite");
  if (std::abs(t0) > 1e9) throw std::invalid_argument("Trajectory: t0 " + std::to_string(t0) + " s is absurd");
  // A trajectory from outside (a message) must stay within kMaxValue on every piece: sum |c_k| T^k
  // bounds |p(s)| over [0, T], so evaluating it can never overflow.
  for (size_t i = 0; i < durations.size(); ++i) {
    if (durations[i] > kMaxPieceDuration)
      throw std::invalid_argument("Trajectory: piece " + std::to_string(i) + " lasts " + std::to_string(durations[i]) +
                                  " s (limit " + std::to_string(kMaxPieceDuration) + " s)");
    for (int d = 0; d < kDims; ++d) {
      double bound = 0.0, pw = 1.0;
      for (int k = 0; k <= order; ++k, pw *= durations[i])
        bound += std::abs(coefficients[(i * kDims + d) * (order + 1) + k]) * pw;
      if (!(bound <= kMaxValue))
        throw std::invalid_argument("Trajectory: piece " + std::to_string(i) + " reaches beyond |" +
                                    std::to_string(kMaxValue) + "| (absurd coefficients)");
    }
  }
  t0_ = t0;
  order_ = order;
  durations_ = std::move(durations);
  coefficients_ = std::move(coefficients);
  id_ = g_next_id++;
  finalize();
}

void Trajectory::reset(double t0, int order, int pieces) {
  t0_ = t0;
  order_ = order;
  durations_.resize(pieces);
  starts_.resize(pieces);
  coefficients_.resize(static_cast<size_t>(pieces) * kDims * (order + 1));
  id_ = g_next_id++;
}

void Trajectory::finalize() {
  starts_.resize(durations_.size());
  double acc = 0.0;
  for (size_t i = 0; i < durations_.size(); ++i) {
    starts_[i] = acc;
    acc += durations_[i];
  }
  total_ = acc;
}

int Trajectory::pieceAt(double t, double* local) const {
  const double r = std::clamp(t - t0_, 0.0, total_);
  // Last piece whose start is <= r.
  int i = static_cast<int>(std::upper_bound(starts_.begin(), starts_.end(), r) - starts_.begin()) - 1;
  i = std::clamp(i, 0, pieces() - 1);
  *local = std::min(r - starts_[i], durations_[i]);
  return i;
}

Eigen::Vector3d Trajectory::pieceDerivative(int piece, double s, int k) const {
  return {evalDim(piece, 0, s, k), evalDim(piece, 1, s, k), evalDim(piece, 2, s, k)};
}

Eigen::Vector3d Trajectory::derivative(double t, int k) const {
  if (empty() || held(t, k)) return Eigen::Vector3d::Zero();
  double s;
  const int i = pieceAt(t, &s);
  return pieceDerivative(i, s, k);
}

double Trajectory::yaw(double t, int k) const {
  if (empty() || held(t, k)) return 0.0;
  double s;
  const int i = pieceAt(t, &s);
  return evalDim(i, kYaw, s, k);
}

FlatReference Trajectory::reference(double t) const {
  FlatReference ref;
  ref.t = t;
  if (empty()) return ref;
  const double r = t - t0_;
  double s;
  const int i = pieceAt(t, &s);
  ref.p = pieceDerivative(i, s, 0);
  ref.yaw = evalDim(i, kYaw, s, 0);
  if (r >= -kTimeEps && r <= total_ + kTimeEps) {
    ref.v = pieceDerivative(i, s, 1);
    ref.a = pieceDerivative(i, s, 2);
    ref.j = pieceDerivative(i, s, 3);
    ref.yaw_rate = evalDim(i, kYaw, s, 1);
  }
  return ref;
}

std::vector<FlatReference> Trajectory::sample(double dt, double span) const {
  std::vector<FlatReference> out;
  const double total = std::min(total_, span);
  if (empty() || !(dt > 0.0) || !(total / dt <= kMaxSamples)) return out;  // bounded work (NaN refused)
  const int n = static_cast<int>(std::floor(total / dt + 1e-9));
  out.reserve(n + 2);
  for (int k = 0; k <= n; ++k) out.push_back(reference(t0_ + k * dt));
  if (n * dt < total - 1e-12) out.push_back(reference(t0_ + total));
  return out;
}

}  // namespace dr
