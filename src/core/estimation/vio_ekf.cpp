#include "estimation/vio_ekf.h"

#include "common/chi2.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dr {

namespace {
constexpr double kStampTolerance = 2e-3;  // s, a frame's stamp to the IMU step it was rendered at
constexpr double kIterateStep = 0.05;     // m, correctMarkers
constexpr int kMaxIterations = 5;
}  // namespace

VioEkf::VioEkf(const Params& params, const CameraIntrinsics& camera, const Eigen::Isometry3d& T_body_camera,
               const std::vector<MapGate>& gates)
    : params_(params),
      camera_(camera),
      R_body_camera_(T_body_camera.linear()),
      map_(gates),
      accepted_(gates.size(), 0),
      rejected_(gates.size(), 0),
      rejected_in_row_(gates.size(), 0),
      pixel_noise_({params.pixel_std > 0 ? params.pixel_std : 1.0, params.pixel_noise_prior_views, 256,
                    float32PixelStd(camera)}) {
  if (!(params.gravity > 0) || !(params.max_imu_dt > 0) || !(params.buffer_duration >= 0) || !(params.pixel_std > 0) ||
      !(params.range_variance > 0) || !(params.chi2_scale > 0))
    throw std::invalid_argument("VioEkf: gravity, max_imu_dt, pixel_std, range_variance, chi2_scale > 0 required");
  if (!T_body_camera.translation().allFinite() || T_body_camera.translation().norm() > 1e-9)
    throw std::invalid_argument("VioEkf: the camera must sit at the centre of mass (FlightGoggles' uav/camera/left)");
  for (size_t i = 0; i < map_.size(); ++i) {
    const MapGate& g = map_[i];
    if (!g.bound.allFinite() || (g.bound.array() < 0).any())
      throw std::invalid_argument("VioEkf: gate " + g.name + " has a negative or non-finite perturbation bound");
    Landmark l;
    for (const auto& c : g.corners) l.centre += c / 4.0;
    for (int k = 0; k < 4; ++k) l.offsets[k] = g.corners[k] - l.centre;
    if ((g.bound.array() > 0).any()) {
      l.index = dim_;
      dim_ += kGate;
    }
    landmarks_.push_back(l);
    by_name_[g.name] = static_cast<int>(i);
  }
}

void VioEkf::initialize(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Eigen::Vector3d& v) {
  Node n;
  n.t = t;
  n.p = p;
  n.v = v;
  n.q = q.normalized();
  n.ba = n.bg = n.w = Eigen::Vector3d::Zero();
  n.f = Eigen::Vector3d(0, 0, params_.gravity);
  n.g = Eigen::VectorXd::Zero(dim_ - kDrone);
  n.P = Eigen::MatrixXd::Zero(dim_, dim_);
  const double stds[5] = {params_.init_position_std, params_.init_velocity_std, params_.init_attitude_std,
                          params_.init_accel_bias_std, params_.init_gyro_bias_std};  // p, v, theta, ba, bg
  for (int b = 0; b < 5; ++b) n.P.block<3, 3>(3 * b, 3 * b).diagonal().setConstant(std::pow(stds[b], 2));
  for (size_t i = 0; i < map_.size(); ++i)
    if (landmarks_[i].index >= 0)
      for (int k = 0; k < kGate; ++k)
        n.P(landmarks_[i].index + k, landmarks_[i].index + k) = std::pow(params_.gate_prior_scale * map_[i].bound[k], 2);
  buffer_.assign(1, n);
  divergence_.clear();
  failed_frames_ = 0;
}

void VioEkf::propagate(const Node& s, double t_next, Node* o) const {
  const double dt = t_next - s.t;
  o->t = t_next;
  o->ba = s.ba;
  o->bg = s.bg;
  o->g = s.g;
  if (!s.has_imu || dt <= 0) {  // before the first sample: at rest
    o->p = s.p;
    o->v = s.v;
    o->q = s.q;
    o->P = s.P;
    return;
  }
  const ImuStep st = imuStep(s.p, s.v, s.q, s.ba, s.bg, s.f, s.w, dt, params_.gravity, params_.imu);
  o->p = st.p;
  o->v = st.v;
  o->q = st.q;
  // Only the drone's rows move: P_dd = F P_dd F' + Q, P_dg = F P_dg.
  const int m = dim_ - kDrone;
  o->P.resize(dim_, dim_);
  o->P.topLeftCorner<kDrone, kDrone>().noalias() =
      st.F * s.P.topLeftCorner<kDrone, kDrone>() * st.F.transpose() + st.Q;
  if (m > 0) {
    o->P.topRightCorner(kDrone, m).noalias() = st.F * s.P.topRightCorner(kDrone, m);
    o->P.bottomLeftCorner(m, kDrone) = o->P.topRightCorner(kDrone, m).transpose();
    o->P.bottomRightCorner(m, m) = s.P.bottomRightCorner(m, m);
  }
}

