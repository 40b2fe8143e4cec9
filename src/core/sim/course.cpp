#include "sim/course.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include "common/gate_corners.h"
#include "sim/gate_frames.h"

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

// One lap's order flown `laps` times. A gate may recur, but never follow itself (across laps too): the
// referee would not count it twice in a row. Errors name `key` of `file`.
std::vector<std::string> raceOrder(const YamlFile& file, const std::string& key, const std::vector<std::string>& lap,
                                   int laps) {
  if (lap.empty()) file.fail(key, "empty list of gates");
  for (size_t i = 1; i < lap.size(); ++i)
    if (lap[i] == lap[i - 1]) file.fail(key, "gate '" + lap[i] + "' follows itself");
  if (laps > 1 && lap.front() == lap.back())
    file.fail(key, "gate '" + lap.front() + "' ends one lap and starts the next (it would follow itself)");
  std::vector<std::string> out;
  for (int k = 0; k < laps; ++k) out.insert(out.end(), lap.begin(), lap.end());
  return out;
}

// A perturbation of one gate: corners' = Rz(-yaw) (T(corners) - pivot) + pivot + (dx, dy, dz), where T
// tilts the gate by tilt_deg about its width axis through its centre (FlightGoggles: dz = tilt = 0).
struct GatePerturbation {
  double dx = 0, dy = 0, yaw_deg = 0, dz = 0, tilt_deg = 0;
};

GatePerturbation parsePerturbation(const YamlFile& file, const std::string& key) {
  const std::string s = file.getString(key);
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
  return {v[0], v[1], v[2]};
}

// A gate given as centre, heading of the flight direction through it (yaw_deg, about z), tilt about its
// width axis (tilt_deg; 90 = lying flat, flown upwards) and opening size [width, height]. Corners in
// cyclic order: upper left, upper right, lower right, lower left, seen along the flight direction.
std::array<Eigen::Vector3d, 4> cornersFromCenter(const YamlFile& g) {
  const Eigen::Vector3d c = g.getVector3("center");
  const double yaw = g.getDouble("yaw_deg", 0.0, -360.0, 360.0) * M_PI / 180.0;
  const double tilt = g.getDouble("tilt_deg", 0.0, -90.0, 90.0) * M_PI / 180.0;
  const std::vector<double> size = g.getDoubles("size", 2);
  for (int i = 0; i < 2; ++i)
    if (!(size[i] >= 0.3 && size[i] <= 50.0))
      g.fail("size", "opening " + std::string(i ? "height " : "width ") + std::to_string(size[i]) +
                         " m is outside [0.3, 50] m");
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-tilt, Eigen::Vector3d::UnitY())).toRotationMatrix();
  const double w = size[0] / 2, h = size[1] / 2;
  return {c + R * Eigen::Vector3d(0, w, h), c + R * Eigen::Vector3d(0, -w, h), c + R * Eigen::Vector3d(0, -w, -h),
          c + R * Eigen::Vector3d(0, w, -h)};
}

// The gate's perturbation_bound: [dx m, dy m, yaw deg], or (allow5) also [dx, dy, yaw, dz m, tilt deg].
void readBound(const YamlFile& g, bool allow5, Gate* gate) {
  const YAML::Node n = g.node()["perturbation_bound"];
  const std::vector<double> b = g.getDoubles("perturbation_bound", allow5 && n.IsSequence() && n.size() == 5 ? 5 : 3);
  const double hi[] = {100.0, 100.0, 180.0, 100.0, 45.0};
  for (size_t i = 0; i < b.size(); ++i)
    if (b[i] < 0 || b[i] > hi[i])
      g.fail("perturbation_bound", "bound " + std::to_string(b[i]) + " is outside [0, " +
                                       std::to_string(static_cast<int>(hi[i])) + (i == 2 || i == 4 ? "] deg" : "] m"));
  gate->perturbation_bound = Eigen::Vector3d(b[0], b[1], b[2]);
  if (b.size() == 5) {
    gate->bound_dz = b[3];
    gate->bound_tilt_deg = b[4];
  }
}

