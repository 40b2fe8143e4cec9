// Course files: every value is checked against its meaning, and the course loader and the nodes' /
// perception's gate loaders apply the same rules (one loader per file kind).
#include <gtest/gtest.h>

#include "perception/gate_perception.h"
#include "sim_test_util.h"

using namespace dr;
using namespace dr_test;

namespace {
const char* kChallenge =
    "flightgoggles_uav_dynamics:\n  init_pose: [0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0]\n"
    "challenge_name: \"t\"\ntimeout: 30.0\ngate_names: ['GateA', 'GateB']\ngate_width: 0.3\n";
const char* kGateA =
    "GateA:\n  nominal_location: [[10, -1, 1], [10, 1, 1], [10, 1, 3], [10, -1, 3]]\n  perturbation_bound: [1.0, 1.0, 10.0]\n";
const char* kGateB =
    "GateB:\n  nominal_location: [[20, -1, 1], [20, 1, 1], [20, 1, 3], [20, -1, 3]]\n  perturbation_bound: [1.0, 1.0, 10.0]\n";

std::string loadError(const std::string& challenge, const std::string& nominal, const std::string& tag) {
  return errorOf([&] { Course::load(writeTemp(tag + "_ch.yaml", challenge), writeTemp(tag + "_nom.yaml", nominal)); });
}
}  // namespace

TEST(CourseHardening, DuplicateGateIsAnErrorNotFirstOrLastWins) {
  const std::string e = loadError(kChallenge, std::string(kGateA) + kGateB + kGateA, "dup");
  EXPECT_TRUE(contains(e, "dup_nom.yaml") && contains(e, "'GateA'") && contains(e, "twice")) << e;
  // The perception / nodes' loader reads the same file through the same YAML layer.
  const std::string p = writeTemp("dup2_nom.yaml", std::string(kGateA) + kGateB + kGateA);
  EXPECT_TRUE(contains(errorOf([&] { loadNominalGates(YamlFile::load(p)); }), "twice"));
}

TEST(CourseHardening, PerturbationsAndBoundsAreCheckedAgainstTheirMeaning) {
  Course c = Course::load(writeTemp("pb_ch.yaml", kChallenge), writeTemp("pb_nom.yaml", std::string(kGateA) + kGateB));
  std::string e = errorOf([&] { c.setTrueFromPerturbation(writeTemp("pb_1.yaml", "GateA: '1e308,0,0'\nGateB: '0,0,0'\n")); });
  EXPECT_TRUE(contains(e, "pb_1.yaml") && contains(e, "GateA") && contains(e, "exceeds")) << e;
  e = errorOf([&] { c.setTrueFromPerturbation(writeTemp("pb_2.yaml", "GateA: '0,0,11'\nGateB: '0,0,0'\n")); });
  EXPECT_TRUE(contains(e, "yaw_deg") && contains(e, "exceeds")) << e;
  // Within the bound: accepted, and the gate moved by exactly that.
  c.setTrueFromPerturbation(writeTemp("pb_3.yaml", "GateA: '0.5,-0.5,0'\nGateB: '0,0,0'\n"));
  EXPECT_NEAR((c.trueGate("GateA").center() - Eigen::Vector3d(10.5, -0.5, 2)).norm(), 0.0, 1e-12);
  // Twice the bound is allowed only when asked for (the withdrawn 2019-02 draws).
  const std::string twice = writeTemp("pb_4.yaml", "GateA: '1.9,0,0'\nGateB: '0,0,0'\n");
  EXPECT_TRUE(contains(errorOf([&] { c.setTrueFromPerturbation(twice); }), "exceeds"));
  EXPECT_EQ(errorOf([&] { c.setTrueFromPerturbation(twice, 2.0); }), "");
  // A bound of 1e308 is refused at load.
  std::string big = kGateA;
  big.replace(big.find("[1.0, 1.0, 10.0]"), 16, "[1e308, 1.0, 10.0]");
  e = loadError(kChallenge, big + kGateB, "pb_5");
  EXPECT_TRUE(contains(e, "GateA.perturbation_bound") && contains(e, "outside")) << e;
  // Seeded draws stay finite and inside the bounds.
  for (uint64_t s = 0; s < 50; ++s) {
    c.setTrueFromSeed(s);
    const Eigen::Vector3d d = c.trueGate("GateA").center() - c.nominalGate("GateA").center();
    EXPECT_TRUE(d.allFinite());
    EXPECT_LE(std::abs(d.x()), 1.0 + 1e-9 + 2 * std::sin(10 * M_PI / 180));
  }
}

