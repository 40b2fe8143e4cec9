// The whole racer against the simulator core in one process (the batch racer's path):
// the race completes, gates in order, and perception converges on the true gates.
#include <gtest/gtest.h>

#include <fstream>

#include "race/race_runner.h"

using namespace dr;

namespace {
const std::string kConfig = std::string(DR_SOURCE_DIR) + "/config";

Course course(uint64_t seed) {
  Course c = Course::load(alphapilotFile("challenge_final.yaml"), alphapilotFile("nominal_gate_locations.yaml"));
  c.setTrueFromSeed(seed);
  return c;
}
}  // namespace

TEST(Race, GeometricCompletesSeed0AndGateEstimatesConverge) {
  RaceConfig cfg = RaceConfig::defaults(kConfig);
  SimParams sp = SimParams::fromYaml(YamlFile::load(cfg.vehicle));
  RaceRunResult r = flyRace(sp, course(0), cfg);
  ASSERT_EQ(r.referee.outcome(), Referee::Outcome::Completed) << Referee::outcomeName(r.referee.outcome());
  EXPECT_EQ(r.referee.gatesPassed(), 11);
  double last = 0;
  for (const auto& g : r.referee.gates()) {
    EXPECT_TRUE(g.passed) << g.name;
    EXPECT_GT(g.time, last) << g.name;
    last = g.time;
  }
  EXPECT_LT(r.referee.lapTime(), 25.0);  // default profile: 21.4 s median over seeds 0-99
  // Seed 0 moves gates by up to ~3 m; every race gate's estimate ends within 0.3 m of the truth.
  for (const auto& g : r.gates) {
    EXPECT_GE(g.accepted, 5u) << g.name;  // noise-free pixels fix a gate in a few views
    EXPECT_LT(g.error, 0.3) << g.name;
  }
  EXPECT_EQ(r.invalid_commands, 0);
}

TEST(Race, NominalRacerFailsWithoutPerceptionOnAPerturbedCourse) {
  // The same racer with the camera off flies the nominal map: on seed 0 Gate1 is 3 m off, so
  // it cannot complete. This is what perception is for (and shows the test above can fail).
  RaceConfig cfg = RaceConfig::defaults(kConfig);
  SimParams sp = SimParams::fromYaml(YamlFile::load(cfg.vehicle));
  sp.camera_enabled = false;
  RaceRunResult r = flyRace(sp, course(0), cfg);
  EXPECT_LT(r.referee.gatesPassed(), 11);
}

// The diagnostic of batch_racer --known-gates: the planner takes the true gates, so with the camera off (the
// race above fails) it completes; certain from the start it is faster than the race with perception (the
// gates not yet seen cost time: docs/results.md "Where the time goes"). A gate missing from the truth is refused.
TEST(Race, KnownGatesDiagnosticFliesTheTrueGates) {
  RaceConfig cfg = RaceConfig::defaults(kConfig);
  SimParams sp = SimParams::fromYaml(YamlFile::load(cfg.vehicle));
  const RaceRunResult seen = flyRace(sp, course(0), cfg);
  ASSERT_EQ(seen.referee.outcome(), Referee::Outcome::Completed);
  sp.camera_enabled = false;
  RaceRunOptions opt;
  opt.known_gates = RaceStack::KnownGates::Certain;
  const RaceRunResult known = flyRace(sp, course(0), cfg, opt);
  ASSERT_EQ(known.referee.outcome(), Referee::Outcome::Completed) << Referee::outcomeName(known.referee.outcome());
  EXPECT_EQ(known.referee.gatesPassed(), 11);
  EXPECT_LT(known.referee.lapTime(), seen.referee.lapTime());
  std::printf("seed 0: lap %.3f s with perception, %.3f s with the true gates known\n", seen.referee.lapTime(),
              known.referee.lapTime());
  const Course c = course(0);
  std::map<std::string, GateCorners> nominal, partial;
  for (const Gate& g : c.nominalGates()) nominal[g.name] = g.corners;
  RaceStack stack(cfg, nominal, c.raceGateNames(), c.initPosition());
  partial = nominal;
  partial.erase(c.raceGateNames().back());
  try {
    stack.setKnownGates(partial, RaceStack::KnownGates::Certain);
    FAIL() << "accepted known gates without " << c.raceGateNames().back();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(c.raceGateNames().back()), std::string::npos) << e.what();
  }
}

