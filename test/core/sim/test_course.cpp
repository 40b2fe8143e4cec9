// Course loading, perturbation model against the official draws, seeded draws, bad files.
#include <gtest/gtest.h>

#include <cmath>

#include "common/types.h"
#include "sim/course.h"
#include "sim_test_util.h"

using namespace dr;
using namespace dr_test;

TEST(Course, LoadsChallengeAndNominalGatesUnchanged) {
  const Course c = nominalCourse();
  EXPECT_EQ(c.nominalGates().size(), 23u);
  ASSERT_EQ(c.raceGateNames().size(), 11u);
  EXPECT_EQ(c.raceGateNames().front(), "Gate10");
  EXPECT_EQ(c.raceGateNames().back(), "Gate6");
  EXPECT_DOUBLE_EQ(c.timeout(), 300.0);
  EXPECT_DOUBLE_EQ(c.gateWidth(), 0.3);
  EXPECT_TRUE(c.initPosition().isApprox(Eigen::Vector3d(18.0, -23.0, 5.3)));
  EXPECT_NEAR(yawOf(c.initOrientation()), M_PI / 2, 1e-3);
  EXPECT_EQ(c.trueSource(), "nominal");
  // Opening sizes from the README: ~1.80 x 1.85 m (Gates 6, 9, 10, 23; corners not cyclic),
  // ~5.5 x 3.2 m (Gates 14, 22).
  for (const char* n : {"Gate6", "Gate9", "Gate10", "Gate23"}) {
    const Gate& g = c.nominalGate(n);
    EXPECT_NEAR(2 * g.halfWidth(), 1.80, 0.02) << n;
    EXPECT_NEAR(2 * g.halfHeight(), 1.85, 0.02) << n;
    EXPECT_EQ(g.cyclicOrder()[2], 3) << n;  // corner 3 is the diagonal of corner 0
    EXPECT_NEAR(g.normal().z(), 0.0, 1e-3) << n;
  }
  for (const char* n : {"Gate14", "Gate22"}) {
    const Gate& g = c.nominalGate(n);
    EXPECT_NEAR(2 * g.halfWidth(), 5.5, 0.3) << n;
    EXPECT_NEAR(2 * g.halfHeight(), 3.2, 0.3) << n;
  }
  const Gate& g1 = c.nominalGate("Gate1");  // cyclic corner order
  EXPECT_EQ(g1.cyclicOrder()[2], 2);
  EXPECT_NEAR(std::abs(g1.normal().x()), 1.0, 1e-3);
  EXPECT_TRUE(g1.center().isApprox(Eigen::Vector3d(-0.009000540, -33.913, 2.1031115), 1e-6));
  EXPECT_NEAR(std::abs(c.nominalGate("Gate12").normal().z()), 1.0, 1e-3);  // the horizontal gate
}

namespace {
// Largest corner distance, corner by corner, between the course's true gates and a gate-locations
// file. The loader puts each gate's corners in the nominal order (the original 2019-02 files list
// many gates' corners in another order), so no matching is needed here.
double maxErrorAgainst(const Course& c, const std::string& locations, std::string* worst) {
  Course ref = c;
  ref.setTrueFromLocations(locations);
  double e = 0;
  for (size_t i = 0; i < c.trueGates().size(); ++i)
    for (int k = 0; k < 4; ++k) {
      const double d = (c.trueGates()[i].corners[k] - ref.trueGates()[i].corners[k]).norm();
      if (d > e) {
        e = d;
        *worst = c.trueGates()[i].name;
      }
    }
  return e;
}
}  // namespace

TEST(Course, PerturbationReproducesTestvectors) {
  for (int k = 0; k < 3; ++k) {
    Course c = nominalCourse();
    c.setTrueFromPerturbation(alphapilotPath("testvectors/perturbed_gates_" + std::to_string(k) + ".yaml"));
    std::string worst;
    const double e = maxErrorAgainst(c, alphapilotPath("testvectors/gate_locations_" + std::to_string(k) + ".yaml"), &worst);
    std::printf("[ testvector %d ] max corner error %.4f m (%s)\n", k, e, worst.c_str());
    EXPECT_LT(e, 0.1) << worst;
    EXPECT_EQ(c.trueSource(), alphapilotPath("testvectors/perturbed_gates_" + std::to_string(k) + ".yaml"));
  }
}

