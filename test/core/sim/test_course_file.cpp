// Course files (config/courses/): the library loads, gates given by centre + heading + tilt + size
// have the opening they describe, laps repeat the order, perturbations move and tilt gates within
// their bounds, and a malformed course names the file, the gate and the key.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sim/referee.h"
#include "sim_test_util.h"

using namespace dr;
using namespace dr_test;

namespace {
std::string library(const std::string& name) { return std::string(DR_SOURCE_DIR) + "/config/courses/" + name + ".yaml"; }

const char* kHead =
    "course:\n  name: t\n  laps: 1\n  start: {position: [0, 0, 2], yaw_deg: 0}\n";

std::string courseError(const std::string& text, const std::string& tag) {
  return errorOf([&] { Course::loadFile(writeTemp(tag + "_course.yaml", text)); });
}
}  // namespace

TEST(CourseFile, TheLibraryLoads) {
  struct Want {
    const char* name;
    size_t gates, race;
    int laps;
  };
  for (const Want& w : {Want{"alphapilot_final", 23, 11, 1}, Want{"figure_eight", 6, 12, 2}, Want{"split_s", 7, 7, 1},
                        Want{"slalom", 10, 10, 1}}) {
    const Course c = Course::loadFile(library(w.name));
    EXPECT_EQ(c.nominalGates().size(), w.gates) << w.name;
    EXPECT_EQ(c.raceGateNames().size(), w.race) << w.name;
    EXPECT_EQ(c.laps(), w.laps) << w.name;
    EXPECT_EQ(c.gatesPerLap() * c.laps(), static_cast<int>(w.race)) << w.name;
  }
  // The 3-D course: a gate at 6 m or more, and one stacked above another, flown the other way.
  const Course s = Course::loadFile(library("split_s"));
  const Gate& up = s.nominalGate("UP");
  const Gate& down = s.nominalGate("DOWN");
  EXPECT_GE(up.center().z(), 6.0);
  EXPECT_LT((up.center() - down.center()).head<2>().norm(), 0.01);
  EXPECT_GT(up.center().z() - down.center().z(), 3.0);
}

// The AlphaPilot course file is FlightGoggles' pair of files, unchanged.
TEST(CourseFile, AlphaPilotFileIsTheChallengePair) {
  const Course a = Course::loadFile(library("alphapilot_final")), b = nominalCourse();
  EXPECT_EQ(a.raceGateNames(), b.raceGateNames());
  ASSERT_EQ(a.nominalGates().size(), b.nominalGates().size());
  for (size_t i = 0; i < a.nominalGates().size(); ++i)
    for (int k = 0; k < 4; ++k) EXPECT_EQ(a.nominalGates()[i].corners[k], b.nominalGates()[i].corners[k]);
  EXPECT_EQ(a.initPosition(), b.initPosition());
  EXPECT_DOUBLE_EQ(a.gateWidth(), b.gateWidth());
  Course sa = a, sb = b;
  sa.setTrueFromSeed(7);
  sb.setTrueFromSeed(7);
  EXPECT_EQ(sa.trueLocationsYaml(), sb.trueLocationsYaml());  // the same draws
}

// centre + heading + tilt + size: the opening is that rectangle, its normal the flight direction.
TEST(CourseFile, CentreHeadingTiltAndSizeGiveTheOpening) {
  const std::string text = std::string(kHead) +
                           "  order: [A, B]\n  gates:\n"
                           "    A: {center: [10, 5, 3], yaw_deg: 90, size: [2.0, 1.5]}\n"
                           "    B: {center: [10, 20, 6], yaw_deg: 0, tilt_deg: 90, size: [1.8, 1.8]}\n";
  const Course c = Course::loadFile(writeTemp("geom_course.yaml", text));
  const Gate& a = c.nominalGate("A");
  EXPECT_TRUE(a.center().isApprox(Eigen::Vector3d(10, 5, 3), 1e-12));
  EXPECT_NEAR(std::abs(a.normal().dot(Eigen::Vector3d::UnitY())), 1.0, 1e-12);  // flown along +y
  EXPECT_NEAR(a.halfWidth(), 1.0, 1e-12);
  EXPECT_NEAR(a.halfHeight(), 0.75, 1e-12);
  const Gate& b = c.nominalGate("B");  // tilted 90 deg: lying flat, flown upwards
  EXPECT_NEAR(std::abs(b.normal().z()), 1.0, 1e-12);
  for (const auto& k : b.corners) EXPECT_NEAR(k.z(), 6.0, 1e-12);
}