bool VioEkf::onImu(double t, const Eigen::Vector3d& f, const Eigen::Vector3d& w, std::string* why) {
  if (!std::isfinite(t) || !f.allFinite() || !w.allFinite()) return refuse(why, "IMU sample not finite");
  if (f.norm() > kMaxSpecificForce || w.norm() > kMaxBodyRate)
    return refuse(why, "IMU sample beyond the sensor's range");
  if (!initialized()) return refuse(why, "no start pose yet");
  if (t <= buffer_.back().t) return refuse(why, "IMU sample not newer than the state");
  Node next;
  // Reuse the storage of the node that leaves the buffer (the covariance is dim x dim).
  if (buffer_.size() > 2 && t - buffer_[1].t > params_.buffer_duration) {
    next = std::move(buffer_.front());
    buffer_.pop_front();
  }
  const Node& last = buffer_.back();
  if (last.has_imu && t - last.t > params_.max_imu_dt) {
    propagate(last, last.t, &next);  // a gap: do not integrate a stale sample over it
    next.t = t;
    next.P.block<3, 3>(3, 3).diagonal().array() += params_.imu.accel_variance * (t - last.t);
  } else {
    propagate(last, t, &next);
  }
  next.f = f;
  next.w = w;
  next.has_imu = true;
  if (!finite(next)) return refuse(why, "IMU sample makes the state non-finite");
  buffer_.push_back(std::move(next));
  checkHealth();
  return true;
}

GateCorners VioEkf::corners(const Node& s, int i) const {
  const Landmark& l = landmarks_[i];
  GateCorners c;
  if (l.index < 0) return map_[i].corners;
  const Eigen::Vector4d g = s.g.segment<4>(l.index - kDrone);
  const Eigen::Matrix3d Rz = rotZ(g[3]);
  for (int k = 0; k < 4; ++k) c[k] = Rz * l.offsets[k] + l.centre + g.head<3>();
  return c;
}

bool VioEkf::linearize(const Node& s, int gi, const std::vector<const MarkerPixel*>& markers, Eigen::VectorXd* r,
                       Eigen::MatrixXd* H) const {
  const Landmark& l = landmarks_[gi];
  const Eigen::Matrix3d Rt = s.q.toRotationMatrix().transpose();
  const Eigen::Matrix3d Rcb = R_body_camera_.transpose();
  const double yaw = l.index < 0 ? 0.0 : s.g[l.index - kDrone + 3];
  const GateCorners c = corners(s, gi);
  r->resize(2 * static_cast<int>(markers.size()));
  H->setZero(2 * static_cast<int>(markers.size()), dim_);
  int rows = 0;
  for (const MarkerPixel* m : markers) {
    const int k = m->id - 1;
    const Eigen::Vector3d pb = Rt * (c[k] - s.p);
    const Eigen::Vector3d pc = Rcb * pb;
    if (pc.z() < params_.min_marker_depth) continue;
    const double iz = 1.0 / pc.z();
    const Eigen::Matrix<double, 2, 3> JR = camera_.projectJacobian(pc) * Rcb;
    r->segment<2>(rows) = m->px - Eigen::Vector2d(camera_.fx * pc.x() * iz + camera_.cx, camera_.fy * pc.y() * iz + camera_.cy);
    H->block<2, 3>(rows, 0) = -JR * Rt;
    H->block<2, 3>(rows, 6) = JR * skew(pb);
    if (l.index >= 0) {
      H->block<2, 3>(rows, l.index) = JR * Rt;
      H->block<2, 1>(rows, l.index + 3) = JR * Rt * Eigen::Vector3d::UnitZ().cross(rotZ(yaw) * l.offsets[k]);
    }
    rows += 2;
  }
  r->conservativeResize(rows);
  H->conservativeResize(rows, dim_);
  return rows > 0;
}

