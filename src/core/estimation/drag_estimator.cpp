#include "estimation/drag_estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dr {

DragEstimator::DragEstimator(const DragEstimatorParams& p) : p_(p), planned_(p.prior) {
  if (!(p.prior >= 0.0) || !(p.prior_std > 0.0) || !(p.force_std > 0.0) || !(p.step > 0.0) || !(p.hold >= 0.0))
    throw std::invalid_argument("DragEstimator: prior and hold >= 0; prior_std, force_std and step > 0");
}

void DragEstimator::add(const Eigen::Vector3d& accel_body, const Eigen::Vector3d& v, const Eigen::Quaterniond& q) {
  const Eigen::Vector2d u = (v.norm() * (q.conjugate() * v)).head<2>();
  const Eigen::Vector2d f = accel_body.head<2>();
  if (!u.allFinite() || !f.allFinite()) return;
  const double var = p_.force_std * p_.force_std;
  fu_ -= f.dot(u) / var;
  uu_ += u.squaredNorm() / var;
}

double DragEstimator::info() const { return 1.0 / (p_.prior_std * p_.prior_std) + uu_; }

double DragEstimator::stdDev() const { return 1.0 / std::sqrt(info()); }

double DragEstimator::planned(double t) {
  const double e = estimate();
  double c = planned_;
  if (std::abs(e - planned_) > 0.75 * p_.step && (planned_ != p_.prior || std::abs(e - p_.prior) > 3.0 * stdDev()))
    c = std::max(0.0, p_.prior + p_.step * std::round((e - p_.prior) / p_.step));
  if (c == planned_) {
    has_candidate_ = false;
  } else if (!has_candidate_ || c != candidate_) {
    has_candidate_ = true, candidate_ = c, since_ = t;
  }
  if (has_candidate_ && t - since_ >= p_.hold) planned_ = candidate_, has_candidate_ = false;
  return planned_;
}

}  // namespace dr
