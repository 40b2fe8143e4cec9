#include "common/gate_corners.h"

#include <cmath>
#include <sstream>

namespace dr {

bool insideArena(const Eigen::Vector3d& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() <= kArenaLimit; }

std::array<int, 4> cyclicOrder(const Corners4& c) {
  int diag = 1;
  for (int k = 2; k < 4; ++k)
    if ((c[k] - c[0]).squaredNorm() > (c[diag] - c[0]).squaredNorm()) diag = k;
  const int a = diag == 1 ? 2 : 1;  // the other two, in index order (1 + 2 + 3 = 6)
  return {0, a, diag, 6 - diag - a};
}

std::string checkGateCorners(const Corners4& c) {
  for (int k = 0; k < 4; ++k) {
    if (!c[k].allFinite()) return "corner " + std::to_string(k) + " is not finite";
    if (!insideArena(c[k]))
      return "corner " + std::to_string(k) + " is outside the arena (|x|, |y|, |z| <= " +
             std::to_string(static_cast<int>(kArenaLimit)) + " m)";
  }
  const std::array<int, 4> o = cyclicOrder(c);
  const int a = o[1], diag = o[2], b = o[3];
  const Eigen::Vector3d e1 = c[a] - c[0], e2 = c[b] - c[0];
  const double d = (c[diag] - c[0]).norm();
  if (e1.norm() < 0.05 || e2.norm() < 0.05) return "two corners are closer than 5 cm (a degenerate opening)";
  const double tol = 0.05 + 0.05 * d;
  const Eigen::Vector3d n = e1.cross(e2);
  if (n.norm() < 1e-9 * d * d) return "corners are collinear (a degenerate opening)";
  const double off_plane = std::abs((c[diag] - c[0]).dot(n.normalized()));
  std::ostringstream s;
  if (off_plane > tol) {
    s << "corner " << diag << " is " << off_plane << " m off the plane of the other three";
    return s.str();
  }
  // A rectangle: the fourth corner closes the parallelogram, and its edges are perpendicular.
  const double gap = (c[0] + c[diag] - c[a] - c[b]).norm();
  const double skew = std::abs(e1.dot(e2)) / e2.norm();  // m, how far e1 leans along e2
  if (gap > tol || skew > tol) {
    s << "the corners are not a rectangle (diagonals miss by " << gap << " m, edges skewed by " << skew << " m)";
    return s.str();
  }
  return "";
}

Corners4 readGateCorners(const YamlFile& gate, const std::string& key) {
  if (!gate.has(key)) gate.fail(key, "missing");
  const YAML::Node n = gate.node()[key];
  if (!n.IsSequence() || n.size() != 4)
    gate.fail(key, "expected a list of 4 corners [[x, y, z] x4], got '" + YamlFile::show(n) + "'");
  Corners4 c;
  for (size_t k = 0; k < 4; ++k) {
    if (!n[k].IsSequence() || n[k].size() != 3)
      gate.fail(key, "corner " + std::to_string(k) + " is not [x, y, z]: '" + YamlFile::show(n[k]) + "'");
    for (size_t i = 0; i < 3; ++i) {
      try {
        c[k](i) = n[k][i].as<double>();
      } catch (const YAML::Exception&) {
        gate.fail(key, "corner " + std::to_string(k) + " value '" + YamlFile::show(n[k][i]) + "' is not a number");
      }
    }
  }
  const std::string why = checkGateCorners(c);
  if (!why.empty()) gate.fail(key, why + ": '" + YamlFile::show(n) + "'");
  return c;
}

}  // namespace dr
