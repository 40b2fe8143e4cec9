// FlightGoggles' IR-beacon camera: a noise-free pinhole (1024 x 768, fx = fy = 548.41) at the centre of mass
// reporting every gate marker (race gate or not) in front of the camera, inside the image and not hidden by a gate
// frame or the ground. Optional pixel noise, dropout and wrong gate IDs (camera section of the vehicle yaml, off).
#pragma once
#include <random>

#include "common/camera.h"
#include "sim/gate_frames.h"

namespace dr {

struct CameraParams : CameraIntrinsics {  // the intrinsics under the racer's rules (common/camera.h)
  double rate;                        // Hz
  double pixel_noise_std;             // px
  double dropout_probability;         // per marker
  double mislabel_probability;        // per marker
  Eigen::Quaterniond q_body_camera;   // optical frame (z forward, x right, y down) -> body
  double min_depth = 0.01;            // m, markers closer along the optical axis are not seen
  // s, render to arrival: a frame rendered at t arrives latency later, stamped t (FlightGoggles' render
  // round trip is about one frame; key camera.latency, optional, default 0).
  double latency = 0.0;

  static CameraParams fromYaml(const YamlFile& vehicle_file);  // section `camera`
};

// A reported marker: landmarkID (gate, e.g. "Gate10"), markerID 1..4 (corner k is k+1), pixels (origin top-left).
using IRMarkerObs = MarkerPixel;

class IRCamera {
 public:
  // gates: every gate of the hall (true locations). occluders may be null (no occlusion).
  IRCamera(const CameraParams& params, const std::vector<Gate>& gates, const GateFrames* occluders, uint64_t seed);

  std::vector<IRMarkerObs> observe(const Eigen::Vector3d& p_world_body, const Eigen::Quaterniond& q_world_body);
  // Ideal projection of a world point (*px, set unless behind the camera: depth < min_depth); false if behind
  // the camera or outside the image.
  bool project(const Eigen::Vector3d& p_world, const Eigen::Vector3d& p_world_body,
               const Eigen::Quaterniond& q_world_body, Eigen::Vector2d* px) const;
  const CameraParams& params() const { return params_; }

 private:
  CameraParams params_;
  std::vector<Gate> gates_;
  const GateFrames* occluders_;
  std::mt19937_64 rng_;
};

}  // namespace dr
