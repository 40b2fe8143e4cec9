#include "sim/course.h"

#include <limits>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

#include "common/gate_corners.h"

namespace dr {

Eigen::Vector3d Gate::center() const {
  return (corners[0] + corners[1] + corners[2] + corners[3]) / 4.0;
}

Eigen::Vector3d Gate::normal() const {
  return (corners[2] - corners[0]).cross(corners[1] - corners[0]).normalized();
}

std::array<int, 4> Gate::cyclicOrder() const { return dr::cyclicOrder(corners); }

namespace {
// The two edges from corner 0: (width edge, height edge), width = the more horizontal one.
std::pair<Eigen::Vector3d, Eigen::Vector3d> edges(const Gate& g) {
  const std::array<int, 4> o = g.cyclicOrder();
  Eigen::Vector3d a = g.corners[o[1]] - g.corners[0], b = g.corners[o[3]] - g.corners[0];
  if (std::abs(a.normalized().z()) > std::abs(b.normalized().z())) std::swap(a, b);
  return {a, b};
}
}  // namespace

Eigen::Vector3d Gate::widthAxis() const { return edges(*this).first.normalized(); }
Eigen::Vector3d Gate::heightAxis() const { return edges(*this).second.normalized(); }
double Gate::halfWidth() const { return edges(*this).first.norm() / 2.0; }
double Gate::halfHeight() const { return edges(*this).second.norm() / 2.0; }

std::array<Eigen::Vector3d, 4> perturbCorners(const std::array<Eigen::Vector3d, 4>& corners,
                                              const GatePerturbation& p, const Eigen::Vector2d& pivot2) {
  const Eigen::Vector3d pivot(pivot2.x(), pivot2.y(), 0.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(-p.yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::array<Eigen::Vector3d, 4> out;
  for (int k = 0; k < 4; ++k) out[k] = R * (corners[k] - pivot) + pivot + Eigen::Vector3d(p.dx, p.dy, 0.0);
  return out;
}

Eigen::Vector2d flightGogglesPivot(const std::string& name, const std::array<Eigen::Vector3d, 4>& c) {
  const Eigen::Vector2d mean = ((c[0] + c[1] + c[2] + c[3]) / 4.0).head<2>();
  struct Known {
    const char* name;
    Eigen::Vector2d nominal_mean, pivot;  // m, world
  };
  static const Known known[] = {
      {"Gate14", {-8.498042, -29.359895}, {-7.6102, -28.4720}},
      {"Gate22", {6.750821, -29.323030}, {5.8678, -28.4400}},
  };
  for (const Known& k : known)
    if (name == k.name && (mean - k.nominal_mean).norm() < 0.01) return k.pivot;
  return mean;
}

namespace {

GatePerturbation parsePerturbation(const YamlFile& file, const std::string& key) {
  const std::string s = file.getString(key);
  GatePerturbation p;
  std::stringstream in(s);
  std::string item;
  std::vector<double> v;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      for (size_t i = used; i < item.size(); ++i)
        if (!std::isspace(static_cast<unsigned char>(item[i]))) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      file.fail(key, "value '" + s + "' is not 'dx,dy,yaw_deg' (bad number '" + item + "')");
    }
  }
  if (v.size() != 3) file.fail(key, "value '" + s + "' is not 'dx,dy,yaw_deg' (3 numbers)");
  for (double x : v)
    if (!std::isfinite(x)) file.fail(key, "value '" + s + "' is not finite");
  p.dx = v[0];
  p.dy = v[1];
  p.yaw_deg = v[2];
  return p;
}

}  // namespace

Course Course::load(const std::string& challenge_yaml, const std::string& nominal_yaml, PivotModel pivots) {
  Course c;
  const YamlFile ch = YamlFile::load(challenge_yaml);
  const std::vector<double> pose = ch.child("flightgoggles_uav_dynamics").getDoubles("init_pose", 7);
  c.init_p_ = Eigen::Vector3d(pose[0], pose[1], pose[2]);
  c.init_q_ = Eigen::Quaterniond(pose[6], pose[3], pose[4], pose[5]);  // file order x y z w
  if (std::abs(c.init_q_.norm() - 1.0) > 0.01)
    ch.fail("flightgoggles_uav_dynamics.init_pose",
            "quaternion [" + std::to_string(pose[3]) + ", " + std::to_string(pose[4]) + ", " + std::to_string(pose[5]) +
                ", " + std::to_string(pose[6]) + "] (x y z w) is not a unit quaternion (norm " +
                std::to_string(c.init_q_.norm()) + ")");
  c.init_q_.normalize();
  if (!insideArena(c.init_p_))
    ch.fail("flightgoggles_uav_dynamics.init_pose", "start position is outside the arena (|x|, |y|, |z| <= " +
                                                        std::to_string(static_cast<int>(kArenaLimit)) + " m)");
  c.challenge_name_ = ch.getString("challenge_name", "");
  c.timeout_ = ch.getDouble("timeout", 1e-3, 1e6);
  c.gate_width_ = ch.getDouble("gate_width", 1e-3, 100.0);
  c.race_names_ = ch.getStrings("gate_names");
  if (c.race_names_.empty()) ch.fail("gate_names", "empty list");

  const YamlFile nom = YamlFile::load(nominal_yaml);
  c.nominal_file_ = nominal_yaml;
  for (const std::string& name : nom.keys()) {
    const YamlFile g = nom.child(name);
    Gate gate;
    gate.name = name;
    gate.corners = readGateCorners(g, "nominal_location");
    const std::vector<double> b = g.getDoubles("perturbation_bound", 3);
    for (int i = 0; i < 3; ++i)
      if (b[i] < 0 || b[i] > (i < 2 ? 100.0 : 180.0))
        g.fail("perturbation_bound", "bound " + std::to_string(b[i]) + " is outside [0, " +
                                         (i < 2 ? "100] m" : "180] deg"));
    gate.perturbation_bound = Eigen::Vector3d(b[0], b[1], b[2]);
    gate.pivot = pivots == PivotModel::FlightGoggles ? flightGogglesPivot(name, gate.corners)
                                                     : Eigen::Vector2d(gate.center().head<2>());
    c.nominal_.push_back(gate);
  }
  for (size_t i = 0; i < c.race_names_.size(); ++i) {
    if (c.gateIndex(c.race_names_[i]) < 0)
      ch.fail("gate_names", "gate '" + c.race_names_[i] + "' is not in " + nominal_yaml);
    for (size_t j = 0; j < i; ++j)
      if (c.race_names_[j] == c.race_names_[i]) ch.fail("gate_names", "gate '" + c.race_names_[i] + "' listed twice");
  }
  c.true_ = c.nominal_;
  return c;
}

int Course::gateIndex(const std::string& name) const {
  for (size_t i = 0; i < nominal_.size(); ++i)
    if (nominal_[i].name == name) return static_cast<int>(i);
  return -1;
}

const Gate& Course::nominalGate(const std::string& name) const {
  const int i = gateIndex(name);
  if (i < 0) throw std::out_of_range("unknown gate '" + name + "'");
  return nominal_[i];
}

const Gate& Course::trueGate(const std::string& name) const {
  const int i = gateIndex(name);
  if (i < 0) throw std::out_of_range("unknown gate '" + name + "'");
  return true_[i];
}

std::vector<Gate> Course::trueRaceGates() const {
  std::vector<Gate> out;
  for (const auto& n : race_names_) out.push_back(trueGate(n));
  return out;
}

std::vector<Gate> Course::nominalRaceGates() const {
  std::vector<Gate> out;
  for (const auto& n : race_names_) out.push_back(nominalGate(n));
  return out;
}

void Course::setTrueNominal() {
  true_ = nominal_;
  true_source_ = "nominal";
}

// The corners of `located` in the order of `nominal`: a marker keeps its ID wherever the gate is moved,
// but some gate-locations files list a gate's corners in another order (the original 2019-02 draws list
// them cyclically where the nominal file does not). Picks the permutation that best matches the two
// shapes about their centres (perturbations turn a gate by a few degrees, never by a half turn).
std::array<Eigen::Vector3d, 4> matchCornerOrder(const std::array<Eigen::Vector3d, 4>& nominal,
                                                const std::array<Eigen::Vector3d, 4>& located) {
  Eigen::Vector3d cn = Eigen::Vector3d::Zero(), cl = Eigen::Vector3d::Zero();
  for (int k = 0; k < 4; ++k) {
    cn += nominal[k] / 4.0;
    cl += located[k] / 4.0;
  }
  std::array<int, 4> perm = {0, 1, 2, 3}, best = perm;
  double best_cost = std::numeric_limits<double>::infinity();
  do {
    double cost = 0.0;
    for (int k = 0; k < 4; ++k) cost += ((located[perm[k]] - cl) - (nominal[k] - cn)).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  std::array<Eigen::Vector3d, 4> out;
  for (int k = 0; k < 4; ++k) out[k] = located[best[k]];
  return out;
}

void Course::setTrueFromLocations(const std::string& path) {
  const YamlFile f = YamlFile::load(path);
  std::vector<Gate> gates = nominal_;
  for (const std::string& name : f.keys()) {
    const int i = gateIndex(name);
    if (i < 0) f.fail(name, "gate '" + name + "' is not in " + nominal_file_);
    gates[i].corners = matchCornerOrder(nominal_[i].corners, readGateCorners(f.child(name), "location"));
  }
  for (const auto& n : race_names_)
    if (!f.has(n)) f.fail(n, "race gate '" + n + "' missing");
  true_ = gates;
  true_source_ = path;
}

void Course::setTrueFromPerturbation(const std::string& path, double bound_scale) {
  const YamlFile f = YamlFile::load(path);
  std::vector<Gate> gates = nominal_;
  for (const std::string& name : f.keys()) {
    const int i = gateIndex(name);
    if (i < 0) f.fail(name, "gate '" + name + "' is not in " + nominal_file_);
    const GatePerturbation p = parsePerturbation(f, name);
    const Eigen::Vector3d bound = bound_scale * nominal_[i].perturbation_bound, v(p.dx, p.dy, p.yaw_deg);
    for (int k = 0; k < 3; ++k)
      if (std::abs(v[k]) > bound[k] + 1e-9)
        f.fail(name, std::string("perturbation ") + (k == 0 ? "dx" : k == 1 ? "dy" : "yaw_deg") + " " +
                         std::to_string(v[k]) + " exceeds the gate's bound " + std::to_string(bound[k]) +
                         (bound_scale != 1.0 ? " (" + std::to_string(bound_scale) + " x perturbation_bound)" : ""));
    gates[i].corners = perturbCorners(nominal_[i].corners, p, nominal_[i].pivot);
    gates[i].pivot += Eigen::Vector2d(p.dx, p.dy);
  }
  for (const auto& n : race_names_)
    if (!f.has(n)) f.fail(n, "race gate '" + n + "' missing");
  true_ = gates;
  true_source_ = path;
}

void Course::setTrueFromSeed(uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto draw = [&rng](double bound) {
    if (bound <= 0) return 0.0;
    return std::uniform_real_distribution<double>(-bound, bound)(rng);
  };
  true_ = nominal_;
  for (size_t i = 0; i < nominal_.size(); ++i) {
    GatePerturbation p;
    p.dx = draw(nominal_[i].perturbation_bound.x());
    p.dy = draw(nominal_[i].perturbation_bound.y());
    p.yaw_deg = draw(nominal_[i].perturbation_bound.z());
    true_[i].corners = perturbCorners(nominal_[i].corners, p, nominal_[i].pivot);
    true_[i].pivot += Eigen::Vector2d(p.dx, p.dy);
  }
  true_source_ = "seed " + std::to_string(seed);
}

std::string Course::trueLocationsYaml() const {
  std::string out;
  char buf[96];
  for (const Gate& g : true_) {
    out += g.name + ":\n  location: [";
    for (int k = 0; k < 4; ++k) {
      std::snprintf(buf, sizeof(buf), "%s[%.9g, %.9g, %.9g]", k ? ", " : "", g.corners[k].x(), g.corners[k].y(),
                    g.corners[k].z());
      out += buf;
    }
    out += "]\n";
  }
  return out;
}

}  // namespace dr
