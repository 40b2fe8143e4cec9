// Physical gates: every gate of the hall (race gate or not) is a frame of 4 rectangular bars
// around its marker rectangle, plus the ground plane z = 0. Used for collisions (a sphere at the
// centre of mass), IR-marker occlusion (segment tests) and the rangefinder (ray casts).
#pragma once

#include "sim/course.h"

namespace dr {

struct GateFrameParams {
  double bar_width = 0.2;          // m, in the gate plane, outward from the marker rectangle
  double bar_depth = 0.2;          // m, along the gate normal (centred on the marker plane)
  double marker_clearance = 0.02;  // m, the end of a sight line this close to its marker is not tested
  // Optional section `gate_frame:` {bar_width, bar_depth, marker_clearance}; defaults above.
  static GateFrameParams fromYaml(const YamlFile& file);
};

class GateFrames {
 public:
  struct Box {
    Eigen::Vector3d center;
    Eigen::Matrix3d axes;  // columns: along the edge, outward in the plane, gate normal
    Eigen::Vector3d half;  // half extents along the axes, m
    int gate;              // index into the gate list
  };
  static constexpr int kGround = -2;
  static constexpr int kNone = -1;

  GateFrames(const std::vector<Gate>& gates, const GateFrameParams& params);

  // What a sphere at p of radius r touches: a gate index, kGround or kNone.
  int sphereContact(const Eigen::Vector3d& p, double r) const;
  // True if the segment a -> b passes through a bar (not those of gate index skip_gate) or below the ground.
  bool segmentBlocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int skip_gate = kNone) const;
  // Sight line camera -> marker, its last marker_clearance m ignored. A marker sits on its frame's inner edge, so
  // the line grazes that frame whenever the gate is seen head-on: the own gate (own_gate, by name) never occludes
  // (FlightGoggles' beacons are visible wherever their gate is in view); other gates and the ground do.
  bool markerOccluded(const Eigen::Vector3d& camera, const Eigen::Vector3d& marker,
                      const std::string& own_gate = "") const;
  // Distance along the unit direction to the first bar or the ground; +inf if none within max_range.
  double raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
                 bool include_gates = true) const;

  const std::vector<Box>& boxes() const { return boxes_; }
  const std::vector<std::string>& gateNames() const { return names_; }

 private:
  struct Bound {
    Eigen::Vector3d center;
    double radius;
  };
  GateFrameParams params_;
  std::vector<Box> boxes_;
  std::vector<Bound> bounds_;  // per gate: a sphere around its 4 bars, for quick rejection
  std::vector<std::string> names_;
};

}  // namespace dr
