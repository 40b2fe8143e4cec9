#include "sim/ir_camera.h"

#include <cmath>

namespace dr {

CameraParams CameraParams::fromYaml(const YamlFile& file) {
  const YamlFile c = file.child("camera");
  CameraParams p;
  static_cast<CameraIntrinsics&>(p) = CameraIntrinsics::fromYaml(c);
  p.rate = c.getDouble("rate", 1e-3, 1e4);
  p.pixel_noise_std = c.getDouble("pixel_noise_std", 0.0, 1e3);
  p.dropout_probability = c.getDouble("dropout_probability", 0.0, 1.0);
  p.mislabel_probability = c.getDouble("mislabel_probability", 0.0, 1.0);
  p.latency = c.getDouble("latency", p.latency, 0.0, 1.0);
  // uav/imu -> uav/camera/left of FlightGoggles: R = Rz(-pi/2) Ry(0) Rx(-pi/2), the optical axes x (right),
  // y (down), z (forward) are body -y, -z, x.
  p.q_body_camera = Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitY()) *
                                       Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
  return p;
}

IRCamera::IRCamera(const CameraParams& params, const std::vector<Gate>& gates, const GateFrames* occluders,
                   uint64_t seed)
    : params_(params), gates_(gates), occluders_(occluders), rng_(seed) {}

bool IRCamera::project(const Eigen::Vector3d& p_world, const Eigen::Vector3d& p_world_body,
                       const Eigen::Quaterniond& q_world_body, Eigen::Vector2d* px) const {
  const Eigen::Vector3d pc = (q_world_body * params_.q_body_camera).conjugate() * (p_world - p_world_body);
  if (pc.z() < params_.min_depth) return false;
  *px = params_.project(pc);
  return params_.inImage(*px);
}

std::vector<IRMarkerObs> IRCamera::observe(const Eigen::Vector3d& p_world_body, const Eigen::Quaterniond& q_world_body) {
  std::vector<IRMarkerObs> out;
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (size_t gi = 0; gi < gates_.size(); ++gi) {
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector2d px;
      if (!project(gates_[gi].corners[k], p_world_body, q_world_body, &px)) continue;
      if (occluders_ && occluders_->markerOccluded(p_world_body, gates_[gi].corners[k], gates_[gi].name)) continue;
      IRMarkerObs m{gates_[gi].name, k + 1, px};
      if (params_.dropout_probability > 0 && uni(rng_) < params_.dropout_probability) continue;
      if (params_.mislabel_probability > 0 && gates_.size() > 1 && uni(rng_) < params_.mislabel_probability) {
        size_t other = std::uniform_int_distribution<size_t>(0, gates_.size() - 2)(rng_);
        if (other >= gi) ++other;
        m.gate = gates_[other].name;
      }
      if (params_.pixel_noise_std > 0)
        m.px += params_.pixel_noise_std * Eigen::Vector2d(normal(rng_), normal(rng_));
      out.push_back(m);
    }
  }
  return out;
}

}  // namespace dr
