// Gate perception (thesis sec. 6.2): one PnP measurement per gate and frame from its IR markers, then a per-gate
// filter: a trust ball around the current estimate and a moving average g = alpha g_prev + (1 - alpha) g_new (or
// the filters beyond the thesis, GatePerceptionParams::filter). No ROS; the node feeds it. Frames: common/camera.h.
#pragma once
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "common/camera.h"
#include "common/config.h"
#include "common/pixel_noise.h"
#include "common/types.h"

namespace dr {

// All gates of a nominal-locations file: `<name>: {nominal_location: [[x,y,z] x4], ...}` (any name).
std::map<std::string, GateCorners> loadNominalGates(const YamlFile& file);

// One accepted-by-PnP measurement of one gate (before the trust ball).
struct GateMeasurement {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // world, m
  double yaw = 0.0;                  // rad, rotation about world z w.r.t. the nominal gate
  double reprojection_error = 0.0;   // px, RMS over the markers used
  double distance = 0.0;             // m, camera to gate centre
  int markers = 0;                   // 3 or 4
};

struct GatePerceptionParams {
  double trust_ball_radius = 0;      // m, measurements farther than this from the estimate are rejected
  double moving_average_alpha = 0;   // weight of the previous estimate, [0, 1)
  double max_reprojection_error = 0; // px, RMS, 4-marker PnP solutions above this are rejected
  double min_depth = 0;              // m, every marker must be at least this far in front of the camera
  double max_tilt = 0;               // rad, gates stand upright (perturbations are yaw only)
  bool use_three_markers = false;    // 3 markers: P3P, solution chosen by the prior; false = skip
  double max_prior_angle = 0;        // rad, a solution must be this close to the prior orientation
  bool refine = true;                // refine IPPE's solutions with Levenberg-Marquardt (reprojection error)
  // Filter after the trust ball (docs/perception.md): the thesis's moving average; `kalman`, a per-gate Kalman
  // filter of measurement noise sigma(d) = sigma_min + sigma_per_m2 d^2 from a prior of initial_std around
  // nominal; or `reprojection`, no PnP and no trust ball: a per-gate iterated EKF on the gate's pose error
  // [dc, dtheta about the world axes], the vehicle pose known, corrected by the pixels of every view of
  // >= min_markers markers behind a chi-square test (then leave-one-out); reset_after_rejections views rejected
  // in a row give the gate its prior covariance back.
  enum class Filter { MovingAverage, Kalman, Reprojection };
  Filter filter = Filter::MovingAverage;
  double initial_std = 1.5;          // m, Kalman / reprojection prior around the nominal centre
  double sigma_min = 0.02;           // m
  double sigma_per_m2 = 0.001;       // 1/m
  // reprojection: the markers' pixel noise per coordinate, estimated from the frames (common/pixel_noise.h) from a
  // prior of pixel_std weighing pixel_noise_prior_views views, or (pixel_noise_fixed) pixel_std always.
  double pixel_std = 1.5;            // px
  double pixel_noise_prior_views = 2.0;
  // px, the least noise a view of 2 or 3 markers counts with (it leaves a direction of the gate's pose unseen).
  double partial_view_pixel_std = 0;
  bool pixel_noise_fixed = false;
  // reprojection: frames over which the odometry's pose error stays alike: each view's pose term counts this
  // many times (1: independent from frame to frame).
  double pose_error_frames = 1.0;
  double initial_yaw_std = 5.0 * M_PI / 180.0;   // rad, reprojection prior of the gate's rotation about world z
  double initial_tilt_std = 2.0 * M_PI / 180.0;  // rad, about the horizontal axes
  int min_markers = 2;               // reprojection: a view of fewer markers of a gate is skipped
  int reset_after_rejections = 10;   // reprojection: consecutive rejected views after which P is reset
  static GatePerceptionParams fromYaml(const YamlFile& file);  // config/perception.yaml
};

class GatePerception {
 public:
  using Params = GatePerceptionParams;
  using Mat6 = Eigen::Matrix<double, 6, 6>;

  struct Estimate {
    std::string name;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  // world, m
    GateCorners corners;             // nominal shape moved by the estimated pose, nominal order
    double yaw = 0.0;                // rad, filtered rotation about world z w.r.t. nominal
    uint32_t accepted = 0;           // measurements that passed PnP checks and the trust ball
    uint32_t rejected = 0;           // measurements rejected by PnP checks or the trust ball
    double last_update = 0.0;        // s, time of the last accepted measurement (0 if none)
    double variance = 0.0;           // m^2, Kalman: of the centre per axis; reprojection: its covariance's largest
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // reprojection: world rotation w.r.t. nominal
    Mat6 covariance = Mat6::Zero();  // reprojection: [dc, dtheta]
    uint32_t rejected_in_row = 0;    // reprojection: consecutive rejected views
    bool joint = false;              // set by setJoint (the VIO estimator's gate), not by this filter
  };

