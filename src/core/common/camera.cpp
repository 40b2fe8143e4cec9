#include "common/camera.h"

namespace dr {

CameraIntrinsics CameraIntrinsics::fromYaml(const YamlFile& y) {
  CameraIntrinsics c;
  c.width = y.getInt("width", 1, 100000);
  c.height = y.getInt("height", 1, 100000);
  c.fx = y.getDouble("fx", 1.0, 1e6);
  c.fy = y.getDouble("fy", 1.0, 1e6);
  c.cx = y.getDouble("cx", 0.0, c.width);
  c.cy = y.getDouble("cy", 0.0, c.height);
  return c;
}

Eigen::Matrix3d CameraIntrinsics::K() const { return (Eigen::Matrix3d() << fx, 0, cx, 0, fy, cy, 0, 0, 1).finished(); }

Eigen::Vector2d CameraIntrinsics::project(const Eigen::Vector3d& p) const {
  return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
}

Eigen::Matrix<double, 2, 3> CameraIntrinsics::projectJacobian(const Eigen::Vector3d& p) const {
  const double iz = 1.0 / p.z();
  return (Eigen::Matrix<double, 2, 3>() << fx * iz, 0, -fx * p.x() * iz * iz, 0, fy * iz, -fy * p.y() * iz * iz)
      .finished();
}

bool CameraIntrinsics::inImage(const Eigen::Vector2d& px) const {
  return px.x() >= 0 && px.y() >= 0 && px.x() < width && px.y() < height;
}

Eigen::Isometry3d defaultBodyToCamera() {
  return Eigen::Isometry3d(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()));
}

std::vector<MarkerPixel> projectMarkers(const CameraIntrinsics& camera, const Eigen::Isometry3d& T_world_camera,
                                        const std::string& gate, const GateCorners& corners, double min_depth) {
  std::vector<MarkerPixel> out;
  const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d pc = T_camera_world * corners[k];
    if (pc.z() <= min_depth) continue;
    const Eigen::Vector2d px = camera.project(pc);
    if (camera.inImage(px)) out.push_back({gate, k + 1, px});
  }
  return out;
}

}  // namespace dr
