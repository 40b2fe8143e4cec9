// The beacons' pixel noise, estimated from the frames themselves (shared by the gate perception filter and the VIO
// estimator). A view of a gate's four markers over-determines the gate's pose relative to the camera (8
// coordinates, 6 unknowns): the residual of the least-squares fit of that pose is the pixels' own noise, whatever
// the vehicle's pose error (which moves the gate rigidly, and the fit absorbs it); for Gaussian noise of sigma per
// coordinate its square is sigma^2 chi2(2). The estimate: the median of the last `window` views' squared residuals
// over chi2(2)'s median 2 ln 2 (a view with a wrong marker is an outlier the median ignores, up to half of them),
// pooled on the log scale with the prior (as prior_views views), never below floor_std.
#pragma once
#include <Eigen/Dense>
#include <vector>

#include "common/camera.h"

namespace dr {

struct PixelNoiseParams {
  double prior_std = 1.0;    // px per coordinate, before any view
  double prior_views = 2.0;  // the prior's weight, in views
  int window = 256;          // views the median is taken over
  double floor_std = 0;      // px, the least noise pixels carry (their rounding)
};

// px, the std of float32 rounding of a coordinate up to half the image's size (FlightGoggles' IRMarker carries
// float32): 8.8e-6 px for 1024 x 768.
double float32PixelStd(const CameraIntrinsics& camera);

// Least-squares rigid motion (R <- Exp(d) R, t) of the points X so that R X + t project onto the pixels, by Gauss-Newton
// from R, t as given. The squared pixel residual at the fit; +inf if a point is not in front of the camera.
double rigidFit(const CameraIntrinsics& camera, const std::vector<Eigen::Vector3d>& X,
                const std::vector<Eigen::Vector2d>& pixels, Eigen::Matrix3d* R, Eigen::Vector3d* t, int iterations = 8);

class PixelNoise {
 public:
  explicit PixelNoise(const PixelNoiseParams& params);
  // One view of a gate: the camera-frame points the estimate predicts for its markers and their pixels. Four markers
  // give a sample (fewer fix no residual): true if taken.
  bool addView(const CameraIntrinsics& camera, const std::vector<Eigen::Vector3d>& points_camera,
               const std::vector<Eigen::Vector2d>& pixels);
  double variance() const;  // px^2 per coordinate

 private:
  PixelNoiseParams params_;
  std::vector<double> residuals_;  // the last `window` views' squared residuals (a ring)
  long views_ = 0;
  mutable double variance_ = -1;  // cached until the next view
};

}  // namespace dr