bool VioEkf::refitGate(Node* s, int gi, const std::vector<const MarkerPixel*>& m, double var) const {
  const Landmark& l = landmarks_[gi];
  if (l.index < 0 || !(params_.gate_refit_radius > 0)) return false;
  Node n = *s;
  Eigen::VectorXd r;
  Eigen::MatrixXd H;
  for (int it = 0; it < 10; ++it) {
    if (!linearize(n, gi, m, &r, &H) || r.size() < 8) return false;
    Eigen::MatrixXd Hg = H.middleCols(l.index, kGate);
    for (int k = 0; k < kGate; ++k)
      if (!(map_[gi].bound[k] > 0)) Hg.col(k).setZero();  // a fixed axis stays at nominal
    Eigen::Matrix4d A = Hg.transpose() * Hg;
    A.diagonal().array() += 1e-9 * (A.trace() + 1.0);
    const Eigen::Vector4d dx = A.ldlt().solve(Hg.transpose() * r);
    if (!dx.allFinite()) return false;
    n.g.segment<kGate>(l.index - kDrone) += dx;
    if (dx.norm() < 1e-6) break;
  }
  if (!linearize(n, gi, m, &r, &H) || r.size() < 8) return false;
  if (!(n.g.segment<3>(l.index - kDrone).norm() <= params_.gate_refit_radius)) return false;
  if (!(nis(n, r, H, var) / chi2Quantile999(static_cast<int>(r.size())) <= params_.chi2_scale)) return false;
  s->g = n.g;
  return true;
}

double VioEkf::nis(const Node& s, const Eigen::VectorXd& r, const Eigen::MatrixXd& H, double var) const {
  Eigen::MatrixXd S = H * s.P * H.transpose();
  S.diagonal().array() += var;
  return r.dot(S.ldlt().solve(r));
}

bool VioEkf::correct(Node* s, const Eigen::VectorXd& r, const Eigen::MatrixXd& H, double var) const {
  const Eigen::MatrixXd PHt = s->P * H.transpose();
  Eigen::MatrixXd S = H * PHt;
  S.diagonal().array() += var;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::MatrixXd K = ldlt.solve(PHt.transpose()).transpose();
  const Eigen::VectorXd dx = K * r;
  if (!dx.allFinite()) return false;
  inject(s, dx);
  s->P.noalias() -= K * PHt.transpose();
  s->P = 0.5 * (s->P + s->P.transpose());
  return true;
}

void VioEkf::inject(Node* s, const Eigen::VectorXd& dx) const {
  s->p += dx.segment<3>(0);
  s->v += dx.segment<3>(3);
  s->q = (s->q * expq(dx.segment<3>(6))).normalized();
  s->ba += dx.segment<3>(9);
  s->bg += dx.segment<3>(12);
  if (dim_ > kDrone) s->g += dx.tail(dim_ - kDrone);
}

bool VioEkf::correctMarkers(Node* s, int gate, const std::vector<const MarkerPixel*>& markers, double var) const {
  // Iterated EKF (Gauss-Newton on the pixels, as perception's gate filter): a gate metres off its prior, seen
  // near, is re-linearised at each step's estimate (one linear step can leave it metres off with a std of
  // centimetres). Only while a step moves the drone or the gate by more than kIterateStep: a small correction is
  // the linear one, so a wrong marker that passes the test is not fitted harder than before.
  const Landmark& l = landmarks_[gate];
  Eigen::VectorXd r;
  Eigen::MatrixXd H;
  if (!linearize(*s, gate, markers, &r, &H)) return false;
  auto moved = [&](const Eigen::VectorXd& d) {
    return std::max(d.head<3>().norm(), l.index < 0 ? 0.0 : d.segment<3>(l.index).norm());
  };
  const Node s0 = *s;
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(dim_);
  Eigen::MatrixXd K, PHt;
  for (int it = 0; it < kMaxIterations; ++it) {
    PHt = s0.P * H.transpose();
    Eigen::MatrixXd S = H * PHt;
    S.diagonal().array() += var;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
    if (ldlt.info() != Eigen::Success) return false;
    K = ldlt.solve(PHt.transpose()).transpose();
    const Eigen::VectorXd next = K * (r + H * dx);
    if (!next.allFinite()) return false;
    const double step = moved(next - dx);
    dx = next;
    if (step < kIterateStep || it + 1 == kMaxIterations) break;
    Node xi = s0;
    inject(&xi, dx);
    Eigen::VectorXd ri;
    Eigen::MatrixXd Hi;
    if (!linearize(xi, gate, markers, &ri, &Hi) || ri.size() != r.size()) break;  // a marker went behind
    r = std::move(ri);
    H = std::move(Hi);
  }
  // Re-linearised, the markers take the innovation test again (at the last linearisation, relative to the
  // prior): a wrong marker that passed at the prior and pulls the estimate far is refused now.
  if (moved(dx) >= kIterateStep &&
      !(nis(s0, r + H * dx, H, var) / chi2Quantile999(static_cast<int>(r.size())) <= params_.chi2_scale))
    return false;
  inject(s, dx);
  s->P.noalias() -= K * PHt.transpose();
  s->P = 0.5 * (s->P + s->P.transpose());
  return true;
}