// All 50 official draws, with FlightGoggles' pivots (within 0.1 m; in fact about 1 cm) and with
// the README's corner-mean pivot (within 0.02 m except the big diagonal gates 14 and 22: 0.11 m).
TEST(Course, PerturbationReproducesAllOfficialDraws) {
  for (auto model : {Course::PivotModel::FlightGoggles, Course::PivotModel::CornerMean}) {
    const bool fg = model == Course::PivotModel::FlightGoggles;
    for (const char* dir : {"regenerated_2019-03-16", "original_2019-02"}) {
      double worst_all = 0;
      std::string worst_gate;
      for (int k = 0; k < 25; ++k) {
        Course c = Course::load(challengePath(), nominalPath(), model);
        const std::string base = alphapilotPath(std::string("official_draws/") + dir + "/");
        // The withdrawn 2019-02 draws were drawn from twice the published bounds (up to 1.9994 x).
        const double scale = std::string(dir) == "original_2019-02" ? 2.0 : 1.0;
        c.setTrueFromPerturbation(base + "perturbed_gates_" + std::to_string(k) + ".yaml", scale);
        std::string worst;
        const double e = maxErrorAgainst(c, base + "gate_locations_" + std::to_string(k) + ".yaml", &worst);
        EXPECT_LT(e, fg ? 0.1 : 0.115) << dir << " draw " << k << " " << worst;
        if (!fg && worst != "Gate14" && worst != "Gate22") {
          EXPECT_LT(e, 0.02) << dir << " draw " << k << " " << worst;
        }
        if (e > worst_all) {
          worst_all = e;
          worst_gate = worst + " draw " + std::to_string(k);
        }
      }
      std::printf("[ %s, %s pivot ] 25 draws, max corner error %.4f m (%s)\n", dir, fg ? "FlightGoggles" : "corner-mean",
                  worst_all, worst_gate.c_str());
    }
  }
}

TEST(Course, ScaledDrawsReachBeyondTheBoundsAndStayInsideTheScaledOnes) {
  const Course nom = nominalCourse();
  double beyond = 0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    Course c = nom;
    c.setTrueFromSeed(seed, 1.5);
    for (size_t i = 0; i < nom.nominalGates().size(); ++i) {
      const Gate& n = nom.nominalGates()[i];
      if (n.perturbation_bound.x() <= 0) continue;
      const Eigen::Vector3d d = c.trueGates()[i].center() - n.center();
      // yaw about the pivot moves the centre by at most |centre - pivot| x yaw
      const double lever = (n.center().head<2>() - n.pivot).norm() * 1.5 * n.perturbation_bound.z() * M_PI / 180;
      EXPECT_LE(std::abs(d.x()), 1.5 * n.perturbation_bound.x() + lever + 1e-6) << n.name;
      beyond = std::max(beyond, std::abs(d.x()) / n.perturbation_bound.x());
    }
  }
  EXPECT_GT(beyond, 1.2);  // draws do leave the official bounds
  Course c = nom;
  EXPECT_THROW(c.setTrueFromSeed(1, 0.0), std::invalid_argument);
  EXPECT_THROW(c.setTrueFromSeed(1, std::nan("")), std::invalid_argument);
}

TEST(Course, SeededDrawsStayInsideBoundsAndRepeat) {
  const Course nom = nominalCourse();
  for (uint64_t seed = 0; seed < 50; ++seed) {
    Course c = nom;
    c.setTrueFromSeed(seed);
    for (size_t i = 0; i < nom.nominalGates().size(); ++i) {
      const Gate& n = nom.nominalGates()[i];
      const Gate& t = c.trueGates()[i];
      // Yaw: the horizontal direction of corner 0 about the centre turns by at most the bound.
      const Eigen::Vector3d a = n.corners[0] - n.center(), b = t.corners[0] - t.center();
      const double yaw = std::atan2(a.x() * b.y() - a.y() * b.x(), a.x() * b.x() + a.y() * b.y());
      if (a.head<2>().norm() > 0.1) {
        EXPECT_LE(std::abs(yaw) * 180 / M_PI, n.perturbation_bound.z() + 1e-6) << n.name;
      }
      // Shift: what is left after turning about the pivot.
      const Eigen::Vector3d pivot(n.pivot.x(), n.pivot.y(), 0.0);
      const Eigen::Vector3d d = t.center() - (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * (n.center() - pivot) + pivot);
      EXPECT_LE(std::abs(d.x()), n.perturbation_bound.x() + 1e-6) << n.name;
      EXPECT_LE(std::abs(d.y()), n.perturbation_bound.y() + 1e-6) << n.name;
      EXPECT_NEAR(d.z(), 0.0, 1e-9);
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(t.corners[k].z(), n.corners[k].z(), 1e-9);
    }
  }
  Course a = nom, b = nom, d = nom;
  a.setTrueFromSeed(7);
  b.setTrueFromSeed(7);
  d.setTrueFromSeed(8);
  EXPECT_EQ(a.trueLocationsYaml(), b.trueLocationsYaml());
  EXPECT_NE(a.trueLocationsYaml(), d.trueLocationsYaml());
  EXPECT_EQ(a.trueSource(), "seed 7");
  // Gates with zero bounds never move.
  EXPECT_EQ(a.trueGate("Gate3").corners[0], nom.nominalGate("Gate3").corners[0]);
}

TEST(Course, LocationsYamlRoundTrips) {
  Course c = nominalCourse();
  c.setTrueFromSeed(3);
  const std::string path = writeTemp("roundtrip.yaml", c.trueLocationsYaml());
  Course r = nominalCourse();
  r.setTrueFromLocations(path);
  for (size_t i = 0; i < c.trueGates().size(); ++i)
    for (int k = 0; k < 4; ++k) EXPECT_LT((c.trueGates()[i].corners[k] - r.trueGates()[i].corners[k]).norm(), 1e-6);
}