TEST(CourseFile, LapsRepeatTheOrderAndGatesMayRecur) {
  const std::string text =
      "course:\n  name: t\n  laps: 3\n  start: {position: [0, 0, 2]}\n  order: [A, B, A, C]\n  gates:\n"
      "    A: {center: [10, 0, 2], size: [2, 2]}\n    B: {center: [20, 5, 2], yaw_deg: 90, size: [2, 2]}\n"
      "    C: {center: [10, 10, 2], yaw_deg: 180, size: [2, 2]}\n";
  const Course c = Course::loadFile(writeTemp("laps_course.yaml", text));
  EXPECT_EQ(c.laps(), 3);
  EXPECT_EQ(c.gatesPerLap(), 4);
  ASSERT_EQ(c.raceGateNames().size(), 12u);
  EXPECT_EQ(c.raceGateNames()[4], "A");
  EXPECT_EQ(c.raceGateNames()[11], "C");
  EXPECT_DOUBLE_EQ(c.timeout(), 300.0);  // the defaults: FlightGoggles' timeout and gate_width
  EXPECT_DOUBLE_EQ(c.gateWidth(), 0.3);
}

// Perturbations generalise FlightGoggles' (dx, dy, yaw about the pivot) with optional dz and tilt.
TEST(CourseFile, PerturbationsMoveAndTiltWithinTheBounds) {
  const std::string text = std::string(kHead) +
                           "  order: [A]\n  gates:\n"
                           "    A: {center: [10, 0, 4], size: [2, 2], perturbation_bound: [1.0, 0.5, 10.0, 0.8, 15.0]}\n";
  const Course base = Course::loadFile(writeTemp("pert_course.yaml", text));
  const Gate& nom = base.nominalGate("A");
  double max_dz = 0, max_tilt = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    Course c = base;
    c.setTrueFromSeed(seed);
    const Gate& g = c.trueGate("A");
    const Eigen::Vector3d d = g.center() - nom.center();
    EXPECT_LE(std::abs(d.x()), 1.0 + 0.2);  // the yaw about the centre moves nothing: only dx (+ tilt 0)
    EXPECT_LE(std::abs(d.z()), 0.8 + 1e-9);
    const double tilt = std::asin(std::min(1.0, std::abs(g.normal().z()))) * 180 / M_PI;
    EXPECT_LE(tilt, 15.0 + 1e-6);
    max_dz = std::max(max_dz, std::abs(d.z()));
    max_tilt = std::max(max_tilt, tilt);
    EXPECT_NEAR(g.halfWidth(), 1.0, 1e-9);  // a rigid motion: the opening keeps its size
    EXPECT_NEAR(g.halfHeight(), 1.0, 1e-9);
  }
  EXPECT_GT(max_dz, 0.6);  // the bounds are used, not just respected
  EXPECT_GT(max_tilt, 10.0);
}

TEST(CourseFile, MalformedCoursesNameFileGateAndKey) {
  const std::string gates = "  gates:\n    A: {center: [10, 0, 2], size: [2, 2]}\n";
  struct Case {
    const char* tag;
    std::string text;
    std::vector<std::string> want;
  };
  const std::vector<Case> cases = {
      {"corners3", std::string(kHead) + "  order: [A]\n  gates:\n    A: {corners: [[10, -1, 1], [10, 1, 1], [10, 1, 3]]}\n",
       {"gates.A.corners", "4 corners"}},
      {"undefined", std::string(kHead) + "  order: [A, Z]\n" + gates, {"order", "'Z'", "not defined"}},
      {"zerosize", std::string(kHead) + "  order: [A]\n  gates:\n    A: {center: [10, 0, 2], size: [0, 2]}\n",
       {"gates.A.size", "width 0"}},
      {"nan", std::string(kHead) + "  order: [A]\n  gates:\n    A: {center: [10, .nan, 2], size: [2, 2]}\n",
       {"gates.A.center", "finite"}},
      {"start_in_frame",
       "course:\n  name: t\n  start: {position: [10, 1.05, 2]}\n  order: [A]\n" + gates,
       {"start.position", "frame of gate 'A'"}},
      {"both", std::string(kHead) + "  order: [A]\n  gates:\n    A: {center: [10, 0, 2], size: [2, 2], corners: []}\n",
       {"gates.A.corners", "either"}},
      {"badbound", std::string(kHead) + "  order: [A]\n  gates:\n    A: {center: [10, 0, 2], size: [2, 2], perturbation_bound: [1, 1]}\n",
       {"gates.A.perturbation_bound"}},
      {"laps0", "course:\n  name: t\n  laps: 0\n  start: {position: [0, 0, 2]}\n  order: [A]\n" + gates, {"laps", "0"}},
      {"lapjoin", "course:\n  name: t\n  laps: 2\n  start: {position: [0, 0, 2]}\n  order: [A, B, A]\n" + gates +
                      "    B: {center: [20, 0, 2], size: [2, 2]}\n",
       {"order", "'A' ends one lap"}},
  };
  // FlightGoggles' pair follows the same order rules.
  const std::string ch = writeTemp("twice_ch.yaml",
                                   "flightgoggles_uav_dynamics:\n  init_pose: [0, 0, 2, 0, 0, 0, 1]\ntimeout: 30.0\n"
                                   "gate_names: ['Gate10', 'Gate10']\ngate_width: 0.3\n");
  const std::string twice = errorOf([&] { Course::load(ch, nominalPath()); });
  EXPECT_TRUE(contains(twice, "twice_ch.yaml") && contains(twice, "gate_names") && contains(twice, "follows itself"))
      << twice;
  for (const Case& c : cases) {
    const std::string e = courseError(c.text, c.tag);
    EXPECT_TRUE(contains(e, std::string(c.tag) + "_course.yaml")) << c.tag << ": " << e;
    for (const std::string& w : c.want) EXPECT_TRUE(contains(e, w)) << c.tag << ": '" << w << "' not in: " << e;
  }
}