bool VioEkf::onMarkers(double t, const std::vector<MarkerPixel>& markers, std::string* why) {
  if (!initialized()) return refuse(why, "no start pose yet");
  if (!std::isfinite(t)) return refuse(why, "frame time not finite");
  // The step the frame was rendered at.
  size_t i = buffer_.size() - 1;
  if (t > buffer_.back().t + kStampTolerance) {
    if (buffer_.back().has_imu) return refuse(why, "frame stamped after the newest IMU sample");
    buffer_.back().t = t;  // at rest before arming: the state holds
  }
  if (t < buffer_.front().t - kStampTolerance) return refuse(why, "frame older than the IMU buffer");
  while (i > 0 && buffer_[i].t > t + 1e-9) --i;
  if (i + 1 < buffer_.size() && buffer_[i + 1].t - t < t - buffer_[i].t) ++i;

  // Markers by gate: known gates, ids 1..4 once each, finite pixels.
  std::vector<std::vector<const MarkerPixel*>> by_gate(map_.size());
  for (const MarkerPixel& m : markers) {
    auto it = by_name_.find(m.gate);
    if (it == by_name_.end() || m.id < 1 || m.id > 4 || !m.px.allFinite()) ++stats_.markers_ignored;
    else by_gate[it->second].push_back(&m);
  }
  Node s = buffer_[i];
  int tried = 0, used = 0;
  bool reset = false;
  const double var = pixelStd() * pixelStd();  // this frame's: its views are samples for the next frames
  for (size_t g = 0; g < map_.size(); ++g) {
    const auto& ms = by_gate[g];
    // A duplicated id (a mislabelled marker of another gate): neither copy is trusted.
    std::vector<const MarkerPixel*> unique;
    for (const MarkerPixel* m : ms) {
      const auto same = [&](const MarkerPixel* o) { return o->id == m->id; };
      if (std::count_if(ms.begin(), ms.end(), same) == 1) unique.push_back(m);
      else ++stats_.markers_ignored;
    }
    const Landmark& l = landmarks_[g];
    // A lone marker counts too, through the same innovation test: near a gate the camera often keeps one
    // corner only, and without it the gate goes unseen.
    if (unique.empty()) continue;
    ++tried;
    if (unique.size() == 4) {  // a sample of the pixels' noise, against the prediction
      const GateCorners c = corners(s, static_cast<int>(g));
      const Eigen::Matrix3d R_cw = (s.q.toRotationMatrix() * R_body_camera_).transpose();
      std::vector<Eigen::Vector3d> points;
      std::vector<Eigen::Vector2d> pixels;
      for (const MarkerPixel* m : unique) {
        points.push_back(R_cw * (c[m->id - 1] - s.p));
        pixels.push_back(m->px);
      }
      pixel_noise_.addView(camera_, points, pixels);
    }
    // The markers together; if they fail, the best leave-one-out subset that passes.
    std::vector<std::vector<const MarkerPixel*>> subsets{unique};
    if (unique.size() >= 3)
      for (size_t k = 0; k < unique.size(); ++k) {
        auto sub = unique;
        sub.erase(sub.begin() + static_cast<long>(k));
        subsets.push_back(sub);
      }
    Eigen::VectorXd r;
    Eigen::MatrixXd H;
    double best = -1;
    size_t best_k = 0;
    for (size_t k = 0; k < subsets.size(); ++k) {
      if (!linearize(s, static_cast<int>(g), subsets[k], &r, &H)) continue;
      const double q = nis(s, r, H, var) / chi2Quantile999(static_cast<int>(r.size()));  // clamps to 8 dof
      if (!(q <= params_.chi2_scale) || (best >= 0 && q >= best)) continue;
      best = q;
      best_k = k;
      if (k == 0) break;  // all markers pass: use them all
    }
    const size_t best_n = subsets[best_k].size();
    if (best < 0 || !correctMarkers(&s, static_cast<int>(g), subsets[best_k], var)) {
      ++rejected_[g];
      stats_.markers_rejected += unique.size();
      if (l.index >= 0 && ++rejected_in_row_[g] >= static_cast<uint32_t>(params_.gate_reset_frames)) {
        // Sure and wrong: views that keep failing say the gate's estimate is off, not the drone's. The gate
        // forgets what it learnt (its block back to the prior, no correlations) and the next view re-finds it;
        // a view of all four markers places it (a gate drawn beyond its bound fails the test from its prior).
        s.P.middleRows(l.index, kGate).setZero();
        s.P.middleCols(l.index, kGate).setZero();
        for (int k = 0; k < kGate; ++k)
          s.P(l.index + k, l.index + k) = std::pow(params_.gate_prior_scale * map_[g].bound[k], 2);
        if (unique.size() == 4) refitGate(&s, static_cast<int>(g), unique, var);
        rejected_in_row_[g] = 0;
        reset = true;
      }
      continue;
    }
    rejected_in_row_[g] = 0;
    ++used;
    ++accepted_[g];
    stats_.markers_used += best_n;
    stats_.markers_rejected += unique.size() - best_n;
  }
  if (tried > 0) failed_frames_ = used > 0 ? 0 : failed_frames_ + 1;
  if (used > 0 || reset) {
    if (!finite(s)) return refuse(why, "correction made the state non-finite: not applied");
    buffer_[i] = std::move(s);
    repropagate(&buffer_, i, [this](const Node& n, double t1, Node* o) { propagate(n, t1, o); });
  }
  checkHealth();
  if (used == 0)
    return refuse(why, tried > 0 ? "every gate's markers failed the Mahalanobis test" : "no usable markers");
  return true;
}

