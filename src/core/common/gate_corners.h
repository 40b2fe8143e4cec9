// The one set of rules for a gate's four corners, wherever they come from (a course or gate-locations
// file, the simulator's rosparams, a gate estimate): the simulator, the batch racer, perception and
// the planners all accept and refuse the same gates.
#pragma once
#include <Eigen/Dense>
#include <array>
#include <string>

#include "common/config.h"

namespace dr {

using Corners4 = std::array<Eigen::Vector3d, 4>;

// m: every point of a course (gates, start) lies within this distance of the origin on each axis.
// FlightGoggles' hall is ~60 x 120 x 30 m; this is a sanity bound, not a wall.
constexpr double kArenaLimit = 1000.0;
bool insideArena(const Eigen::Vector3d& p);

// Corner indices in cyclic order starting at corner 0 (corner lists are not always cyclic): the corner
// farthest from corner 0 is its diagonal, the other two are its neighbours.
std::array<int, 4> cyclicOrder(const Corners4& c);

// "" if the corners are finite, inside the arena and form a non-degenerate rectangle (in any corner
// order): edges of at least 5 cm, the four corners coplanar and the opening rectangular within
// 5 cm + 5 % of its diagonal. Otherwise the reason.
std::string checkGateCorners(const Corners4& c);

// [[x, y, z] x4] under `key` of `gate`; ConfigError naming the file, the key and the reason.
Corners4 readGateCorners(const YamlFile& gate, const std::string& key);

}  // namespace dr