  struct Stats {  // counters over all frames
    uint64_t ignored_markers = 0;    // gate not on the course (or unknown)
    uint64_t malformed_markers = 0;  // id outside 1..4, duplicate id, non-finite pixel
    uint64_t skipped_gates = 0;      // too few usable markers for a measurement
    uint64_t rejected_frames = 0;    // non-finite time or vehicle pose: the frame is not used
    uint64_t covariance_resets = 0;  // reprojection: gates given their prior covariance back
    uint64_t bad_pose_covariances = 0;  // frames whose pose covariance was not finite or had a negative variance
  };

  // Throws std::invalid_argument if a race gate has no nominal corners or an input is not finite.
  GatePerception(const Params& params, const CameraIntrinsics& camera, const Eigen::Isometry3d& T_body_camera,
                 const std::map<std::string, GateCorners>& nominal_gates, const std::vector<std::string>& race_gates);

  // One camera frame at time t with the vehicle pose (body -> world) at that time.
  // pose_covariance: the odometry's, of [position (world), attitude (body rotation vector)]; the
  // reprojection filter adds what it does to the markers' pixels to their noise (zero: pixel_std alone).
  void update(double t, const std::vector<MarkerPixel>& markers, const Eigen::Vector3d& p_world_body,
              const Eigen::Quaterniond& q_world_body, const Mat6& pose_covariance = Mat6::Zero());

  // PnP on one gate's markers (no filter), its estimate the prior choosing among the PnP solutions; false (why) if
  // the view is rejected.
  bool measure(const std::string& gate, const std::vector<MarkerPixel>& gate_markers,
               const Eigen::Isometry3d& T_world_camera, GateMeasurement* out, std::string* why = nullptr) const;

  // Estimator mode vio: the gate as the VIO filter estimates it jointly with the drone (corners, std of
  // the centre in m, frames used / rejected). Replaces this filter's estimate; false if not a race gate.
  bool setJoint(const std::string& name, const GateCorners& corners, double std, uint32_t accepted,
                uint32_t rejected, double t);

  // One per race gate, in the order of first appearance in the race (a gate passed again has one estimate).
  const std::vector<Estimate>& estimates() const { return estimates_; }
  const Estimate* estimate(const std::string& name) const;  // nullptr if not a race gate
  // m, how far the estimate's centre may still be off, per axis: initial_std before any accepted view; then the
  // filter's standard deviation, or for the moving average the prior's remaining weight alpha^n times initial_std.
  double uncertainty(const Estimate& e) const;
  const Stats& stats() const { return stats_; }
  // px, the markers' noise the reprojection filter uses now
  double pixelStd() const { return params_.pixel_noise_fixed ? params_.pixel_std : std::sqrt(pixel_noise_.variance()); }
  const Params& params() const { return params_; }

  // e.g. from camera_info / tf; a non-finite or degenerate value is refused (false) and the old one kept.
  bool setCamera(const CameraIntrinsics& camera);
  const CameraIntrinsics& camera() const { return camera_; }
  bool setBodyToCamera(const Eigen::Isometry3d& T_body_camera);

 private:
  struct Gate {
    Eigen::Vector3d nominal_center = Eigen::Vector3d::Zero();
    GateCorners offsets;  // nominal corner - nominal centre (the gate's shape, world axes)
  };
  void applyEstimate(Estimate* e, const Gate& g) const;
  // Filter reprojection: one view of one gate (unique ids). False if rejected.
  bool updateReprojection(Estimate* e, const Gate& g, const std::vector<MarkerPixel>& markers,
                          const Eigen::Isometry3d& T_world_camera, const Mat6& pose_covariance, double pixel_variance);
  // A view of all four markers of a gate, against the estimate: a sample of the pixels' noise.
  void addNoiseSample(const Estimate& e, const Gate& g, const std::vector<MarkerPixel>& markers,
                      const Eigen::Isometry3d& T_world_camera);

  Params params_;
  CameraIntrinsics camera_;
  Eigen::Isometry3d T_body_camera_;
  std::map<std::string, Gate> gates_;      // race gates only
  std::map<std::string, size_t> index_;    // race gate -> position in estimates_
  std::vector<Estimate> estimates_;
  Stats stats_;
  PixelNoise pixel_noise_;
};

// The pose a beacon frame was rendered at (frames arrive camera.latency after their render): of the odometry states
// kept (t = message stamp), the one nearest to the frame's stamp t (the latest on a tie), or nullptr when none is
// within max_gap s.
struct PoseSample {
  VehicleState state;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // as update()'s
};
const PoseSample* poseNearest(const std::deque<PoseSample>& history, double t, double max_gap);

}  // namespace dr
