#include "perception/gate_perception.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <stdexcept>

#include "common/chi2.h"
#include "common/so3.h"

namespace dr {

namespace {
// Gauss-Newton on the reprojection error (rigidFit). OpenCV's solvePnPRefineLM does the same but costs ~300 us
// for 4 points (generic projectPoints Jacobians); this is ~2 us.
void refinePose(const CameraIntrinsics& cam, const std::vector<Eigen::Vector3d>& X,
                const std::vector<Eigen::Vector2d>& px, cv::Mat* rvec, cv::Mat* tvec) {
  cv::Mat Rcv;
  cv::Rodrigues(*rvec, Rcv);
  Eigen::Matrix3d R;
  cv::cv2eigen(Rcv, R);
  Eigen::Vector3d t(tvec->at<double>(0), tvec->at<double>(1), tvec->at<double>(2));
  if (!R.allFinite() || !t.allFinite() || !std::isfinite(rigidFit(cam, X, px, &R, &t))) return;
  cv::eigen2cv(R, Rcv);
  cv::Rodrigues(Rcv, *rvec);
  *tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
}
}  // namespace

std::map<std::string, GateCorners> loadNominalGates(const YamlFile& file) {
  std::map<std::string, GateCorners> gates;
  for (const std::string& name : file.keys()) {
    const YAML::Node n = file.node()[name];
    if (!n.IsMap() || !n["nominal_location"]) continue;  // any gate name, as FlightGoggles' files
    gates[name] = readGateCorners(file.child(name), "nominal_location");  // the course loader's rules
  }
  return gates;
}

GatePerceptionParams GatePerceptionParams::fromYaml(const YamlFile& file) {
  const YamlFile y = file.child("gate_perception");
  GatePerceptionParams p;
  p.trust_ball_radius = y.getDouble("trust_ball_radius", 0.01, 100.0);
  p.moving_average_alpha = y.getDouble("moving_average_alpha", 0.0, 0.999);
  p.max_reprojection_error = y.getDouble("max_reprojection_error", 0.01, 1000.0);
  p.min_depth = y.getDouble("min_depth", 0.0, 100.0);
  p.max_tilt = y.getDouble("max_tilt_deg", 0.0, 90.0) * kDeg;
  p.use_three_markers = y.getBool("use_three_markers");
  p.max_prior_angle = y.getDouble("max_prior_angle_deg", 0.0, 180.0) * kDeg;
  p.refine = y.getBool("refine");
  using F = GatePerceptionParams::Filter;
  if (y.has("filter")) {  // optional: the struct's default
    const std::string filter = y.getEnum("filter", {"moving_average", "kalman", "reprojection"});
    p.filter = filter == "kalman" ? F::Kalman : filter == "reprojection" ? F::Reprojection : F::MovingAverage;
  }
  // The selected filter's keys are required; the others' default (a test or tool may switch filters).
  const bool rep = p.filter == F::Reprojection, kal = p.filter == F::Kalman;
  auto num = [&](const char* key, bool needed, double* v, double lo, double hi, double unit = 1.0) {
    *v = (needed ? y.getDouble(key, lo, hi) : y.getDouble(key, *v / unit, lo, hi)) * unit;
  };
  num("initial_std", rep || kal, &p.initial_std, 0.01, 100.0);  // moving average: for uncertainty() only
  num("sigma_min", kal, &p.sigma_min, 1e-4, 10.0);
  num("sigma_per_m2", kal, &p.sigma_per_m2, 0.0, 1.0);
  num("pixel_std", rep, &p.pixel_std, 0.01, 100.0);
  p.pixel_noise_fixed = y.getEnum("pixel_noise", p.pixel_noise_fixed ? "fixed" : "estimated", {"estimated", "fixed"}) == "fixed";
  num("pixel_noise_prior_views", false, &p.pixel_noise_prior_views, 0.0, 1e6);
  num("partial_view_pixel_std", false, &p.partial_view_pixel_std, 0.0, 100.0);
  num("pose_error_frames", false, &p.pose_error_frames, 1.0, 1e4);
  num("initial_yaw_std_deg", rep, &p.initial_yaw_std, 0.01, 180.0, kDeg);
  num("initial_tilt_std_deg", rep, &p.initial_tilt_std, 0.01, 90.0, kDeg);
  p.min_markers = rep ? y.getInt("min_markers", 1, 4) : y.getInt("min_markers", p.min_markers, 1, 4);
  p.reset_after_rejections = rep ? y.getInt("reset_after_rejections", 1, 1000000)
                                 : y.getInt("reset_after_rejections", p.reset_after_rejections, 1, 1000000);
  return p;
}

GatePerception::GatePerception(const Params& params, const CameraIntrinsics& camera,
                               const Eigen::Isometry3d& T_body_camera,
                               const std::map<std::string, GateCorners>& nominal_gates,
                               const std::vector<std::string>& race_gates)
    : params_(params),
      camera_(camera),
      T_body_camera_(T_body_camera),
      pixel_noise_({params.pixel_std > 0 ? params.pixel_std : 1.0, params.pixel_noise_prior_views, 256,
                    float32PixelStd(camera)}) {
  if (!T_body_camera.matrix().allFinite()) throw std::invalid_argument("T_body_camera is not finite");
  for (const std::string& name : race_gates) {
    auto it = nominal_gates.find(name);
    if (it == nominal_gates.end()) throw std::invalid_argument("race gate '" + name + "' has no nominal corners");
    if (index_.count(name)) continue;  // a gate the race passes again (laps, figure-eights): one estimate
    Gate g;
    for (const auto& c : it->second) {
      if (!c.allFinite()) throw std::invalid_argument("gate '" + name + "' has a non-finite corner");
      g.nominal_center += c / 4.0;
    }
    for (int k = 0; k < 4; ++k) g.offsets[k] = it->second[k] - g.nominal_center;
    gates_[name] = g;
    index_[name] = estimates_.size();
    Estimate& e = estimates_.emplace_back();
    e.name = name;
    e.center = g.nominal_center;  // start: nominal
    applyEstimate(&e, g);
  }
}

bool GatePerception::setCamera(const CameraIntrinsics& c) {
  const bool ok = c.width > 0 && c.height > 0 && std::isfinite(c.fx) && std::isfinite(c.fy) && c.fx > 0 && c.fy > 0 &&
                  std::isfinite(c.cx) && std::isfinite(c.cy);
  if (ok) camera_ = c;
  return ok;
}

bool GatePerception::setBodyToCamera(const Eigen::Isometry3d& T) {
  // A rigid transform: finite, with an orthonormal rotation (a NaN or a scaled rotation from a bad tf is refused).
  const bool ok = T.matrix().allFinite() &&
                  (T.linear() * T.linear().transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
                  T.translation().norm() < 10.0;
  if (ok) T_body_camera_ = T;
  return ok;
}

double GatePerception::uncertainty(const Estimate& e) const {
  if (e.joint) return std::sqrt(e.variance);
  if (e.accepted == 0) return params_.initial_std;
  if (params_.filter != GatePerceptionParams::Filter::MovingAverage) return std::sqrt(e.variance);
  return params_.initial_std * std::pow(params_.moving_average_alpha, static_cast<double>(e.accepted));
}

const GatePerception::Estimate* GatePerception::estimate(const std::string& name) const {
  auto it = index_.find(name);
  return it == index_.end() ? nullptr : &estimates_[it->second];
}

bool GatePerception::setJoint(const std::string& name, const GateCorners& corners, double std, uint32_t accepted,
                              uint32_t rejected, double t) {
  auto it = index_.find(name);
  if (it == index_.end() || !(std >= 0) || !std::isfinite(std)) return false;
  for (const auto& c : corners)
    if (!c.allFinite()) return false;
  Estimate& e = estimates_[it->second];
  const Gate& g = gates_.at(name);
  e.corners = corners;
  e.center = Eigen::Vector3d::Zero();
  for (const auto& c : corners) e.center += c / 4.0;
  // Yaw w.r.t. nominal from the first corner's offset (gates turn about world z).
  const Eigen::Vector3d a = g.offsets[0], b = corners[0] - e.center;
  e.yaw = std::atan2(a.x() * b.y() - a.y() * b.x(), a.x() * b.x() + a.y() * b.y());
  e.rotation = rotZ(e.yaw);
  if (accepted > e.accepted) e.last_update = t;
  e.accepted = accepted;
  e.rejected = rejected;
  e.variance = std * std;
  e.joint = true;
  return true;
}

void GatePerception::applyEstimate(Estimate* e, const Gate& g) const {
  const Eigen::Matrix3d R = params_.filter == Params::Filter::Reprojection ? e->rotation : rotZ(e->yaw);
  for (int k = 0; k < 4; ++k) e->corners[k] = e->center + R * g.offsets[k];
}

bool GatePerception::measure(const std::string& name, const std::vector<MarkerPixel>& markers,
                             const Eigen::Isometry3d& T_world_camera, GateMeasurement* out, std::string* why) const {
  auto git = gates_.find(name);
  if (git == gates_.end()) return refuse(why, "not a race gate");
  if (!T_world_camera.matrix().allFinite()) return refuse(why, "camera pose is not finite");
  for (const MarkerPixel& m : markers) {
    if (m.id < 1 || m.id > 4) return refuse(why, "marker id " + std::to_string(m.id) + " is not 1..4");
    if (!m.px.allFinite()) return refuse(why, "marker pixel is not finite");
  }
  const Gate& gate = git->second;
  const Estimate& prior = estimates_[index_.at(name)];
  const Eigen::Matrix3d R_prior = rotZ(prior.yaw);

  // id-matched model points: corner offsets in the gate frame (world axes at nominal).
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  std::vector<Eigen::Vector3d> X;  // the same, as Eigen
  std::vector<Eigen::Vector2d> px;
  for (const MarkerPixel& m : markers) {
    const Eigen::Vector3d& o = gate.offsets[m.id - 1];
    X.push_back(o);
    px.push_back(m.px);
    object.emplace_back(o.x(), o.y(), o.z());
    image.emplace_back(m.px.x(), m.px.y());
  }
  const int n = static_cast<int>(object.size());
  if (n < 3 || (n == 3 && !params_.use_three_markers)) return refuse(why, "too few markers");

  cv::Mat K;
  cv::eigen2cv(camera_.K(), K);
  const cv::Mat dist;  // no distortion
  std::vector<cv::Mat> rvecs, tvecs;
  if (n >= 4) {
    // IPPE: analytic pose for >= 4 coplanar points; returns both solutions of the planar
    // ambiguity so the prior can choose (IPPE_SQUARE needs a square in a fixed corner order).
    cv::solvePnPGeneric(object, image, K, dist, rvecs, tvecs, false, cv::SOLVEPNP_IPPE);
  } else {
    // P3P (AP3P): up to 4 solutions; no redundancy to check them, so the prior decides.
    cv::solveP3P(object, image, K, dist, rvecs, tvecs, cv::SOLVEPNP_AP3P);
  }
  const Eigen::Isometry3d& T_wc = T_world_camera;
  bool found = false;
  double best_score = std::numeric_limits<double>::infinity();
  std::string last_reason = "PnP found no solution";
  auto reject = [&](const std::string& reason) { last_reason = reason; };
  auto consider = [&](const cv::Mat& rvec, const cv::Mat& tvec) {
    cv::Mat Rcv;
    cv::Rodrigues(rvec, Rcv);
    Eigen::Matrix3d R_cg;
    cv::cv2eigen(Rcv, R_cg);
    const Eigen::Vector3d t_cg(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    if (!R_cg.allFinite() || !t_cg.allFinite()) return;
    // In front of the camera, and reprojection error.
    double sq = 0.0;
    bool behind = false;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d pc = R_cg * X[i] + t_cg;
      if (pc.z() < params_.min_depth) behind = true;
      sq += (camera_.project(pc) - px[i]).squaredNorm();
    }
    if (behind) return reject("solution behind the camera");
    const double rms = std::sqrt(sq / n);
    if (n >= 4 && rms > params_.max_reprojection_error)
      return reject("reprojection error " + std::to_string(rms) + " px");
    const Eigen::Matrix3d R_wg = T_wc.linear() * R_cg;
    const double tilt = std::acos(std::clamp(R_wg(2, 2), -1.0, 1.0));  // of the gate's up axis: 0 when upright
    if (tilt > params_.max_tilt) return reject("gate tilted " + std::to_string(tilt / kDeg) + " deg");
    const double angle = Eigen::AngleAxisd(R_prior.transpose() * R_wg).angle();
    if (angle > params_.max_prior_angle)
      return reject("solution " + std::to_string(angle / kDeg) + " deg from the prior orientation");
    // 4 markers: the lowest reprojection error wins (IPPE's two solutions are a mirror pair;
    // choosing by the prior picks the mirror whenever the truth is turned from the prior).
    // 3 markers: every P3P solution reprojects exactly, so the one closest to the prior wins.
    const double score = n >= 4 ? rms : angle;
    if (score < best_score) {
      best_score = score;
      found = true;
      out->center = T_wc * t_cg;
      out->yaw = std::atan2(R_wg(1, 0), R_wg(0, 0));
      out->reprojection_error = rms;
      out->distance = t_cg.norm();
      out->markers = n;
    }
  };
  for (size_t s = 0; s < rvecs.size(); ++s) {
    // IPPE minimises an algebraic (homography) error; a few Levenberg-Marquardt steps on the
    // reprojection error make it the maximum-likelihood pose under pixel noise.
    if (n >= 4 && params_.refine) refinePose(camera_, X, px, &rvecs[s], &tvecs[s]);
    consider(rvecs[s], tvecs[s]);
  }
  if (!found && n >= 4) {
    // IPPE breaks down (NaN or a wrong pose) when the gate is seen exactly head-on, where its
    // two solutions merge. Fall back to Levenberg-Marquardt started from the prior pose.
    const Eigen::Matrix3d R_cg0 = T_wc.linear().transpose() * R_prior;
    const Eigen::Vector3d t_cg0 = T_wc.inverse() * prior.center;
    cv::Mat R0, rvec, tvec;
    cv::eigen2cv(R_cg0, R0);
    cv::Rodrigues(R0, rvec);
    tvec = (cv::Mat_<double>(3, 1) << t_cg0.x(), t_cg0.y(), t_cg0.z());
    if (cv::solvePnP(object, image, K, dist, rvec, tvec, true, cv::SOLVEPNP_ITERATIVE)) consider(rvec, tvec);
  }
  if (!found) return refuse(why, last_reason);
  return true;
}

void GatePerception::update(double t, const std::vector<MarkerPixel>& markers, const Eigen::Vector3d& p_world_body,
                            const Eigen::Quaterniond& q_world_body, const Mat6& pose_covariance_in) {
  const double qn = q_world_body.norm();
  if (!p_world_body.allFinite() || !q_world_body.coeffs().allFinite() || !std::isfinite(t) || qn < 0.5 || qn > 2.0) {
    ++stats_.rejected_frames;
    return;
  }
  const Eigen::Isometry3d T_world_camera =
      Eigen::Translation3d(p_world_body) * q_world_body.normalized() * T_body_camera_;
  // A covariance that is not one (not finite, negative variances) is not used: the pixels' noise alone.
  Mat6 pose_covariance = 0.5 * (pose_covariance_in + pose_covariance_in.transpose());
  if (!pose_covariance.allFinite() || (pose_covariance.diagonal().array() < 0.0).any()) {
    ++stats_.bad_pose_covariances;
    pose_covariance.setZero();
  }

  const double pixel_variance = pixelStd() * pixelStd();  // this frame's: its views are samples for the next frames
  // Group by gate; drop markers of gates not on the course, bad ids and duplicate ids.
  std::map<std::string, std::vector<MarkerPixel>> by_gate;
  for (const MarkerPixel& m : markers) {
    if (!gates_.count(m.gate)) ++stats_.ignored_markers;
    else if (m.id < 1 || m.id > 4 || !m.px.allFinite()) ++stats_.malformed_markers;
    else by_gate[m.gate].push_back(m);
  }
  for (auto& [name, ms] : by_gate) {
    std::vector<MarkerPixel> unique;  // two markers that claim one corner: neither is trusted
    for (const auto& m : ms) {
      const auto same = [&](const MarkerPixel& o) { return o.id == m.id; };
      if (std::count_if(ms.begin(), ms.end(), same) == 1) unique.push_back(m);
      else ++stats_.malformed_markers;
    }
    Estimate& e = estimates_[index_.at(name)];
    if (params_.filter == Params::Filter::Reprojection) {
      if (static_cast<int>(unique.size()) < params_.min_markers) {
        ++stats_.skipped_gates;
      } else if (updateReprojection(&e, gates_.at(name), unique, T_world_camera, pose_covariance, pixel_variance)) {
        ++e.accepted;
        e.last_update = t;
      } else {
        ++e.rejected;
      }
      addNoiseSample(e, gates_.at(name), unique, T_world_camera);
      continue;
    }
    if (unique.size() < 3 || (unique.size() == 3 && !params_.use_three_markers)) {
      ++stats_.skipped_gates;
      continue;
    }
    // PnP, then the trust ball (sec. 6.2), written so that a NaN distance fails it.
    GateMeasurement z;
    if (!measure(name, unique, T_world_camera, &z) || !z.center.allFinite() || !std::isfinite(z.yaw) ||
        !((z.center - e.center).norm() <= params_.trust_ball_radius)) {
      ++e.rejected;
      continue;
    }
    double gain = 1.0 - params_.moving_average_alpha;  // moving average (sec. 6.2): g = a g_prev + (1 - a) g_new
    if (params_.filter == Params::Filter::Kalman) {
      if (e.accepted == 0 && e.variance == 0.0) e.variance = params_.initial_std * params_.initial_std;
      const double sigma = params_.sigma_min + params_.sigma_per_m2 * z.distance * z.distance;
      gain = e.variance / (e.variance + sigma * sigma);
      e.variance *= 1.0 - gain;
    }
    e.center += gain * (z.center - e.center);
    e.yaw = wrapAngle(e.yaw + gain * wrapAngle(z.yaw - e.yaw));  // the same gain on the yaw
    applyEstimate(&e, gates_.at(name));
    ++e.accepted;
    e.last_update = t;
  }
}

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

// Pixel residuals (measured - predicted) of the markers `use` and their Jacobian w.r.t. the gate's
// pose error [dc, dtheta] (corner = c + Exp(dtheta) R o); with T_body_camera, G: the same w.r.t. the vehicle's
// pose error. False if a marker is not in front of the camera.
bool gateResiduals(const CameraIntrinsics& cam, const Eigen::Isometry3d& T_camera_world, const Eigen::Vector3d& c,
                   const Eigen::Matrix3d& R, const GateCorners& offsets, const std::vector<MarkerPixel>& markers,
                   const std::vector<int>& use, double min_depth, Eigen::VectorXd* r, Eigen::MatrixXd* H,
                   const Eigen::Isometry3d* T_body_camera = nullptr, Eigen::MatrixXd* G = nullptr) {
  const int k = static_cast<int>(use.size());
  r->resize(2 * k);
  H->resize(2 * k, 6);
  if (G) G->resize(2 * k, 6);
  const Eigen::Matrix3d R_cw = T_camera_world.linear();
  const Eigen::Matrix3d R_cb = G ? Eigen::Matrix3d(T_body_camera->linear().transpose()) : Eigen::Matrix3d::Identity();
  for (int i = 0; i < k; ++i) {
    const MarkerPixel& m = markers[use[i]];
    const Eigen::Vector3d ro = R * offsets[m.id - 1];
    const Eigen::Vector3d pc = T_camera_world * (c + ro);
    if (!(pc.z() > min_depth)) return false;
    const Eigen::Matrix<double, 2, 3> Jp = cam.projectJacobian(pc);
    r->segment<2>(2 * i) = m.px - cam.project(pc);
    H->block<2, 3>(2 * i, 0) = Jp * R_cw;
    H->block<2, 3>(2 * i, 3) = -Jp * R_cw * skew(ro);
    if (G) {
      // The vehicle's pose error [dp world, dtheta body] (R_wb <- R_wb Exp(dtheta)): the marker moves in the
      // body frame by -R_wb^T dp + [x_b]x dtheta.
      const Eigen::Vector3d xb = *T_body_camera * pc;
      G->block<2, 3>(2 * i, 0) = -Jp * R_cw;
      G->block<2, 3>(2 * i, 3) = Jp * R_cb * skew(xb);
    }
  }
  return r->allFinite() && H->allFinite() && (!G || G->allFinite());
}
}  // namespace

bool GatePerception::updateReprojection(Estimate* e, const Gate& g, const std::vector<MarkerPixel>& markers,
                                        const Eigen::Isometry3d& T_world_camera, const Mat6& pose_covariance,
                                        double var_px) {
  if (e->covariance.isZero(0.0)) {
    const double ps = params_.initial_std * params_.initial_std, ts = params_.initial_tilt_std * params_.initial_tilt_std;
    e->covariance.diagonal() << ps, ps, ps, ts, ts, params_.initial_yaw_std * params_.initial_yaw_std;
  }
  const Eigen::Isometry3d T_cw = T_world_camera.inverse();
  const Mat6& P = e->covariance;
  Eigen::VectorXd r;
  Eigen::MatrixXd H, G, noise;
  const bool pose_noise = !pose_covariance.isZero(0.0);
  const double partial_var = params_.partial_view_pixel_std * params_.partial_view_pixel_std;
  // The markers' noise: the pixels' own, plus the pose's error, which moves all markers of the view together.
  auto residuals = [&](const Eigen::Vector3d& c, const Eigen::Matrix3d& R, const std::vector<int>& use,
                       Eigen::MatrixXd* S) {
    if (!gateResiduals(camera_, T_cw, c, R, g.offsets, markers, use, params_.min_depth, &r, &H, &T_body_camera_,
                       pose_noise ? &G : nullptr))
      return false;
    noise.setZero(r.size(), r.size());
    if (pose_noise) noise = params_.pose_error_frames * (G * pose_covariance * G.transpose());
    noise.diagonal().array() += use.size() < 4 ? std::max(var_px, partial_var) : var_px;
    *S = H * P * H.transpose() + noise;
    return true;
  };
  // Mahalanobis distance of the markers `use` at the current estimate, relative to its chi2 quantile.
  auto test = [&](const std::vector<int>& use) {
    Eigen::MatrixXd S;
    if (!residuals(e->center, e->rotation, use, &S)) return std::numeric_limits<double>::infinity();
    const double d2 = r.dot(S.ldlt().solve(r));
    return std::isfinite(d2) ? d2 / chi2Quantile999(2 * static_cast<int>(use.size())) : std::numeric_limits<double>::infinity();
  };
  std::vector<int> use(markers.size());
  for (size_t i = 0; i < markers.size(); ++i) use[i] = static_cast<int>(i);
  if (!(test(use) <= 1.0)) {
    // One wrong marker (mislabelled, reflected) among >= 3: keep the best subset without it, if it passes.
    std::vector<int> best;
    double best_score = 1.0;
    if (use.size() >= 3 && static_cast<int>(use.size()) - 1 >= params_.min_markers) {
      for (size_t drop = 0; drop < use.size(); ++drop) {
        std::vector<int> sub = use;
        sub.erase(sub.begin() + static_cast<long>(drop));
        const double score = test(sub);
        if (score <= best_score) best_score = score, best = sub;
      }
    }
    if (best.empty()) {
      if (use.size() >= 3 && ++e->rejected_in_row >= static_cast<uint32_t>(params_.reset_after_rejections)) {
        // Views that agree with each other but not with the estimate: the estimate is what is wrong.
        e->covariance.setZero();
        e->variance = params_.initial_std * params_.initial_std;
        e->rejected_in_row = 0;
        ++stats_.covariance_resets;
      }
      return false;
    }
    use = best;
  }
  // Iterated EKF: re-linearise the pixels at the updated pose (a gate metres off its prior, seen near).
  Vec6 dx = Vec6::Zero();
  Eigen::MatrixXd K;
  Eigen::Vector3d c = e->center;
  Eigen::Matrix3d R = e->rotation;
  // Re-linearised until a step moves it by less than 1 nm (near-exact pixels fix a gate to well under a micrometre).
  for (int it = 0; it < 10; ++it) {
    Eigen::MatrixXd S;
    if (!residuals(c, R, use, &S)) return false;
    K = S.ldlt().solve(H * P).transpose();  // P H' S^-1
    const Vec6 next = K * (r + H * dx);
    const double step = (next - dx).norm();
    dx = next;
    c = e->center + dx.head<3>();
    R = expq(dx.tail<3>()).toRotationMatrix() * e->rotation;
    if (step < 1e-9) break;
  }
  // Joseph form: a covariance whatever the rounding of K (near-exact pixels make S ill-conditioned).
  const Mat6 IKH = Mat6::Identity() - K * H;
  Mat6 P_new = IKH * P * IKH.transpose() + K * noise * K.transpose();
  P_new = 0.5 * (P_new + P_new.transpose()).eval();
  if (!dx.allFinite() || !P_new.allFinite() || !K.allFinite()) return false;
  e->center = c;
  e->rotation = R;
  e->yaw = std::atan2(R(1, 0), R(0, 0));
  e->covariance = P_new;
  e->variance = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P_new.topLeftCorner<3, 3>()).eigenvalues().maxCoeff();
  e->rejected_in_row = 0;
  applyEstimate(e, g);
  return true;
}

void GatePerception::addNoiseSample(const Estimate& e, const Gate& g, const std::vector<MarkerPixel>& markers,
                                    const Eigen::Isometry3d& T_world_camera) {
  if (markers.size() != 4) return;
  const Eigen::Isometry3d T_cw = T_world_camera.inverse();
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  for (const MarkerPixel& m : markers) {
    points.push_back(T_cw * (e.center + e.rotation * g.offsets[m.id - 1]));
    pixels.push_back(m.px);
  }
  pixel_noise_.addView(camera_, points, pixels);
}

const PoseSample* poseNearest(const std::deque<PoseSample>& history, double t, double max_gap) {
  if (history.empty()) return nullptr;
  const PoseSample* best = &history.back();
  for (const auto& s : history)
    if (std::abs(s.state.t - t) < std::abs(best->state.t - t)) best = &s;
  return std::abs(best->state.t - t) <= max_gap ? best : nullptr;
}

}  // namespace dr
