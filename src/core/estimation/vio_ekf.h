// Visual-inertial estimator without ground truth (estimator mode `vio`): an error-state EKF over the drone
// (imu_step.h's state) and the offsets of the gates the map gives as uncertain (priors from their perturbation
// bounds), propagated with the IMU and corrected with the IR beacons' reprojection residuals (each marker a known
// corner of a gate: fixed gates are exact landmarks, perturbed ones are estimated jointly) and the downward
// rangefinder (height over a flat floor at z = 0). Beacon frames arrive a frame after their render: every IMU step
// is kept for buffer_duration, a frame corrects the step it was rendered at and the steps after it are propagated
// again. Outliers (mislabelled markers, a ray on a gate bar) fail Mahalanobis tests: a gate's markers together,
// then each leave-one-out subset. divergence_frames frames in a row whose every visible gate fails, or a position
// std above max_position_std, mark the filter diverged (latched): the racer stops trusting it (fail-safe hover).
// Error state: [dp dv dtheta dba dbg | g_1 .. g_n], g_i = (dx, dy, dz, yaw) of the i-th uncertain gate:
// corner' = Rz(yaw) (corner - centre) + centre + d.
#pragma once
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "estimation/imu_step.h"
#include "common/camera.h"
#include "common/pixel_noise.h"

namespace dr {

struct VioEkfParams {
  ImuNoise imu;  // the IMU's white noise (vehicle yaml) and the filter's bias walks
  double gravity = 0;
  double init_position_std = 0, init_attitude_std = 0, init_velocity_std = 0;
  double init_accel_bias_std = 0, init_gyro_bias_std = 0;
  double gate_prior_scale = 0;  // gate offset prior std = scale x bound (uniform within the bound: 1/sqrt(3))
  // Beacons: px per coordinate, the markers' noise, estimated from the frames (common/pixel_noise.h) from this
  // prior weighing pixel_noise_prior_views views, or (pixel_noise_fixed) this always.
  double pixel_std = 0;
  double pixel_noise_prior_views = 2.0;
  bool pixel_noise_fixed = false;
  double model_pixel_std = 0;  // px, estimated: the filter's own model error, added in quadrature to the estimate
  double min_marker_depth = 0;   // m, markers nearer along the optical axis are not used
  double chi2_scale = 0;         // a gate's markers are rejected above chi2_scale x the chi2 quantile at p = 0.001
  double range_variance = 0;     // m^2, rangefinder
  double range_max = 0;          // m, readings at or beyond are not used
  double range_max_tilt = 0;     // rad, body z farther than this from vertical: not used
  double range_gate_chi2 = 0;    // squared normalised innovation above this: rejected (gate bar, wall)
  double buffer_duration = 0;    // s
  double max_imu_dt = 0;         // s, a larger IMU gap is not integrated
  int divergence_frames = 0;     // frames in a row with every visible gate rejected
  int gate_reset_frames = 0;     // a perturbed gate rejected this many frames in a row gets its prior back
  double gate_refit_radius = 0;  // m: and is re-fitted to a four-marker view if that puts it this close to nominal
  double max_position_std = 0;   // m
};

class VioEkf {
 public:
  using Params = VioEkfParams;
  static constexpr int kDrone = 15, kGate = 4;

  struct MapGate {
    std::string name;
    GateCorners corners;  // nominal
      // Bounds of the perturbation: |dx|, |dy|, |dz| m, |yaw| rad. All zero: a fixed landmark.
    Eigen::Vector4d bound = Eigen::Vector4d::Zero();
  };
  struct GateState {
    std::string name;
    GateCorners corners;      // estimated
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // m^2, of the centre relative to the drone (world axes)
    double std = 0;           // m, its largest std per world axis
    uint32_t accepted = 0, rejected = 0;  // frames whose markers of this gate were used / rejected
  };
  struct Stats {  // markers: used, failing the Mahalanobis test, malformed or of no map gate
    uint64_t markers_used = 0, markers_rejected = 0, markers_ignored = 0, ranges_used = 0, ranges_rejected = 0;
  };

  VioEkf(const Params& params, const CameraIntrinsics& camera, const Eigen::Isometry3d& T_body_camera,
         const std::vector<MapGate>& gates);