TEST(CourseHardening, CornersStartPoseAndArenaAreChecked) {
  std::string bad = kGateA;
  bad.replace(bad.find("[10, -1, 3]]"), 12, "[10, -1, 1]]");  // fourth corner = first
  std::string e = loadError(kChallenge, bad + kGateB, "c1");
  EXPECT_TRUE(contains(e, "GateA.nominal_location") && contains(e, "degenerate")) << e;
  bad = kGateA;
  bad.replace(bad.find("[10, -1, 3]]"), 12, "[13, -1, 3]]");  // fourth corner 3 m off the plane
  e = loadError(kChallenge, bad + kGateB, "c2");
  EXPECT_TRUE(contains(e, "GateA.nominal_location") && contains(e, "off the plane")) << e;
  std::string far = kGateB;
  for (const char* x : {"[20, -1, 1]", "[20, 1, 1]", "[20, 1, 3]", "[20, -1, 3]"}) {
    std::string r = x;
    r.replace(1, 2, "1e9");
    far.replace(far.find(x), std::string(x).size(), r);
  }
  e = loadError(kChallenge, std::string(kGateA) + far, "c3");
  EXPECT_TRUE(contains(e, "GateB.nominal_location") && contains(e, "outside the arena")) << e;
  std::string ch = kChallenge;
  ch.replace(ch.find("0.0, 0.0, 0.0, 1.0]"), 19, "0.0, 0.0, 0.0, 1e200]");
  e = loadError(ch, std::string(kGateA) + kGateB, "c4");
  EXPECT_TRUE(contains(e, "init_pose") && contains(e, "unit quaternion")) << e;
  ch = kChallenge;
  ch.replace(ch.find("[0.0, 0.0, 2.0,"), 15, "[0.0, 0.0, 5e3,");
  e = loadError(ch, std::string(kGateA) + kGateB, "c5");
  EXPECT_TRUE(contains(e, "init_pose") && contains(e, "outside the arena")) << e;
  ch = kChallenge;
  ch.replace(ch.find("['GateA', 'GateB']"), 18, "['GateA', ['GateB']]");
  e = loadError(ch, std::string(kGateA) + kGateB, "c6");
  EXPECT_TRUE(contains(e, "c6_ch.yaml") && contains(e, "gate_names") && contains(e, "not a string")) << e;
}

TEST(CourseHardening, CourseAndPerceptionLoadersAgreeOnEveryGateFile) {
  // Collinear corners: both refuse (they used to disagree).
  const std::string nom = writeTemp("agree_nom.yaml",
                                    "GateA:\n  nominal_location: [[10, -1, 1], [10, 0, 1], [10, 1, 1], [10, 2, 1]]\n"
                                    "  perturbation_bound: [0, 0, 0]\n" + std::string(kGateB));
  const std::string e1 = errorOf([&] { Course::load(writeTemp("agree_ch.yaml", kChallenge), nom); });
  const std::string e2 = errorOf([&] { loadNominalGates(YamlFile::load(nom)); });
  EXPECT_NE(e1, "");
  EXPECT_NE(e2, "");
  EXPECT_TRUE(contains(e2, "GateA.nominal_location")) << e2;
  // And both accept the official nominal file, with the same corners.
  const Course c = nominalCourse();
  const auto gates = loadNominalGates(YamlFile::load(nominalPath()));
  for (const Gate& g : c.nominalGates()) {
    ASSERT_TRUE(gates.count(g.name)) << g.name;
    for (int k = 0; k < 4; ++k) EXPECT_EQ(gates.at(g.name)[k], g.corners[k]);
  }
}