std::array<Eigen::Vector3d, 4> perturbCorners(const std::array<Eigen::Vector3d, 4>& corners,
                                              const GatePerturbation& p, const Eigen::Vector2d& pivot2) {
  std::array<Eigen::Vector3d, 4> c = corners;
  if (p.tilt_deg != 0.0) {  // about the width axis through the centre
    const Gate g{"", corners};
    const Eigen::Vector3d m = g.center();
    const Eigen::Matrix3d T = Eigen::AngleAxisd(p.tilt_deg * M_PI / 180.0, g.widthAxis()).toRotationMatrix();
    for (auto& x : c) x = T * (x - m) + m;
  }
  const Eigen::Vector3d pivot(pivot2.x(), pivot2.y(), 0.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(-p.yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (auto& x : c) x = R * (x - pivot) + pivot + Eigen::Vector3d(p.dx, p.dy, p.dz);
  return c;
}

// The pivot FlightGoggles used: the corner mean (README of the challenge data), but for the big diagonal gates 14
// and 22 (Unity origin 1.25 m off the mean along the gate): pivots fitted to the 50 official draws (both sets agree
// to 0.1 mm), used if the gate's nominal corner mean is the official one. pivot_model "corner_mean" skips them.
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

// `located` reordered to the corner order of `nominal`: a marker keeps its ID wherever the gate moves, but
// some gate-locations files list the corners in another order. The permutation that best matches the two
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

}  // namespace

Eigen::Vector3d Gate::widthAxis() const { return edges(*this).first.normalized(); }
Eigen::Vector3d Gate::heightAxis() const { return edges(*this).second.normalized(); }
double Gate::halfWidth() const { return edges(*this).first.norm() / 2.0; }
double Gate::halfHeight() const { return edges(*this).second.norm() / 2.0; }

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
  c.race_names_ = raceOrder(ch, "gate_names", ch.getStrings("gate_names"), 1);

  const YamlFile nom = YamlFile::load(nominal_yaml);
  c.nominal_file_ = nominal_yaml;
  for (const std::string& name : nom.keys()) {
    const YamlFile g = nom.child(name);
    Gate gate{name, readGateCorners(g, "nominal_location")};
    readBound(g, false, &gate);
    gate.pivot = pivots == PivotModel::FlightGoggles ? flightGogglesPivot(name, gate.corners)
                                                     : Eigen::Vector2d(gate.center().head<2>());
    c.nominal_.push_back(gate);
  }
  for (const std::string& n : c.race_names_)
    if (c.gateIndex(n) < 0) ch.fail("gate_names", "gate '" + n + "' is not in " + nominal_yaml);
  c.true_ = c.nominal_;
  return c;
}

std::string Course::defaultFile() { return repositoryRoot() + "/config/courses/alphapilot_final.yaml"; }