// The referee on a course with laps and a recurring gate: a lap counts only with all its gates in
// order, and one pass through a recurring gate counts once.
TEST(CourseFile, RefereeCountsLapsAndOnePassOnce) {
  const std::string text =
      "course:\n  name: t\n  laps: 2\n  start: {position: [0, 0, 2]}\n  order: [A, B]\n  gates:\n"
      "    A: {center: [10, 0, 2], size: [2, 2]}\n    B: {center: [20, 0, 2], size: [2, 2]}\n";
  const Course c = Course::loadFile(writeTemp("ref_course.yaml", text));
  Referee r(c);
  r.start(0.0);
  const Eigen::Vector3d v(1, 0, 0);
  auto fly = [&](double t, double x) { return r.update(t, Eigen::Vector3d(x, 0, 2), v); };
  EXPECT_EQ(fly(1.0, 10.0), 1);  // A, lap 1
  EXPECT_EQ(fly(1.1, 10.05), 0);  // still in A's event region: not lap 2's A
  EXPECT_EQ(fly(1.2, 11.0), 0);
  EXPECT_EQ(fly(1.3, 10.0), 0);   // back through A before B: still not lap 2's A
  EXPECT_EQ(fly(2.0, 20.0), 1);  // B: lap 1 done
  EXPECT_EQ(fly(3.0, 15.0), 0);
  EXPECT_EQ(fly(4.0, 10.0), 1);  // A again, lap 2
  EXPECT_EQ(fly(5.0, 20.0), 1);  // B: lap 2 done, race completed
  EXPECT_EQ(r.outcome(), Referee::Outcome::Completed);
  EXPECT_EQ(r.lapsCompleted(), 2);
  ASSERT_EQ(r.lapSplits().size(), 2u);
  EXPECT_DOUBLE_EQ(r.lapSplits()[0], 2.0);
  EXPECT_DOUBLE_EQ(r.lapSplits()[1], 3.0);
  EXPECT_TRUE(contains(r.resultsYaml(), "laps_completed: 2"));
  // A lap with a skipped gate does not count, even though the race completes (FlightGoggles' rule).
  const std::string text3 =
      "course:\n  name: t\n  laps: 2\n  start: {position: [0, 0, 2]}\n  order: [A, B, C]\n  gates:\n"
      "    A: {center: [10, 0, 2], size: [2, 2]}\n    B: {center: [20, 0, 2], size: [2, 2]}\n"
      "    C: {center: [30, 0, 2], size: [2, 2]}\n";
  Referee s(Course::loadFile(writeTemp("ref3_course.yaml", text3)));
  s.start(0.0);
  auto at = [&](double t, double x) { return s.update(t, Eigen::Vector3d(x, 0, 2), v); };
  at(1.0, 10.0);  // A
  at(2.0, 30.0);  // C: lap 1's B skipped
  at(3.0, 10.0);  // lap 2: A, B, C
  at(4.0, 20.0);
  at(5.0, 30.0);
  EXPECT_EQ(s.outcome(), Referee::Outcome::Completed);
  EXPECT_EQ(s.gatesPassed(), 5);
  EXPECT_EQ(s.lapsCompleted(), 1);
  EXPECT_TRUE(std::isnan(s.lapSplits()[0]));
  EXPECT_DOUBLE_EQ(s.lapSplits()[1], 3.0);
}