  // The known start pose, at rest (FlightGoggles sends IMU only once armed), or moving at v.
  void initialize(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                  const Eigen::Vector3d& v = Eigen::Vector3d::Zero());
  bool initialized() const { return !buffer_.empty(); }
  // Inputs; false (with why) if not used.
  bool onImu(double t, const Eigen::Vector3d& accel_body, const Eigen::Vector3d& gyro_body, std::string* why = nullptr);
  bool onMarkers(double t, const std::vector<MarkerPixel>& markers, std::string* why = nullptr);
  bool onRange(double t, double range, std::string* why = nullptr);  // m along body -z; inf = nothing in range

  // Newest state (requires initialized()).
  double time() const { return buffer_.back().t; }
  Eigen::Vector3d position() const { return buffer_.back().p; }
  Eigen::Vector3d velocity() const { return buffer_.back().v; }
  Eigen::Quaterniond orientation() const { return buffer_.back().q; }
  Eigen::Vector3d bodyRate() const { return buffer_.back().w - buffer_.back().bg; }  // latest gyro minus its bias
  Eigen::Vector3d accelBias() const { return buffer_.back().ba; }
  Eigen::Matrix<double, 15, 15> droneCovariance() const { return buffer_.back().P.topLeftCorner<15, 15>(); }
  const Eigen::MatrixXd& covariance() const { return buffer_.back().P; }
  // Gates of the map in map order (fixed ones too, with std 0).
  std::vector<GateState> gates() const;
  bool gate(const std::string& name, GateState* out) const;  // false if not in the map
  bool diverged() const { return !divergence_.empty(); }
  const std::string& divergence() const { return divergence_; }  // why, "" if not
  const Stats& stats() const { return stats_; }
  int dimension() const { return dim_; }
  // px, the markers' noise used now
  double pixelStd() const {
    return params_.pixel_noise_fixed ? params_.pixel_std
                                     : std::sqrt(pixel_noise_.variance() + params_.model_pixel_std * params_.model_pixel_std);
  }

 private:
  struct Node {
    double t = 0;
    Eigen::Vector3d p, v, ba, bg, f, w;
    Eigen::Quaterniond q;
    Eigen::VectorXd g;  // gate offsets, 4 per uncertain gate
    Eigen::MatrixXd P;
    bool has_imu = false;
  };
  struct Landmark {
    GateCorners offsets;      // nominal corner - nominal centre
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // nominal
    int index = -1;           // first error-state index of its offset, -1 if fixed
  };
  void propagate(const Node& s, double t_next, Node* out) const;
  GateCorners corners(const Node& s, int gate) const;
  // One gate's markers at node s: residuals and Jacobian; false if none usable.
  bool linearize(const Node& s, int gate, const std::vector<const MarkerPixel*>& m, Eigen::VectorXd* r,
                 Eigen::MatrixXd* H) const;
  double nis(const Node& s, const Eigen::VectorXd& r, const Eigen::MatrixXd& H, double var) const;
  bool correct(Node* s, const Eigen::VectorXd& r, const Eigen::MatrixXd& H, double var) const;
  // The same for one gate's markers, iterated: re-linearised at each step's estimate.
  bool correctMarkers(Node* s, int gate, const std::vector<const MarkerPixel*>& m, double var) const;
  // The gate's offset alone fitted to four markers (Gauss-Newton, the drone held); false, s untouched, if the fit
  // lies beyond gate_refit_radius or fails the innovation test.
  bool refitGate(Node* s, int gate, const std::vector<const MarkerPixel*>& m, double var) const;
  void inject(Node* s, const Eigen::VectorXd& dx) const;  // the error state dx into s (not P)
  static bool finite(const Node& s);
  void checkHealth();

  Params params_;
  CameraIntrinsics camera_;
  Eigen::Matrix3d R_body_camera_;
  std::vector<MapGate> map_;
  std::vector<Landmark> landmarks_;
  std::map<std::string, int> by_name_;
  std::vector<uint32_t> accepted_, rejected_, rejected_in_row_;
  int dim_ = kDrone;
  std::deque<Node> buffer_;
  Stats stats_;
  PixelNoise pixel_noise_;
  int failed_frames_ = 0;
  std::string divergence_;  // "" until diverged (latched)
};

}  // namespace dr
