#include "sim/referee.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace dr {

namespace {
// A number of the results file: %.6f, or .nan.
std::string yamlNumber(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6f", x);
  return std::isfinite(x) ? buf : ".nan";
}
}  // namespace

Referee::Referee(const Course& course, double inflation)
    : Referee(course.trueRaceGates(), course.gateWidth(), course.timeout(), inflation, course.gatesPerLap()) {}

Referee::Referee(const std::vector<Gate>& race_gates, double gate_width, double timeout, double inflation,
                 int gates_per_lap)
    : gates_(race_gates), gate_width_(gate_width), timeout_(timeout), inflation_(inflation) {
  const int n = static_cast<int>(gates_.size());
  gates_per_lap_ = gates_per_lap > 0 && n % gates_per_lap == 0 ? gates_per_lap : std::max(1, n);
  for (const Gate& g : gates_) results_.push_back({g.name});
}

bool Referee::isEvent(const Gate& g, const Eigen::Vector3d& p, double inflation, double gate_width) {
  Eigen::Vector3d lo = g.corners[0], hi = g.corners[0];
  for (int k = 1; k < 4; ++k) {
    lo = lo.cwiseMin(g.corners[k]);
    hi = hi.cwiseMax(g.corners[k]);
  }
  if (!((p.array() > lo.array() - inflation).all() && (p.array() < hi.array() + inflation).all())) return false;
  const Eigen::Vector3d n = (g.corners[2] - g.corners[0]).cross(g.corners[1] - g.corners[0]);
  return std::abs(n.dot(p - g.corners[2])) / n.norm() < gate_width;
}

void Referee::start(double t_arm) {
  if (started_) return;
  started_ = true;
  t_start_ = last_t_ = t_arm;
}

int Referee::update(double t, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  if (!started_ || finished()) return 0;
  const double speed = v.norm();
  speed_integral_ += speed * (t - last_t_);
  max_speed_ = std::max(max_speed_, speed);
  last_t_ = t;
  int fired = 0;
  for (size_t i = next_; i < gates_.size(); ++i) {
    if (blocked_ >= 0 && gates_[i].name == gates_[blocked_].name) continue;  // never twice in a row
    if (!isEvent(gates_[i], p, inflation_, gate_width_)) continue;
    for (size_t j = next_; j < i; ++j) results_[j].failed = true;
    results_[i].passed = true;
    results_[i].time = t - t_start_;
    results_[i].location = p;
    next_ = static_cast<int>(i) + 1;
    blocked_ = static_cast<int>(i);
    fired = 1;
    break;
  }
  if (next_ >= static_cast<int>(gates_.size())) {
    outcome_ = Outcome::Completed;
    lap_time_ = t - t_start_;
  } else if (t - t_start_ >= timeout_) {
    outcome_ = Outcome::Timeout;
  }
  return fired;
}

void Referee::collision(double t, const std::string& what) {
  if (finished()) return;
  if (started_) last_t_ = t;
  outcome_ = Outcome::Collision;
  collision_with_ = what;
}

void Referee::interrupt(double t) {
  if (finished()) return;
  if (started_) last_t_ = t;
  outcome_ = Outcome::Interrupted;
}

std::string Referee::outcomeName(Outcome o) {
  static const char* const names[] = {"running", "completed", "timeout", "collision", "interrupted"};
  return names[static_cast<int>(o)];
}

int Referee::gatesPassed() const {
  return static_cast<int>(std::count_if(results_.begin(), results_.end(), [](const auto& r) { return r.passed; }));
}

double Referee::lapTime() const {
  return outcome_ == Outcome::Completed ? lap_time_ : std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> Referee::lapSplits() const {
  std::vector<double> out;
  double prev = 0.0;
  for (int k = 0; k < laps(); ++k) {
    bool whole = true;
    for (int i = k * gates_per_lap_; i < (k + 1) * gates_per_lap_; ++i) whole = whole && results_[i].passed;
    const GateResult& last = results_[(k + 1) * gates_per_lap_ - 1];
    out.push_back(whole ? last.time - prev : std::numeric_limits<double>::quiet_NaN());
    if (last.passed) prev = last.time;
  }
  return out;
}

int Referee::lapsCompleted() const {
  const std::vector<double> splits = lapSplits();
  return static_cast<int>(std::count_if(splits.begin(), splits.end(), [](double s) { return std::isfinite(s); }));
}

double Referee::score() const { return outcome_ == Outcome::Completed ? 10.0 * gatesPassed() - lap_time_ : 0.0; }

double Referee::meanSpeed() const {
  const double T = last_t_ - t_start_;
  return T > 0 ? speed_integral_ / T : 0.0;
}

std::string Referee::resultsYaml() const {
  // FlightGoggles' reporter keys: Gate<i> (index in the race list) with Name, Success, Time,
  // Location; Result: Challenge Completed | Timed out | Collision | Interrupted.
  // As FlightGoggles' reporter (80b1a48): a gate appears once it is passed, or skipped (Success False)
  // because a later one was passed; the gates after the last one passed are left out.
  std::string out;
  char buf[256];
  size_t reached = 0;
  for (size_t i = 0; i < results_.size(); ++i)
    if (results_[i].passed) reached = i + 1;
  for (size_t i = 0; i < reached; ++i) {
    const GateResult& r = results_[i];
    out += "Gate" + std::to_string(i) + ":\n  Name: " + r.name + "\n  Success: '" + (r.passed ? "True" : "False") + "'\n";
    if (r.passed) {
      std::snprintf(buf, sizeof(buf), "  Time: %.6f\n  Location: [%.6f, %.6f, %.6f]\n", r.time, r.location.x(),
                    r.location.y(), r.location.z());
      out += buf;
    }
  }
  static const char* const results[] = {"Running", "Challenge Completed", "Timed out", "Collision", "Interrupted"};
  out += std::string("Result: ") + results[static_cast<int>(outcome_)] + "\n";
  out += "outcome: " + outcomeName(outcome_) + "\n";
  if (outcome_ == Outcome::Collision) out += "collision_with: " + collision_with_ + "\n";
  out += "lap_time: " + yamlNumber(lapTime()) + "\n";
  std::snprintf(buf, sizeof(buf), "score: %.6f\nmax_speed: %.6f\nmean_speed: %.6f\ngates_passed: %d\n", score(),
                maxSpeed(), meanSpeed(), gatesPassed());
  out += buf;
  // Ours, beyond FlightGoggles' keys: laps (each lap's duration; .nan unless every gate of it passed).
  std::snprintf(buf, sizeof(buf), "laps: %d\nlaps_completed: %d\nlap_splits: [", laps(), lapsCompleted());
  out += buf;
  const std::vector<double> splits = lapSplits();
  for (size_t k = 0; k < splits.size(); ++k) out += (k ? ", " : "") + yamlNumber(splits[k]);
  out += "]\n";
  return out;
}

void Referee::writeResultsYaml(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write results");
  f << resultsYaml();
  if (!f) throw std::runtime_error(path + ": write failed");
}

}  // namespace dr