Course Course::loadFile(const std::string& path, const std::string& data_dir) {
  const YamlFile file = YamlFile::load(path);
  const YamlFile y = file.child("course");
  if (y.has("flightgoggles")) {  // FlightGoggles' challenge + nominal gate files, unchanged
    const YamlFile fg = y.child("flightgoggles");
    Course c = load(alphapilotFile(fg.getString("challenge"), data_dir), alphapilotFile(fg.getString("nominal"), data_dir));
    c.laps_ = y.getInt("laps", c.laps_, 1, 100);
    c.race_names_ = raceOrder(y, "laps", c.race_names_, c.laps_);
    file.refuseUnknownKeys();
    return c;
  }
  Course c;
  c.challenge_name_ = y.getString("name");
  c.nominal_file_ = path;
  c.laps_ = y.getInt("laps", c.laps_, 1, 100);
  c.timeout_ = y.getDouble("timeout", c.timeout_, 1.0, 1e5);
  c.gate_width_ = y.getDouble("gate_width", c.gate_width_, 0.01, 10.0);
  const YamlFile start = y.child("start");
  c.init_p_ = start.getVector3("position");
  c.init_q_ = Eigen::Quaterniond(
      Eigen::AngleAxisd(start.getDouble("yaw_deg", 0.0, -360.0, 360.0) * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  if (!insideArena(c.init_p_) || c.init_p_.z() < 0)
    start.fail("position", "start is outside the arena (z >= 0, |x|, |y|, |z| <= " +
                               std::to_string(static_cast<int>(kArenaLimit)) + " m)");
  const YamlFile gates = y.child("gates");
  for (const std::string& name : gates.keys()) {
    const YamlFile g = gates.child(name);
    Gate gate;
    gate.name = name;
    if (g.has("corners") == g.has("center")) g.fail("corners", "give either corners: [[x, y, z] x4] or center:");
    gate.corners = g.has("corners") ? readGateCorners(g, "corners") : cornersFromCenter(g);
    const std::string why = checkGateCorners(gate.corners);
    if (!why.empty()) g.fail(g.has("corners") ? "corners" : "center", why);
    if (g.has("perturbation_bound")) readBound(g, true, &gate);
    gate.pivot = gate.center().head<2>();
    c.nominal_.push_back(gate);
  }
  if (c.nominal_.empty()) y.fail("gates", "no gate");
  const std::vector<std::string> lap = y.getStrings("order");
  for (const std::string& n : lap)
    if (c.gateIndex(n) < 0) y.fail("order", "gate '" + n + "' is not defined under gates:");
  c.race_names_ = raceOrder(y, "order", lap, c.laps_);
  // The start must be clear of every gate frame (the vehicle would collide before it moves).
  const GateFrames frames(c.nominal_, GateFrameParams());
  const int hit = frames.sphereContact(c.init_p_, 0.3);
  if (hit >= 0) start.fail("position", "start is inside the frame of gate '" + c.nominal_[hit].name + "'");
  if (hit == GateFrames::kGround) start.fail("position", "start is within 0.3 m of the ground (z = 0)");
  file.refuseUnknownKeys();
  c.true_ = c.nominal_;
  return c;
}

int Course::gateIndex(const std::string& name) const {
  const auto it = std::find_if(nominal_.begin(), nominal_.end(), [&](const Gate& g) { return g.name == name; });
  return it == nominal_.end() ? -1 : static_cast<int>(it - nominal_.begin());
}

const Gate& Course::nominalGate(const std::string& name) const {
  const int i = gateIndex(name);
  if (i < 0) throw std::out_of_range("unknown gate '" + name + "'");
  return nominal_[i];
}

// The true gate has the nominal one's index.
const Gate& Course::trueGate(const std::string& name) const { return true_[&nominalGate(name) - nominal_.data()]; }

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

void Course::setTrueFromSeed(uint64_t seed, double bound_scale) {
  if (!(bound_scale > 0) || !std::isfinite(bound_scale)) throw std::invalid_argument("bound_scale must be > 0");
  std::mt19937_64 rng(seed);
  auto draw = [&rng, bound_scale](double bound) {
    if (bound <= 0) return 0.0;
    return std::uniform_real_distribution<double>(-bound_scale * bound, bound_scale * bound)(rng);
  };
  true_ = nominal_;
  for (size_t i = 0; i < nominal_.size(); ++i) {
    const Gate& g = nominal_[i];
    // Drawn in this order (a braced list is evaluated left to right); dz, tilt: course files only (else 0, no draw).
    const GatePerturbation p{draw(g.perturbation_bound.x()), draw(g.perturbation_bound.y()),
                             draw(g.perturbation_bound.z()), draw(g.bound_dz), draw(g.bound_tilt_deg)};
    true_[i].corners = perturbCorners(g.corners, p, g.pivot);
    true_[i].pivot += Eigen::Vector2d(p.dx, p.dy);
  }
  true_source_ = "seed " + std::to_string(seed) + (bound_scale == 1.0 ? "" : " (bounds x" + std::to_string(bound_scale) + ")");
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
