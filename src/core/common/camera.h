// The IR beacon camera as the racer models it: a pinhole without distortion, its place on the body, and
// the marker pixels it reports. Shared by perception and the VIO estimator.
// Frames: world z up; body x forward, y left, z up; camera = optical frame (z forward, x right, y down).
// T_a_b maps points of frame b into frame a.
#pragma once
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "common/config.h"
#include "common/gate_corners.h"

namespace dr {

struct CameraIntrinsics {
  int width = 0, height = 0;        // px
  double fx = 0, fy = 0, cx = 0, cy = 0;  // px
  // From the `camera` section of config/vehicle/flightgoggles.yaml (width, height, fx, fy, cx, cy).
  static CameraIntrinsics fromYaml(const YamlFile& camera);
  Eigen::Matrix3d K() const;
  // The pixel of a camera-frame point and its derivative d project / d p_camera (z > 0 assumed by the caller).
  Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const;
  Eigen::Matrix<double, 2, 3> projectJacobian(const Eigen::Vector3d& p_camera) const;
  bool inImage(const Eigen::Vector2d& px) const;
};

// FlightGoggles' fixed uav/imu -> uav/camera/left transform: camera at the centre of mass,
// yaw -pi/2, pitch 0, roll -pi/2 (R = Rz(yaw) Ry(pitch) Rx(roll), as tf). Maps camera-frame
// points into the body frame.
Eigen::Isometry3d defaultBodyToCamera();

using GateCorners = Corners4;  // world, in the nominal file's order

// One IR marker as the camera reports it: gate name, marker id 1..4 (= nominal corner index + 1).
struct MarkerPixel {
  std::string gate;
  int id = 0;
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
};

// Ideal pinhole view of one gate's markers (the model the perception assumes; tests, tools and
// benchmarks use it): markers in front of the camera (depth > min_depth) and inside the image.
std::vector<MarkerPixel> projectMarkers(const CameraIntrinsics& camera, const Eigen::Isometry3d& T_world_camera,
                                        const std::string& gate, const GateCorners& corners_world,
                                        double min_depth = 0.1);

}  // namespace dr
