#include "sim/gate_frames.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dr {

GateFrameParams GateFrameParams::fromYaml(const YamlFile& file) {
  GateFrameParams p;
  if (!file.has("gate_frame")) return p;
  const YamlFile g = file.child("gate_frame");
  p.bar_width = g.getDouble("bar_width", p.bar_width, 1e-3, 5.0);
  p.bar_depth = g.getDouble("bar_depth", p.bar_depth, 1e-3, 5.0);
  p.marker_clearance = g.getDouble("marker_clearance", p.marker_clearance, 0.0, 1.0);
  return p;
}

GateFrames::GateFrames(const std::vector<Gate>& gates, const GateFrameParams& params) : params_(params) {
  const double w = params.bar_width, d = params.bar_depth;
  for (size_t gi = 0; gi < gates.size(); ++gi) {
    const Gate& g = gates[gi];
    names_.push_back(g.name);
    const std::array<int, 4> o = g.cyclicOrder();
    const Eigen::Vector3d c = g.center(), n = g.normal();
    double radius = 0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d a = g.corners[o[k]], b = g.corners[o[(k + 1) % 4]];
      const Eigen::Vector3d mid = (a + b) / 2, e = (b - a).normalized();
      Eigen::Vector3d out = mid - c;
      out -= out.dot(e) * e + out.dot(n) * n;  // in-plane, perpendicular to the edge
      out.normalize();
      const Eigen::Matrix3d axes = (Eigen::Matrix3d() << e, out, e.cross(out)).finished();
      const Eigen::Vector3d half((b - a).norm() / 2 + w, w / 2, d / 2);  // bars overlap at the corners
      const Box& box = boxes_.emplace_back(Box{mid + out * (w / 2), axes, half, static_cast<int>(gi)});
      radius = std::max(radius, (box.center - c).norm() + box.half.norm());
    }
    bounds_.push_back({c, radius});
  }
}

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Slab test in the box frame: the entry distance of the segment origin + t dir, t in [0, tmax], into the box;
// +inf if it misses.
double segmentBox(const GateFrames::Box& box, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tmax) {
  const Eigen::Vector3d o = box.axes.transpose() * (origin - box.center);
  const Eigen::Vector3d v = box.axes.transpose() * dir;
  double t0 = 0, t1 = tmax;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(v(i)) < 1e-15) {
      if (std::abs(o(i)) > box.half(i)) return kInf;
      continue;
    }
    double ta = (-box.half(i) - o(i)) / v(i), tb = (box.half(i) - o(i)) / v(i);
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  return t0;
}

// Does the segment origin + t dir, t in [0, tmax] (dir unit), pass within r of c?
bool segmentNearSphere(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tmax,
                       const Eigen::Vector3d& c, double r) {
  const double t = std::min(std::max((c - origin).dot(dir), 0.0), tmax);
  return (origin + t * dir - c).squaredNorm() <= r * r;
}
}  // namespace

int GateFrames::sphereContact(const Eigen::Vector3d& p, double r) const {
  if (p.z() < r) return kGround;
  for (size_t gi = 0; gi < bounds_.size(); ++gi) {
    if ((p - bounds_[gi].center).norm() > bounds_[gi].radius + r) continue;
    for (const Box& b : boxes_) {
      if (b.gate != static_cast<int>(gi)) continue;
      const Eigen::Vector3d q = b.axes.transpose() * (p - b.center);
      const Eigen::Vector3d closest = q.cwiseMax(-b.half).cwiseMin(b.half);
      if ((q - closest).squaredNorm() < r * r) return b.gate;
    }
  }
  return kNone;
}

bool GateFrames::segmentBlocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int skip_gate) const {
  if (a.z() < 0 || b.z() < 0) return true;  // the ground is z = 0: both ends above, all above
  const double len = (b - a).norm();
  if (len < 1e-12) return false;
  const Eigen::Vector3d dir = (b - a) / len;
  for (size_t gi = 0; gi < bounds_.size(); ++gi) {
    if (static_cast<int>(gi) == skip_gate) continue;
    if (!segmentNearSphere(a, dir, len, bounds_[gi].center, bounds_[gi].radius)) continue;
    for (const Box& box : boxes_)
      if (box.gate == static_cast<int>(gi) && segmentBox(box, a, dir, len) < kInf) return true;
  }
  return false;
}

bool GateFrames::markerOccluded(const Eigen::Vector3d& camera, const Eigen::Vector3d& marker,
                                const std::string& own_gate) const {
  const double len = (marker - camera).norm();
  if (len <= params_.marker_clearance) return false;
  const Eigen::Vector3d end = marker - (marker - camera) * (params_.marker_clearance / len);
  const auto own = std::find(names_.begin(), names_.end(), own_gate);
  return segmentBlocked(camera, end, own == names_.end() ? kNone : static_cast<int>(own - names_.begin()));
}

double GateFrames::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range,
                           bool include_gates) const {
  double best = kInf;
  if (dir.z() < 0 && origin.z() >= 0) best = origin.z() / -dir.z();
  if (include_gates)
    for (size_t gi = 0; gi < bounds_.size(); ++gi) {
      if (!segmentNearSphere(origin, dir, std::min(max_range, best), bounds_[gi].center, bounds_[gi].radius)) continue;
      for (const Box& box : boxes_)
        if (box.gate == static_cast<int>(gi))
          best = std::min(best, segmentBox(box, origin, dir, std::min(max_range, best)));
    }
  return best <= max_range ? best : kInf;
}

}  // namespace dr
