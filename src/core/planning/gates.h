// Gates as the planners see them, the waypoints made from them, and where a trajectory crosses an opening.
#pragma once
#include <array>

#include "planning/trajectory.h"

namespace dr {

struct GateWaypoint {
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // unit, the direction of flight through the gate
  double half_width = 0.0, half_height = 0.0;         // opening, m (along widthAxis / heightAxis)
  double uncertainty = 0.0;  // m, how far the estimate may be off (perception); see limits.v_unseen
  bool entry = false;        // an entry point before it (gates.entry_turn_deg; markEntries)
};

// In-plane axes of a gate: width horizontal (z x normal), height = normal x width.
Eigen::Vector3d gateWidthAxis(const GateWaypoint& g);
Eigen::Vector3d gateHeightAxis(const GateWaypoint& g);
bool isValid(const GateWaypoint& g);

// From the 4 corners (any order; FlightGoggles' nominal_location). The normal is the plane normal with the sign that
// points along flight_direction; half sizes are the smallest corner extents along the in-plane axes (conservative).
GateWaypoint gateFromCorners(const std::string& name, const std::array<Eigen::Vector3d, 4>& corners,
                             const Eigen::Vector3d& flight_direction);
// Flips each normal to point from the previous gate (or start) to the next one.
void orientGates(std::vector<GateWaypoint>* gates, const Eigen::Vector3d& start);
// Sets each gate's entry flag: the direction from the previous gate (or start) differs from its normal by more
// than turn_deg.
void markEntries(std::vector<GateWaypoint>* gates, const Eigen::Vector3d& start, double turn_deg);

// A waypoint of the long horizon: position, its gate's normal and index in the list, whether it is the centre.
struct PathWaypoint {
  Eigen::Vector3d p;
  Eigen::Vector3d normal;
  int gate = -1;
  bool center = true;
};
// Each gate centre, with an approach point centre - d n and an exit point centre + d n when approach_distance
// d > 0. Else, with exit_distance > 0, an exit point exit_distance past every gate after which the race turns by
// more than exit_turn_deg (normal to the direction to the next gate) and last_exit_distance past the last gate; with
// entry_distance > 0 an entry point entry_distance before every gate marked entry.
std::vector<PathWaypoint> gateWaypoints(const std::vector<GateWaypoint>& gates, double approach_distance,
                                        double exit_distance = 0.0, double exit_turn_deg = 90.0,
                                        double entry_distance = 0.0, double last_exit_distance = 0.0);

// Where a trajectory crosses a gate's plane (in the direction of the normal) near the gate, in [t_begin, t_end].
struct GateCrossing {
  bool crossed = false;
  double t = 0.0;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // from the centre along width, height axes
  double clearance = 0.0;  // min(half_width - |ow|, half_height - |oh|): room left around the path
  bool inside(double collision_radius) const { return crossed && clearance >= collision_radius; }
};
GateCrossing findCrossing(const Trajectory& traj, const GateWaypoint& gate, double t_begin, double t_end,
                          double dt = 0.01);

}  // namespace dr
