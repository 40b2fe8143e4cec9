#include "common/pixel_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/so3.h"

namespace dr {

double float32PixelStd(const CameraIntrinsics& camera) {
  // A float32 holds 24 significant bits: below 2^k its spacing is 2^(k - 24), its rounding uniform over one spacing.
  // Coordinates under half the image's size round to at most that spacing (those above it, twice as coarse).
  const double half = 0.5 * std::max(camera.width, camera.height);
  return std::exp2(std::ceil(std::log2(std::max(half, 1.0))) - 24.0) / std::sqrt(12.0);
}

double rigidFit(const CameraIntrinsics& cam, const std::vector<Eigen::Vector3d>& X,
                const std::vector<Eigen::Vector2d>& pixels, Eigen::Matrix3d* R, Eigen::Vector3d* t, int iterations) {
  const double inf = std::numeric_limits<double>::infinity();
  auto residual = [&](const Eigen::Matrix3d& Ri, const Eigen::Vector3d& ti, Eigen::Matrix<double, 6, 6>* H,
                      Eigen::Matrix<double, 6, 1>* g) {
    double sq = 0;
    if (H) H->setZero(), g->setZero();
    for (size_t i = 0; i < X.size(); ++i) {
      const Eigen::Vector3d rx = Ri * X[i], pc = rx + ti;
      if (!(pc.z() > 1e-6)) return inf;
      const Eigen::Vector2d r = cam.project(pc) - pixels[i];
      sq += r.squaredNorm();
      if (!H) continue;
      const Eigen::Matrix<double, 2, 3> Jp = cam.projectJacobian(pc);
      Eigen::Matrix<double, 2, 6> J;
      J.leftCols<3>() = -Jp * skew(rx);  // d pc / d theta = -[R X]x
      J.rightCols<3>() = Jp;
      *H += J.transpose() * J;
      *g += J.transpose() * r;
    }
    return sq;
  };
  Eigen::Matrix<double, 6, 6> H;
  Eigen::Matrix<double, 6, 1> g;
  for (int it = 0; it < iterations; ++it) {
    if (!std::isfinite(residual(*R, *t, &H, &g))) return inf;
    const Eigen::Matrix<double, 6, 1> d = -H.ldlt().solve(g);
    if (!d.allFinite()) break;
    *R = expq(d.head<3>()).toRotationMatrix() * *R;
    *t += d.tail<3>();
    if (d.norm() < 1e-12) break;
  }
  return residual(*R, *t, nullptr, nullptr);
}

PixelNoise::PixelNoise(const PixelNoiseParams& params) : params_(params) {
  if (!(params.prior_std > 0) || !(params.prior_views >= 0) || params.window < 1 || !(params.floor_std >= 0))
    throw std::invalid_argument("PixelNoise: prior_std > 0, prior_views >= 0, window >= 1, floor_std >= 0 required");
}

bool PixelNoise::addView(const CameraIntrinsics& camera, const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector2d>& pixels) {
  if (points.size() != 4 || pixels.size() != 4) return false;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  const double sq = rigidFit(camera, points, pixels, &R, &t);
  if (std::isnan(sq)) return false;  // +inf (the fit went behind the camera) counts: an outlier the median ignores
  const size_t w = static_cast<size_t>(params_.window);
  if (residuals_.size() < w) residuals_.push_back(sq);
  else residuals_[static_cast<size_t>(views_) % w] = sq;
  ++views_;
  variance_ = -1;
  return true;
}

double PixelNoise::variance() const {
  if (variance_ >= 0) return variance_;
  const double floor = params_.floor_std * params_.floor_std, prior = params_.prior_std * params_.prior_std;
  double v = prior;
  if (!residuals_.empty()) {
    std::vector<double> r = residuals_;
    const size_t mid = r.size() / 2;
    std::nth_element(r.begin(), r.begin() + mid, r.end());
    const double median = std::max(r[mid] / (2.0 * std::log(2.0)), floor);
    const double n = static_cast<double>(views_), n0 = params_.prior_views;
    v = std::exp((n0 * std::log(prior) + n * std::log(median)) / (n0 + n));
  }
  variance_ = std::max(v, floor);
  return variance_;
}

}  // namespace dr
