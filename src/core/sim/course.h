// A race course: start pose, the gates (4 corners each, any name, any attitude) with perturbation
// bounds, the gate order of one lap (repeats allowed), the number of laps, timeout and gate_width; and
// the true (perturbed) gates, from a gate-locations file, a perturbation file, a seeded draw, or nominal.
// Loaded from a course file (config/courses/*.yaml, Course::loadFile) or from FlightGoggles' challenge +
// nominal gate files unchanged (Course::load; the AlphaPilot final course is such a pair).
#pragma once
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/config.h"

namespace dr {

struct Gate {
  std::string name;
  std::array<Eigen::Vector3d, 4> corners;  // the IR markers; corner k is marker ID "k+1"
  Eigen::Vector3d perturbation_bound = Eigen::Vector3d::Zero();  // max |dx| m, |dy| m, |yaw| deg
  double bound_dz = 0, bound_tilt_deg = 0;  // max |dz| m, |tilt| deg (course files; FlightGoggles: 0)
  Eigen::Vector2d pivot = Eigen::Vector2d::Zero();  // world x, y of the vertical yaw axis of a perturbation

  Eigen::Vector3d center() const;  // corner mean
  Eigen::Vector3d normal() const;  // unit normal of the plane through corners 0, 1, 2 (either sign)
  // The opening as a rectangle: corner indices in cyclic order starting at corner 0 (the corner
  // lists are not always cyclic), and the two edge directions from the first corner.
  std::array<int, 4> cyclicOrder() const;
  Eigen::Vector3d widthAxis() const;   // unit, along the edge closer to horizontal
  Eigen::Vector3d heightAxis() const;  // unit, the other edge
  double halfWidth() const;            // half the edge length along widthAxis, m
  double halfHeight() const;
};

class Course {
 public:
  // Nominal course; the true gates start equal to the nominal ones.
  enum class PivotModel { FlightGoggles, CornerMean };
  static Course load(const std::string& challenge_yaml, const std::string& nominal_yaml,
                     PivotModel pivots = PivotModel::FlightGoggles);
  // A course file (format: config/courses/README.md). `flightgoggles: {challenge, nominal}` in it names
  // FlightGoggles' pair instead, relative paths inside the AlphaPilot data folder (data_dir as
  // alphapilotDataDir). Every error names the file, the gate and the key.
  static Course loadFile(const std::string& course_yaml, const std::string& data_dir = "");
  // The default course: config/courses/alphapilot_final.yaml of the repository.
  static std::string defaultFile();

  // Replace the true gates. Race gates must appear in the file; other gates missing from it stay nominal.
  void setTrueFromLocations(const std::string& gate_locations_yaml);      // GateN: location: [[x,y,z] x4]
  // GateN: "dx,dy,yaw_deg", each within bound_scale x the gate's perturbation_bound (else ConfigError).
  void setTrueFromPerturbation(const std::string& perturbed_gates_yaml, double bound_scale = 1.0);
  // Uniform within bound_scale x each gate's bound (1: the official draw; 1.5: a harder class), std::mt19937_64.
  void setTrueFromSeed(uint64_t seed, double bound_scale = 1.0);
  void setTrueNominal();

  const std::vector<Gate>& nominalGates() const { return nominal_; }  // all gates, file order
  const std::vector<Gate>& trueGates() const { return true_; }        // same order as nominal
  const Gate& nominalGate(const std::string& name) const;  // throws std::out_of_range
  const Gate& trueGate(const std::string& name) const;
  int gateIndex(const std::string& name) const;  // -1 if unknown
  const std::vector<std::string>& raceGateNames() const { return race_names_; }  // every lap, in order
  int laps() const { return laps_; }
  int gatesPerLap() const { return static_cast<int>(race_names_.size()) / laps_; }
  std::vector<Gate> trueRaceGates() const;     // in race order
  std::vector<Gate> nominalRaceGates() const;  // in race order

  const Eigen::Vector3d& initPosition() const { return init_p_; }
  const Eigen::Quaterniond& initOrientation() const { return init_q_; }
  double timeout() const { return timeout_; }      // s
  double gateWidth() const { return gate_width_; }  // m, max distance to the gate plane for a pass
  const std::string& challengeName() const { return challenge_name_; }
  const std::string& trueSource() const { return true_source_; }  // "nominal", a file, "seed N"

  // The true gates in FlightGoggles' gate-locations format (loadable by setTrueFromLocations).
  std::string trueLocationsYaml() const;

 private:
  std::vector<Gate> nominal_, true_;
  std::vector<std::string> race_names_;
  int laps_ = 1;
  Eigen::Vector3d init_p_;
  Eigen::Quaterniond init_q_;
  double timeout_ = 300.0, gate_width_ = 0.3;  // s; m (course files; a challenge file sets its own)
  std::string challenge_name_, nominal_file_, true_source_ = "nominal";
};

}  // namespace dr
