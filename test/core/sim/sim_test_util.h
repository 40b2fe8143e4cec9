// Shared helpers of the sim tests.
#pragma once
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

#include "common/config.h"
#include "sim/course.h"

namespace dr_test {

// FlightGoggles' AlphaPilot files, where they live (DR_ALPHAPILOT_DATA or ../shared/alphapilot).
inline std::string alphapilotPath(const std::string& rel) { return dr::alphapilotFile(rel); }
inline std::string challengePath() { return alphapilotPath("challenge_final.yaml"); }
inline std::string nominalPath() { return alphapilotPath("nominal_gate_locations.yaml"); }
inline dr::Course nominalCourse() { return dr::Course::load(challengePath(), nominalPath()); }

// Writes text to a fresh file under /tmp and returns its path.
inline std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/dr_sim_test_" + name;
  std::ofstream(path) << text;
  return path;
}

inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const dr::ConfigError& e) {
    return e.what();
  }
  return "";
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace dr_test

namespace dr_test {

// A two-gate test course: start at (0, y0, 2) facing +x; GateA at x = 10 and GateB at x = 20,
// 2 x 2 m openings centred at y = 0, z = 2 (cyclic corner order).
inline dr::Course twoGateCourse(double y0 = 0.0, const std::string& tag = "two") {
  const std::string ch = writeTemp(tag + "_challenge.yaml",
                                   "flightgoggles_uav_dynamics:\n  init_pose: [0.0, " + std::to_string(y0) +
                                       ", 2.0, 0.0, 0.0, 0.0, 1.0]\nchallenge_name: \"test\"\ntimeout: 30.0\n"
                                       "gate_names: ['GateA', 'GateB']\ngate_width: 0.3\n");
  const std::string nom = writeTemp(tag + "_nominal.yaml",
                                    "GateA:\n  nominal_location: [[10, -1, 1], [10, 1, 1], [10, 1, 3], [10, -1, 3]]\n"
                                    "  perturbation_bound: [0.0, 0.0, 0.0]\n"
                                    "GateB:\n  nominal_location: [[20, -1, 1], [20, 1, 1], [20, 1, 3], [20, -1, 3]]\n"
                                    "  perturbation_bound: [0.0, 0.0, 0.0]\n");
  return dr::Course::load(ch, nom);
}

}  // namespace dr_test