TEST(Course, BadFilesNameFileKeyAndValue) {
  const std::string ch_missing = writeTemp("ch_missing.yaml",
                                           "flightgoggles_uav_dynamics:\n  init_pose: [0, 0, 1, 0, 0, 0, 1]\n"
                                           "timeout: 300.0\ngate_names: ['Gate10', 'Gate99']\ngate_width: 0.3\n");
  std::string e = errorOf([&] { Course::load(ch_missing, nominalPath()); });
  EXPECT_TRUE(contains(e, "ch_missing.yaml") && contains(e, "gate_names") && contains(e, "Gate99")) << e;

  const std::string ch_pose = writeTemp("ch_pose.yaml",
                                        "flightgoggles_uav_dynamics:\n  init_pose: [0, 0, 1]\n"
                                        "timeout: 300.0\ngate_names: ['Gate10']\ngate_width: 0.3\n");
  e = errorOf([&] { Course::load(ch_pose, nominalPath()); });
  EXPECT_TRUE(contains(e, "ch_pose.yaml") && contains(e, "init_pose")) << e;

  const std::string ch_ok = writeTemp("ch_ok.yaml",
                                      "flightgoggles_uav_dynamics:\n  init_pose: [0, 0, 1, 0, 0, 0, 1]\n"
                                      "timeout: 300.0\ngate_names: ['Gate1']\ngate_width: 0.3\n");
  const std::string nom_bad = writeTemp("nom_bad.yaml",
                                        "Gate1:\n  nominal_location: [[0, 0, 1], [0, 1, 1], [0, 1]]\n"
                                        "  perturbation_bound: [1, 1, 1]\n");
  e = errorOf([&] { Course::load(ch_ok, nom_bad); });
  EXPECT_TRUE(contains(e, "nom_bad.yaml") && contains(e, "Gate1.nominal_location")) << e;

  const std::string nom_nan = writeTemp("nom_nan.yaml",
                                        "Gate1:\n  nominal_location: [[0, 0, 1], [0, 1, 1], [0, 1, abc], [0, 0, 0]]\n"
                                        "  perturbation_bound: [1, 1, 1]\n");
  e = errorOf([&] { Course::load(ch_ok, nom_nan); });
  EXPECT_TRUE(contains(e, "nom_nan.yaml") && contains(e, "Gate1.nominal_location") && contains(e, "abc")) << e;

  const std::string nom_bound = writeTemp("nom_bound.yaml",
                                          "Gate1:\n  nominal_location: [[0, 0, 1], [0, 1, 1], [0, 1, 0], [0, 0, 0]]\n");
  e = errorOf([&] { Course::load(ch_ok, nom_bound); });
  EXPECT_TRUE(contains(e, "Gate1.perturbation_bound") && contains(e, "missing")) << e;

  Course c = nominalCourse();
  const std::string pert_bad = writeTemp("pert_bad.yaml", "Gate10: 0.5,zz,1.0\n");
  e = errorOf([&] { c.setTrueFromPerturbation(pert_bad); });
  EXPECT_TRUE(contains(e, "pert_bad.yaml") && contains(e, "Gate10") && contains(e, "0.5,zz,1.0")) << e;
  const std::string pert_two = writeTemp("pert_two.yaml", "Gate10: 0.5,1.0\n");
  e = errorOf([&] { c.setTrueFromPerturbation(pert_two); });
  EXPECT_TRUE(contains(e, "pert_two.yaml") && contains(e, "Gate10") && contains(e, "0.5,1.0")) << e;
  const std::string pert_missing = writeTemp("pert_missing.yaml", "Gate10: 0.5,0.1,1.0\n");
  e = errorOf([&] { c.setTrueFromPerturbation(pert_missing); });
  EXPECT_TRUE(contains(e, "pert_missing.yaml") && contains(e, "Gate21") && contains(e, "missing")) << e;
  const std::string loc_unknown = writeTemp("loc_unknown.yaml", "Gate77:\n  location: [[0, 0, 1], [0, 1, 1], [0, 1, 0], [0, 0, 0]]\n");
  e = errorOf([&] { c.setTrueFromLocations(loc_unknown); });
  EXPECT_TRUE(contains(e, "loc_unknown.yaml") && contains(e, "Gate77")) << e;
  const std::string loc_bad = writeTemp("loc_bad.yaml", "Gate10:\n  location: [[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 0]]\n");
  e = errorOf([&] { c.setTrueFromLocations(loc_bad); });
  EXPECT_TRUE(contains(e, "loc_bad.yaml") && contains(e, "Gate10.location") && contains(e, "degenerate")) << e;
  e = errorOf([&] { c.setTrueFromLocations("/nonexistent/gates.yaml"); });
  EXPECT_TRUE(contains(e, "/nonexistent/gates.yaml")) << e;
  // A failed load leaves the course unchanged.
  EXPECT_EQ(c.trueSource(), "nominal");
}
