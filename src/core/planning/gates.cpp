#include "planning/gates.h"

#include <cmath>

namespace dr {

Eigen::Vector3d gateWidthAxis(const GateWaypoint& g) {
  Eigen::Vector3d w = Eigen::Vector3d::UnitZ().cross(g.normal);
  if (w.norm() < 1e-6) w = Eigen::Vector3d::UnitY();  // horizontal gate: any in-plane axis
  return w.normalized();
}

Eigen::Vector3d gateHeightAxis(const GateWaypoint& g) { return g.normal.cross(gateWidthAxis(g)).normalized(); }

bool isValid(const GateWaypoint& g) {
  return g.center.allFinite() && g.normal.allFinite() && std::abs(g.normal.norm() - 1.0) < 1e-6 &&
         std::isfinite(g.half_width) && std::isfinite(g.half_height) && g.half_width > 0 && g.half_height > 0;
}

GateWaypoint gateFromCorners(const std::string& name, const std::array<Eigen::Vector3d, 4>& c,
                             const Eigen::Vector3d& flight_direction) {
  GateWaypoint g;
  g.name = name;
  g.center = (c[0] + c[1] + c[2] + c[3]) / 4.0;
  // Plane normal: the cross product of the two longest in-plane spans from corner 0
  // is robust to the corner order (cyclic or not).
  Eigen::Vector3d n = (c[1] - c[0]).cross(c[2] - c[0]);
  if (n.norm() < 1e-9) n = (c[1] - c[0]).cross(c[3] - c[0]);
  n.normalize();
  if (n.dot(flight_direction) < 0) n = -n;
  g.normal = n;
  const Eigen::Vector3d w = gateWidthAxis(g), h = gateHeightAxis(g);
  g.half_width = g.half_height = 1e300;
  for (const auto& k : c) {
    g.half_width = std::min(g.half_width, std::abs((k - g.center).dot(w)));
    g.half_height = std::min(g.half_height, std::abs((k - g.center).dot(h)));
  }
  return g;
}

void orientGates(std::vector<GateWaypoint>* gates, const Eigen::Vector3d& start) {
  const int n = static_cast<int>(gates->size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d prev = i == 0 ? start : (*gates)[i - 1].center;
    const Eigen::Vector3d next = i + 1 < n ? (*gates)[i + 1].center : (*gates)[i].center;
    Eigen::Vector3d dir = next - prev;
    if (dir.norm() < 1e-9) dir = (*gates)[i].center - prev;
    if ((*gates)[i].normal.dot(dir) < 0) (*gates)[i].normal = -(*gates)[i].normal;
  }
}

void markEntries(std::vector<GateWaypoint>* gates, const Eigen::Vector3d& start, double turn_deg) {
  const double cos_turn = std::cos(turn_deg * M_PI / 180.0);
  for (size_t i = 0; i < gates->size(); ++i) {
    GateWaypoint& g = (*gates)[i];
    const Eigen::Vector3d from = g.center - (i == 0 ? start : (*gates)[i - 1].center);
    g.entry = turn_deg < 180.0 && from.norm() > 1e-9 && from.normalized().dot(g.normal) < cos_turn;
  }
}

std::vector<PathWaypoint> gateWaypoints(const std::vector<GateWaypoint>& gates, double d, double exit_distance,
                                        double exit_turn_deg, double entry_distance, double last_exit_distance) {
  const double cos_turn = std::cos(exit_turn_deg * M_PI / 180.0);
  std::vector<PathWaypoint> w;
  w.reserve(gates.size() * 3);
  for (size_t i = 0; i < gates.size(); ++i) {
    const GateWaypoint& g = gates[i];
    const int gi = static_cast<int>(i);
    auto at = [&](double s) { w.push_back({g.center + s * g.normal, g.normal, gi, false}); };  // s m along n
    if (d > 0) at(-d);
    if (d <= 0 && entry_distance > 0 && g.entry) at(-entry_distance);
    w.push_back({g.center, g.normal, gi, true});
    if (d > 0) at(d);
    if (d <= 0 && exit_distance > 0 && i + 1 < gates.size()) {
      const Eigen::Vector3d to_next = gates[i + 1].center - g.center;
      if (to_next.norm() > 1e-9 && to_next.normalized().dot(g.normal) < cos_turn) at(exit_distance);
    }
    if (d <= 0 && last_exit_distance > 0 && i + 1 == gates.size()) at(last_exit_distance);
  }
  return w;
}

GateCrossing findCrossing(const Trajectory& tr, const GateWaypoint& g, double t_begin, double t_end, double dt) {
  GateCrossing r;
  if (tr.empty()) return r;
  const Eigen::Vector3d w = gateWidthAxis(g), h = gateHeightAxis(g);
  const double near = 3.0 * std::max(g.half_width, g.half_height) + 1.0;
  auto side = [&](double t) { return (tr.position(t) - g.center).dot(g.normal); };
  double ta = t_begin, sa = side(ta);
  for (double tb = t_begin + dt; ta < t_end; tb += dt) {
    tb = std::min(tb, t_end);
    const double sb = side(tb);
    if (sa < 0.0 && sb >= (tb >= t_end ? -1e-9 : 0.0)) {  // a plan that ends on the plane (its last gate) crosses it
      double lo = ta, hi = tb;  // bisection on the plane crossing
      for (int k = 0; k < 60; ++k) {
        const double m = 0.5 * (lo + hi);
        (side(m) < 0.0 ? lo : hi) = m;
      }
      const Eigen::Vector3d x = tr.position(hi) - g.center;
      if (x.norm() < near) {
        r.crossed = true;
        r.t = hi;
        r.offset = {x.dot(w), x.dot(h)};
        r.clearance = std::min(g.half_width - std::abs(r.offset.x()), g.half_height - std::abs(r.offset.y()));
        return r;
      }
    }
    ta = tb;
    sa = sb;
    if (tb >= t_end) break;
  }
  return r;
}

}  // namespace dr
