// Piecewise polynomial trajectory in x, y, z and yaw (world frame), the common currency of the planners
// (thesis ch. 5): piece i runs over local time s in [0, durations[i]] and starts at t0 + sum(durations[0..i-1])
// (absolute s). Coefficient layout is the PolynomialTrajectory message's: piece-major, then dimension (x, y, z,
// yaw), then c_0..c_order of p(s) = sum c_k s^k.
#pragma once
#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

#include "common/types.h"

namespace dr {

// Evaluates the k-th derivative of sum c_i s^i (degree `order`) at s (Horner).
double polyDerivative(const double* c, int order, double s, int k);

class Trajectory {
 public:
  static constexpr int kDims = 4;  // x, y, z, yaw
  static constexpr int kYaw = 3;

  // Limits of a trajectory built from outside data (a message): pieces of at most kMaxPieceDuration s
  // whose position and yaw stay within kMaxValue (m, rad).
  static constexpr double kMaxPieceDuration = 1e4, kMaxValue = 1e6;

  Trajectory() = default;
  // Throws std::invalid_argument on size mismatch, non-positive or non-finite durations, or values
  // beyond the limits above.
  Trajectory(double t0, int order, std::vector<double> durations, std::vector<double> coefficients);

  // Resizes to `pieces` pieces of degree `order` (coefficients to be written through coeffs()); a new id().
  void reset(double t0, int order, int pieces);
  double* coeffs(int piece, int dim) { return &coefficients_[index(piece, dim)]; }
  const double* coeffs(int piece, int dim) const { return &coefficients_[index(piece, dim)]; }
  void setDuration(int piece, double T) { durations_[piece] = T; }  // for every piece after reset()
  void finalize();                        // recomputes piece start times and the total

  bool empty() const { return durations_.empty(); }
  int order() const { return order_; }
  int pieces() const { return static_cast<int>(durations_.size()); }
  double t0() const { return t0_; }
  double duration() const { return total_; }
  double endTime() const { return t0_ + total_; }
  const std::vector<double>& durations() const { return durations_; }
  const std::vector<double>& coefficients() const { return coefficients_; }
  // Changes whenever the trajectory is rebuilt (reset or constructed); kept by copies.
  uint64_t id() const { return id_; }

  // Piece containing absolute time t (clamped to the trajectory), with its local time.
  int pieceAt(double t, double* local) const;
  // k-th time derivative (k >= 0) of the position at absolute time t, clamped to
  // [t0, t0 + duration]; outside that range the end state is held (derivatives 0).
  Eigen::Vector3d derivative(double t, int k) const;
  Eigen::Vector3d position(double t) const { return derivative(t, 0); }
  double yaw(double t, int k = 0) const;
  // Position, velocity, acceleration, jerk, yaw and yaw rate at t (the reference the controller tracks).
  FlatReference reference(double t) const;
  // One reference every dt from t0 to the end (the end included); empty if dt is not positive or the
  // trajectory would need more than kMaxSamples samples.
  static constexpr double kMaxSamples = 1e6;
  std::vector<FlatReference> sample(double dt, double span = 1e300) const;  // over the first span s
  // State at the start / end of piece i (local time 0 / T_i), derivative k.
  Eigen::Vector3d pieceDerivative(int piece, double s, int k) const;

 private:
  size_t index(int piece, int dim) const { return (static_cast<size_t>(piece) * kDims + dim) * (order_ + 1); }
  double evalDim(int piece, int dim, double s, int k) const { return polyDerivative(coeffs(piece, dim), order_, s, k); }
  // Whether derivative k > 0 at t is held at zero: t outside [t0, t0 + duration] (up to rounding).
  bool held(double t, int k) const { return k > 0 && (t - t0_ < -kTimeEps || t - t0_ > total_ + kTimeEps); }
  static constexpr double kTimeEps = 1e-9;  // s: t0 + duration rounds; still inside

  double t0_ = 0.0;
  int order_ = 0;
  double total_ = 0.0;
  uint64_t id_ = 0;
  std::vector<double> durations_;
  std::vector<double> starts_;  // local start of each piece (relative to t0)
  std::vector<double> coefficients_;
};

}  // namespace dr