TEST(Race, BadConfigFileIsNamed) {
  RaceConfig cfg = RaceConfig::defaults(kConfig);
  cfg.profile = "/nonexistent/planner.yaml";
  SimParams sp = SimParams::fromYaml(YamlFile::load(cfg.vehicle));
  try {
    flyRace(sp, course(0), cfg);
    FAIL() << "no error for a missing planner file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/planner.yaml"), std::string::npos);
  }
}

// Every course of the library through the whole racer (course files, laps, recurring gates, the
// split-S's stacked gates, the slalom's 90 deg turns): at its nominal gates with the default profile,
// no per-course setting, it completes with every gate in order and every lap counted, perturbed
// draws included (seeds 3 and 10: on seed 10 the figure-eight's RB is first seen late; without the
// look-ahead yaw it was hit).
TEST(Race, EveryLibraryCourseIsFlownWithEveryGateAndLap) {
  RaceConfig cfg = RaceConfig::defaults(kConfig);
  const SimParams sp = SimParams::fromYaml(YamlFile::load(cfg.vehicle));
  for (const char* name : {"alphapilot_final", "figure_eight", "split_s", "slalom"}) {
    Course c = Course::loadFile(kConfig + "/courses/" + name + ".yaml");
    for (int draw : {-1, 3, 10}) {
      if (draw >= 0) c.setTrueFromSeed(draw);
      const RaceRunResult r = flyRace(sp, c, cfg);
      EXPECT_EQ(r.referee.outcome(), Referee::Outcome::Completed) << name << " draw " << draw << ": "
                                                                  << Referee::outcomeName(r.referee.outcome()) << " "
                                                                  << r.referee.collisionWith();
      EXPECT_EQ(r.referee.gatesPassed(), static_cast<int>(c.raceGateNames().size())) << name;
      EXPECT_EQ(r.referee.lapsCompleted(), c.laps()) << name;
      for (const auto& g : r.gates) EXPECT_LT(g.error, 0.3) << name << " " << g.name;
    }
  }
}

// The planner told a drag 30 % below the vehicle's (the no-cliff sweep's cell that lost 11 of 200 races) plans with
// the drag the IMU measures once it has flown (long_horizon.drag_prior_std); with the estimate off it keeps 0.07.
TEST(Race, APlannerToldTheWrongDragPlansWithTheMeasuredOne) {
  RaceConfig cfg = RaceConfig::defaults(kConfig);
  const std::string profile = ::testing::TempDir() + "/drag_low.yaml", source = cfg.profile;
  const auto write = [&](const std::string& prior_std) {
    std::ifstream in(source);
    std::ofstream out(profile);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("  drag_coefficient:", 0) == 0) line = "  drag_coefficient: 0.07";
      if (line.rfind("  drag_prior_std:", 0) == 0) line = "  drag_prior_std: " + prior_std;
      out << line << "\n";
    }
  };
  SimParams sp = SimParams::fromYaml(YamlFile::load(cfg.vehicle));
  cfg.profile = profile;
  write("0.05");
  const RaceRunResult r = flyRace(sp, course(0), cfg);
  ASSERT_EQ(r.referee.outcome(), Referee::Outcome::Completed) << Referee::outcomeName(r.referee.outcome());
  EXPECT_NEAR(r.drag_estimate, 0.1, 0.002);
  EXPECT_NEAR(r.drag_planned, 0.1, 1e-12);
  write("0");
  const RaceRunResult off = flyRace(sp, course(0), cfg);
  EXPECT_TRUE(std::isnan(off.drag_planned));
}

// The long-horizon stage refuses an IMU sample that is not finite (the node counts it on /diagnostics).
TEST(Race, TheLongHorizonStageRefusesAnImuSampleNotFinite) {
  const RaceConfig cfg = RaceConfig::defaults(kConfig);
  const PlannerParams pp = PlannerParams::fromYaml(loadConfig(cfg.profile, ConfigKind::Profile));
  ASSERT_GT(pp.long_horizon.drag_prior_std, 0.0);  // the default estimates the drag
  const Course c = course(0);
  std::vector<GateCorners> corners;
  for (const auto& n : c.raceGateNames()) corners.push_back(c.nominalGate(n).corners);
  LongHorizonTracker tracker(pp, c.raceGateNames(), corners);
  LongHorizonStage stage(&tracker, c.raceGateNames(), pp);
  EXPECT_TRUE(stage.imu(0.1, Eigen::Vector3d(0, 0, 9.81)));
  EXPECT_FALSE(stage.imu(0.2, Eigen::Vector3d(NAN, 0, 9.81)));
  EXPECT_FALSE(stage.imu(NAN, Eigen::Vector3d(0, 0, 9.81)));
}
