// The reprojection gate filter's covariance against its error: synthetic approaches to a perturbed gate, pixels
// with known noise (and float32 rounding, as FlightGoggles' IRMarker carries them), the vehicle's pose exact. The
// filter estimates the noise from the views, with the same settings at every noise level; the centre's NEES per
// degree of freedom must average within [0.5, 2] (1 when consistent). The same views with the pixel noise fixed at
// half or twice the truth (2x over- or under-confident in std) fall outside that range.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/nees.h"
#include "common/types.h"
#include "perception/gate_perception.h"

using namespace dr;

namespace {

const std::string kDir = std::string(DR_SOURCE_DIR) + "/config/";

struct Approaches {
  NeesSum nees;
  double pixel_std = 0;  // the filter's estimate at the end of the last approach
};

// `trials` approaches (each after 100 views of another gate) from 24 m to 4 m, swaying sideways and up and down (views of all four markers, and of two or
// three where a corner leaves the image), of Gate2 moved up to 1 m and turned up to 4 deg.
Approaches approaches(const GatePerceptionParams& params, double noise_px, int trials = 30) {
  const CameraIntrinsics camera =
      CameraIntrinsics::fromYaml(YamlFile::load(kDir + "vehicle/flightgoggles.yaml").child("camera"));
  const auto nominal = loadNominalGates(YamlFile::load(alphapilotFile("nominal_gate_locations.yaml")));
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Approaches run;
  for (int trial = 0; trial < trials; ++trial) {
    GatePerception gp(params, camera, defaultBodyToCamera(), nominal, {"Gate13", "Gate2"});
    const GateCorners& nom = nominal.at("Gate2");
    {  // as in a race, the camera has delivered before: 100 views of another gate, from 8 m
      const GateCorners& g = nominal.at("Gate13");
      const Eigen::Vector3d c = (g[0] + g[1] + g[2] + g[3]) / 4.0, w = g[1] - g[0];
      const Eigen::Vector3d normal = Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d(w.x(), w.y(), 0)).normalized();
      for (int v = 0; v < 100; ++v) {
        Eigen::Isometry3d T_wb = Eigen::Isometry3d::Identity();
        T_wb.translation() = c - 8.0 * normal + 0.02 * v * Eigen::Vector3d::UnitZ().cross(normal);
        T_wb.linear() = Eigen::AngleAxisd(std::atan2(normal.y(), normal.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
        auto markers = projectMarkers(camera, T_wb * defaultBodyToCamera(), "Gate13", g);
        for (auto& m : markers) {
          m.px += noise_px * Eigen::Vector2d(n01(rng), n01(rng));
          m.px = Eigen::Vector2d(asFloat32(m.px.x()), asFloat32(m.px.y()));
        }
        gp.update(-10.0 + v / 60.0, markers, T_wb.translation(), Eigen::Quaterniond(T_wb.linear()));
      }
    }
    const Eigen::Vector3d c0 = (nom[0] + nom[1] + nom[2] + nom[3]) / 4.0;
    const Eigen::Vector3d shift(u(rng), u(rng), 0.3 * u(rng));
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(4.0 * M_PI / 180 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    GateCorners truth;
    for (int k = 0; k < 4; ++k) truth[k] = turn * (nom[k] - c0) + c0 + shift;
    const Eigen::Vector3d centre = c0 + shift;
    // The gate's normal (horizontal, across its widest pair of corners) and the approach along it.
    const Eigen::Vector3d w = (nom[1] - nom[0]).norm() > (nom[2] - nom[1]).norm() ? nom[1] - nom[0] : nom[2] - nom[1];
    const Eigen::Vector3d n = Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d(w.x(), w.y(), 0)).normalized();
    const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(n);
    const double phase = M_PI * u(rng);
    for (int v = 0; v < 80; ++v) {
      const double d = 24.0 - 0.25 * v;
      Eigen::Isometry3d T_wb = Eigen::Isometry3d::Identity();
      T_wb.translation() = centre - d * n + 0.25 * d * std::sin(0.2 * v + phase) * side +
                           0.1 * d * std::cos(0.3 * v + phase) * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d look = centre - T_wb.translation();
      T_wb.linear() = (Eigen::AngleAxisd(std::atan2(look.y(), look.x()) + 0.3 * std::sin(0.5 * v), Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()))
                          .toRotationMatrix();
      auto markers = projectMarkers(camera, T_wb * defaultBodyToCamera(), "Gate2", truth);
      for (auto& m : markers) {
        m.px += noise_px * Eigen::Vector2d(n01(rng), n01(rng));
        m.px = Eigen::Vector2d(asFloat32(m.px.x()), asFloat32(m.px.y()));
      }
      const double t = v / 60.0;
      gp.update(t, markers, T_wb.translation(), Eigen::Quaterniond(T_wb.linear()));
      const auto* e = gp.estimate("Gate2");
      if (e->accepted > 0 && e->last_update == t) run.nees.add(e->center - centre, e->covariance.topLeftCorner<3, 3>());
    }
    run.pixel_std = gp.pixelStd();
  }
  return run;
}

GatePerceptionParams configured() {
  return GatePerceptionParams::fromYaml(YamlFile::load(kDir + "perception.yaml"));
}

}  // namespace

TEST(GateConsistency, NoiseFreePixelsGiveConsistentTinySigmas) {
  const Approaches r = approaches(configured(), 0.0);
  ASSERT_GT(r.nees.samples, 1000);
  std::printf("NEES/dof %.3f over %ld views (%.1f %% above, %.1f %% below), pixel std %.3g px\n", r.nees.perDof(), r.nees.samples, 100 * r.nees.fractionAbove(), 100 * r.nees.fractionBelow(), r.pixel_std);
  EXPECT_GT(r.nees.perDof(), 0.5);
  EXPECT_LT(r.nees.perDof(), 2.0);
  EXPECT_LT(r.pixel_std, 1e-4);  // float32 rounding, not the prior's 1.5 px
}

TEST(GateConsistency, NoisyPixelsGiveConsistentSigmas) {
  const Approaches r = approaches(configured(), 1.5);
  ASSERT_GT(r.nees.samples, 1000);
  std::printf("NEES/dof %.3f over %ld views (%.1f %% above, %.1f %% below), pixel std %.3g px\n", r.nees.perDof(), r.nees.samples, 100 * r.nees.fractionAbove(), 100 * r.nees.fractionBelow(), r.pixel_std);
  EXPECT_GT(r.nees.perDof(), 0.5);
  EXPECT_LT(r.nees.perDof(), 2.0);
  EXPECT_NEAR(r.pixel_std, 1.5, 0.3);
}

// The check can fail: a filter whose pixel noise is fixed at half (twice) the truth is 2x over- (under-) confident.
TEST(GateConsistency, AFilterTwiceTooSureOrTooUnsureFails) {
  GatePerceptionParams p = configured();
  p.pixel_noise_fixed = true;
  p.pixel_std = 0.75;
  EXPECT_GT(approaches(p, 1.5).nees.perDof(), 2.0);
  p.pixel_std = 3.0;
  EXPECT_LT(approaches(p, 1.5).nees.perDof(), 0.5);
}
TEST(GateConsistency, DISABLED_Sweep) {
  for (double s : {1e-5, 1e-4, 1e-3, 1e-2, 0.1}) {
    const Approaches r = approaches(configured(), s);
    std::printf("noise %.0e: NEES/dof %.3f over %ld views (%.1f %% above, %.1f %% below), pixel std %.3g px\n", s, r.nees.perDof(), r.nees.samples, 100 * r.nees.fractionAbove(), 100 * r.nees.fractionBelow(), r.pixel_std);
  }
}