bool VioEkf::onRange(double t, double range, std::string* why) {
  if (!initialized()) return refuse(why, "no start pose yet");
  if (std::isnan(range) || !std::isfinite(t)) return refuse(why, "range reading not a number");
  if (!(range < params_.range_max) || range < 0) return refuse(why, "nothing within range");
  if (std::abs(t - buffer_.back().t) > kStampTolerance + params_.max_imu_dt)
    return refuse(why, "range reading not at the newest state");
  Node& s = buffer_.back();
  const Eigen::Matrix3d R = s.q.toRotationMatrix();
  const double c = R(2, 2);
  if (c < std::cos(params_.range_max_tilt)) return refuse(why, "vehicle tilted beyond range_max_tilt");
  Eigen::VectorXd r(1);
  r[0] = range - s.p.z() / c;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(1, dim_);
  H(0, 2) = 1.0 / c;
  H.block<1, 3>(0, 6) = (s.p.z() / (c * c)) * (R.row(2) * skew(Eigen::Vector3d::UnitZ()));
  if (!(nis(s, r, H, params_.range_variance) <= params_.range_gate_chi2)) {
    ++stats_.ranges_rejected;
    return refuse(why, "range reading failed the Mahalanobis test (a gate bar, or the filter is off)");
  }
  Node corrected = s;
  if (!correct(&corrected, r, H, params_.range_variance) || !finite(corrected))
    return refuse(why, "correction made the state non-finite: not applied");
  s = std::move(corrected);
  ++stats_.ranges_used;
  return true;
}

bool VioEkf::finite(const Node& s) {
  return std::isfinite(s.t) && s.p.allFinite() && s.v.allFinite() && s.q.coeffs().allFinite() && s.ba.allFinite() &&
         s.bg.allFinite() && s.g.allFinite() && s.P.allFinite();
}

void VioEkf::checkHealth() {
  if (diverged()) return;
  const double pos_std = std::sqrt(buffer_.back().P.block<3, 3>(0, 0).diagonal().maxCoeff());
  if (failed_frames_ >= params_.divergence_frames)
    divergence_ = "every visible gate failed the innovation test for " + std::to_string(failed_frames_) + " frames";
  else if (pos_std > params_.max_position_std)
    divergence_ = "position std " + std::to_string(pos_std) + " m above max_position_std";
}

std::vector<VioEkf::GateState> VioEkf::gates() const {
  std::vector<GateState> out(map_.size());
  for (size_t i = 0; i < map_.size(); ++i) gate(map_[i].name, &out[i]);
  return out;
}

bool VioEkf::gate(const std::string& name, GateState* out) const {
  auto it = by_name_.find(name);
  if (it == by_name_.end() || !initialized()) return false;
  const int i = it->second;
  const Node& s = buffer_.back();
  const Landmark& l = landmarks_[i];
  out->name = name;
  out->corners = corners(s, i);
  // Relative to the drone: what the planner flies by (the drone's own drift moves gate and drone together).
  Eigen::Matrix3d& C = out->covariance;
  C = s.P.block<3, 3>(0, 0);
  if (l.index >= 0)
    C += s.P.block<3, 3>(l.index, l.index) - s.P.block<3, 3>(l.index, 0) - s.P.block<3, 3>(0, l.index);
  out->std = std::sqrt(std::max(0.0, C.diagonal().maxCoeff()));
  out->accepted = accepted_[i];
  out->rejected = rejected_[i];
  return true;
}

}  // namespace dr
