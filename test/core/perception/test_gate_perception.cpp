// Gate perception: PnP accuracy on synthetic views, trust ball, moving average, outliers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "common/types.h"
#include "perception/gate_perception.h"

using namespace dr;

namespace {

const std::string kDir = std::string(DR_SOURCE_DIR) + "/config/";

CameraIntrinsics camera() {
  return CameraIntrinsics::fromYaml(YamlFile::load(kDir + "vehicle/flightgoggles.yaml").child("camera"));
}
// The thesis's filter (moving average) unless a test asks for the Kalman filter.
GatePerceptionParams params(GatePerceptionParams::Filter f = GatePerceptionParams::Filter::MovingAverage) {
  GatePerceptionParams p = GatePerceptionParams::fromYaml(YamlFile::load(kDir + "perception.yaml"));
  p.filter = f;
  return p;
}
std::map<std::string, GateCorners> nominal() {
  return loadNominalGates(YamlFile::load(alphapilotFile("nominal_gate_locations.yaml")));
}
const std::vector<std::string> kRace = {"Gate10", "Gate21", "Gate2",  "Gate13", "Gate9", "Gate14",
                                        "Gate1",  "Gate22", "Gate15", "Gate23", "Gate6"};

Eigen::Vector3d centerOf(const GateCorners& c) { return (c[0] + c[1] + c[2] + c[3]) / 4.0; }

// Perturbation as the challenge draws it: yaw about the centre, then a shift.
GateCorners moved(const GateCorners& c, const Eigen::Vector3d& d, double yaw) {
  const Eigen::Vector3d m = centerOf(c);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  GateCorners out;
  for (int k = 0; k < 4; ++k) out[k] = R * (c[k] - m) + m + d;
  return out;
}

// Vehicle pose `distance` in front of the gate, facing it (body x along the gate normal).
struct Pose {
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
};
Pose facing(const GateCorners& c, double distance, double lateral = 0.0) {
  // Width direction: the horizontal pair of corners farthest apart.
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      Eigen::Vector3d d = c[j] - c[i];
      d.z() = 0;
      if (d.norm() > w.norm()) w = d;
    }
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ().cross(w).normalized();
  const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(n);
  Pose pose;
  pose.p = centerOf(c) - distance * n + lateral * side;
  pose.q = Eigen::Quaterniond(Eigen::AngleAxisd(std::atan2(n.y(), n.x()), Eigen::Vector3d::UnitZ()));
  return pose;
}

Eigen::Isometry3d worldCamera(const Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = pose.q.toRotationMatrix();
  T.translation() = pose.p;
  return T * defaultBodyToCamera();
}

}  // namespace

TEST(Camera, BodyToCameraAxes) {
  const Eigen::Matrix3d R = defaultBodyToCamera().linear();
  EXPECT_TRUE((R * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));   // optical z = forward
  EXPECT_TRUE((R * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));  // x = right
  EXPECT_TRUE((R * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));  // y = down
}

TEST(Config, BadValuesNameTheKey) {
  const std::string good = YAML::Dump(YAML::LoadFile(kDir + "perception.yaml"));
  std::string bad = good;
  bad.replace(bad.find("moving_average_alpha: 0.9"), 25, "moving_average_alpha: 1.5");
  try {
    GatePerceptionParams::fromYaml(YamlFile::fromString(bad, "perception.yaml"));
    FAIL() << "alpha 1.5 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("moving_average_alpha"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1.5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(GatePerceptionParams::fromYaml(YamlFile::fromString("gate_perception: {}", "p.yaml")),
               ConfigError);
  // The reprojection filter's keys: a NaN, an out-of-range count and an unknown filter name the key and value.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"pixel_std: 1.5", "pixel_std: .nan"}, {"min_markers: 2", "min_markers: 0"}, {"filter: reprojection", "filter: pnp"},
      {"pose_error_frames: 15", "pose_error_frames: 0.5"}, {"pose_error_frames: 15", "pose_error_frames: .nan"}};
  for (const auto& [from, to] : cases) {
    std::string b = good;
    ASSERT_NE(b.find(from), std::string::npos) << from;
    b.replace(b.find(from), from.size(), to);
    try {
      GatePerceptionParams::fromYaml(YamlFile::fromString(b, "perception.yaml"));
      FAIL() << to << " accepted";
    } catch (const ConfigError& e) {
      const std::string key = to.substr(0, to.find(':'));
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

TEST(Construction, UnknownRaceGateThrows) {
  EXPECT_THROW(GatePerception(params(), camera(), defaultBodyToCamera(), nominal(), {"Gate99"}),
               std::invalid_argument);
}

// PnP on every race gate, perturbed as in test vector 0, from 4 to 30 m, noise-free:
// the centre within 1 cm + 0.1 % of the distance, the yaw within 0.2 deg.
TEST(PnP, SyntheticGatePoseRecovered) {
  const auto nom = nominal();
  GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
  for (const std::string& name : kRace) {
    const GateCorners truth = moved(nom.at(name), {0.8, -0.6, 0.0}, 3.0 * M_PI / 180);
    for (double d : {4.0, 10.0, 30.0}) {
      const Pose pose = facing(truth, d, 0.5);
      const auto T_wc = worldCamera(pose);
      const auto markers = projectMarkers(camera(), T_wc, name, truth);
      ASSERT_EQ(markers.size(), 4u) << name << " at " << d << " m";
      GateMeasurement z;
      std::string why;
      ASSERT_TRUE(gp.measure(name, markers, T_wc, &z, &why)) << name << ": " << why;
      EXPECT_LT((z.center - centerOf(truth)).norm(), 0.01 + 1e-3 * d) << name << " at " << d;
      EXPECT_NEAR(z.yaw, 3.0 * M_PI / 180, 0.2 * M_PI / 180) << name << " at " << d;
      EXPECT_LT(z.reprojection_error, 1e-3);
      EXPECT_NEAR(z.distance, (T_wc.translation() - centerOf(truth)).norm(), 1e-2);
    }
  }
}

// Marker order in the message does not matter (Gate10 lists its corners non-cyclically).
TEST(PnP, MarkerOrderDoesNotMatter) {
  const auto nom = nominal();
  GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
  const Pose pose = facing(nom.at("Gate10"), 8.0);
  auto markers = projectMarkers(camera(), worldCamera(pose), "Gate10", nom.at("Gate10"));
  GateMeasurement a, b;
  std::string why;
  ASSERT_TRUE(gp.measure("Gate10", markers, worldCamera(pose), &a, &why)) << why;
  std::reverse(markers.begin(), markers.end());
  std::swap(markers[0], markers[2]);
  ASSERT_TRUE(gp.measure("Gate10", markers, worldCamera(pose), &b));
  EXPECT_LT((a.center - b.center).norm(), 1e-6);
  EXPECT_LT((a.center - centerOf(nom.at("Gate10"))).norm(), 0.01);
}

TEST(PnP, ThreeMarkersUseThePriorOrSkip) {
  const auto nom = nominal();
  const GateCorners truth = moved(nom.at("Gate13"), {0.5, 0.3, 0.0}, 2.0 * M_PI / 180);
  const Pose pose = facing(truth, 6.0);
  auto markers = projectMarkers(camera(), worldCamera(pose), "Gate13", truth);
  markers.erase(markers.begin() + 1);
  GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
  GateMeasurement z;
  std::string why;
  ASSERT_TRUE(gp.measure("Gate13", markers, worldCamera(pose), &z, &why)) << why;
  EXPECT_EQ(z.markers, 3);
  EXPECT_LT((z.center - centerOf(truth)).norm(), 0.02);

  auto p = params();
  p.use_three_markers = false;
  GatePerception skip(p, camera(), defaultBodyToCamera(), nom, kRace);
  EXPECT_FALSE(skip.measure("Gate13", markers, worldCamera(pose), &z, &why));
  skip.update(1.0, markers, pose.p, pose.q);
  EXPECT_EQ(skip.stats().skipped_gates, 1u);
  EXPECT_EQ(skip.estimate("Gate13")->accepted + skip.estimate("Gate13")->rejected, 0u);
}

// Pixels that only fit the gate turned by 180 deg (the front view's pixels given with the
// vehicle on the far side, facing back): IPPE puts the gate where it is but turned around (the
// orientation check rejects that) and no pose near the prior fits them. The real view from the far side is accepted.
TEST(PnP, ViewInconsistentWithThePriorOrientationRejected) {
  const auto nom = nominal();
  const GateCorners& g = nom.at("Gate2");
  const Pose front = facing(g, 8.0);
  const auto markers = projectMarkers(camera(), worldCamera(front), "Gate2", g);
  ASSERT_EQ(markers.size(), 4u);
  Pose back = front;
  back.q = front.q * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
  back.p = centerOf(g) + (centerOf(g) - front.p);
  GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
  GateMeasurement z;
  std::string why;
  EXPECT_FALSE(gp.measure("Gate2", markers, worldCamera(back), &z, &why));
  EXPECT_FALSE(why.empty());
  const auto real = projectMarkers(camera(), worldCamera(back), "Gate2", g);
  ASSERT_EQ(real.size(), 4u);
  ASSERT_TRUE(gp.measure("Gate2", real, worldCamera(back), &z, &why)) << why;
  EXPECT_LT((z.center - centerOf(g)).norm(), 0.01);
}

TEST(Filter, TrustBallRejects6mAccepts1m) {
  const auto nom = nominal();
  const Eigen::Vector3d c0 = centerOf(nom.at("Gate13"));
  for (double offset : {6.0, 1.0}) {
    GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
    const GateCorners truth = moved(nom.at("Gate13"), {offset, 0.0, 0.0}, 0.0);
    const Pose pose = facing(truth, 12.0);
    gp.update(2.0, projectMarkers(camera(), worldCamera(pose), "Gate13", truth), pose.p, pose.q);
    const auto* e = gp.estimate("Gate13");
    if (offset > 5.0) {
      EXPECT_EQ(e->rejected, 1u);
      EXPECT_EQ(e->accepted, 0u);
      EXPECT_LT((e->center - c0).norm(), 1e-12);
      EXPECT_EQ(e->last_update, 0.0);
    } else {
      EXPECT_EQ(e->accepted, 1u);
      EXPECT_NEAR(e->center.x() - c0.x(), 0.1 * offset, 1e-3);  // (1 - alpha) of the way
      EXPECT_EQ(e->last_update, 2.0);
    }
  }
}

// After n accepted measurements the error is alpha^n of the initial one.
TEST(Filter, MovingAverageConvergesAtAlpha) {
  const auto nom = nominal();
  GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
  const double yaw = 4.0 * M_PI / 180;
  const GateCorners truth = moved(nom.at("Gate21"), {1.5, -1.0, 0.0}, yaw);
  const Eigen::Vector3d e0 = centerOf(truth) - centerOf(nom.at("Gate21"));
  for (int n = 1; n <= 30; ++n) {
    const Pose pose = facing(truth, 15.0 - 0.3 * n);
    gp.update(n * 0.1, projectMarkers(camera(), worldCamera(pose), "Gate21", truth), pose.p, pose.q);
    const auto* e = gp.estimate("Gate21");
    const double expected = std::pow(0.9, n);
    EXPECT_NEAR((centerOf(truth) - e->center).norm() / e0.norm(), expected, 5e-3) << n;
    EXPECT_NEAR((yaw - e->yaw) / yaw, expected, 0.03) << n;
  }
  // Corners: nominal shape moved by the estimate, close to the truth after 30 updates.
  const auto* e = gp.estimate("Gate21");
  for (int k = 0; k < 4; ++k) EXPECT_LT((e->corners[k] - truth[k]).norm(), 0.1);
}

TEST(Filter, KalmanTrustsNearMeasurementsMoreThanFarOnes) {
  // The same 1 m offset measured from 5 m and from 25 m: the near view moves the estimate almost all the
  // way (prior 1.5 m, sigma(5 m) = 0.045 m), the far one much less (sigma(25 m) = 0.645 m); repeated far
  // views converge too.
  const auto nom = nominal();
  const Eigen::Vector3d c0 = centerOf(nom.at("Gate13"));
  const GateCorners truth = moved(nom.at("Gate13"), {1.0, 0.0, 0.0}, 0.0);
  auto params_k = params(GatePerceptionParams::Filter::Kalman);
  ASSERT_GT(params_k.sigma_per_m2, 0.0);
  double moved_by[2];
  int i = 0;
  for (double d : {5.0, 25.0}) {
    GatePerception gp(params_k, camera(), defaultBodyToCamera(), nom, kRace);
    const Pose pose = facing(truth, d);
    gp.update(1.0, projectMarkers(camera(), worldCamera(pose), "Gate13", truth), pose.p, pose.q);
    moved_by[i++] = gp.estimate("Gate13")->center.x() - c0.x();
    for (int k = 0; k < 50; ++k)
      gp.update(1.0 + k, projectMarkers(camera(), worldCamera(pose), "Gate13", truth), pose.p, pose.q);
    EXPECT_NEAR(gp.estimate("Gate13")->center.x() - c0.x(), 1.0, 0.05) << "from " << d << " m";
  }
  EXPECT_GT(moved_by[0], 0.99);
  EXPECT_LT(moved_by[1], 0.9);
  EXPECT_GT(moved_by[1], 0.5);
}

TEST(Filter, MislabelledMarkerDoesNotMoveTheWrongGate) {
  const auto nom = nominal();
  GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
  // Gate15 and Gate13... choose two gates in one view: Gate13 seen head-on; one of its markers
  // relabelled as a marker of Gate10 (whose own 4 markers are visible in a second frame).
  const GateCorners g13 = nom.at("Gate13");
  const Pose pose = facing(g13, 8.0);
  auto markers = projectMarkers(camera(), worldCamera(pose), "Gate13", g13);
  ASSERT_EQ(markers.size(), 4u);
  markers[2].gate = "Gate10";  // now Gate10 has a single (wrong) marker, Gate13 three
  gp.update(1.0, markers, pose.p, pose.q);
  EXPECT_EQ(gp.estimate("Gate10")->accepted + gp.estimate("Gate10")->rejected, 0u);
  EXPECT_LT((gp.estimate("Gate10")->center - centerOf(nom.at("Gate10"))).norm(), 1e-12);
  EXPECT_EQ(gp.estimate("Gate13")->accepted, 1u);  // 3 markers + prior

  // A wrong marker among 4 of a gate: Gate13's id 3 replaced by a pixel from elsewhere.
  auto four = projectMarkers(camera(), worldCamera(pose), "Gate13", g13);
  four[2].px += Eigen::Vector2d(60.0, -45.0);
  const Eigen::Vector3d before = gp.estimate("Gate13")->center;
  gp.update(2.0, four, pose.p, pose.q);
  EXPECT_EQ(gp.estimate("Gate13")->rejected, 1u);
  EXPECT_LT((gp.estimate("Gate13")->center - before).norm(), 1e-12);

  // Two markers claiming the same corner: neither is trusted.
  auto dup = projectMarkers(camera(), worldCamera(pose), "Gate13", g13);
  dup.push_back(dup[0]);
  dup.back().px += Eigen::Vector2d(5, 5);
  const uint64_t malformed = gp.stats().malformed_markers;
  gp.update(3.0, dup, pose.p, pose.q);
  EXPECT_EQ(gp.stats().malformed_markers, malformed + 2);
}

TEST(Filter, GatesNotOnTheCourseIgnored) {
  const auto nom = nominal();
  GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
  const Pose pose = facing(nom.at("Gate3"), 8.0);  // Gate3 stands in the hall, not raced
  auto markers = projectMarkers(camera(), worldCamera(pose), "Gate3", nom.at("Gate3"));
  ASSERT_EQ(markers.size(), 4u);
  markers.push_back({"NotAGate", 1, {500, 400}});
  markers.push_back({"Gate2", 7, {500, 400}});  // id out of range
  gp.update(1.0, markers, pose.p, pose.q);
  EXPECT_EQ(gp.estimate("Gate3"), nullptr);
  EXPECT_EQ(gp.stats().ignored_markers, 5u);
  EXPECT_EQ(gp.stats().malformed_markers, 1u);
  for (const auto& e : gp.estimates()) EXPECT_EQ(e.accepted + e.rejected, 0u) << e.name;
  ASSERT_EQ(gp.estimates().size(), kRace.size());
  for (size_t i = 0; i < kRace.size(); ++i) EXPECT_EQ(gp.estimates()[i].name, kRace[i]);
}

// 1 px Gaussian pixel noise at 10 m: the filtered centre ends within 5 cm.
TEST(Filter, NoisyPixelsAverageOut) {
  const auto nom = nominal();
  GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
  const GateCorners truth = moved(nom.at("Gate2"), {0.0, 0.7, 0.0}, -3.0 * M_PI / 180);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int n = 0; n < 100; ++n) {
    const Pose pose = facing(truth, 10.0, 0.02 * (n % 10));
    auto markers = projectMarkers(camera(), worldCamera(pose), "Gate2", truth);
    for (auto& m : markers) m.px += Eigen::Vector2d(noise(rng), noise(rng));
    gp.update(n, markers, pose.p, pose.q);
  }
  EXPECT_GT(gp.estimate("Gate2")->accepted, 95u);
  EXPECT_LT((gp.estimate("Gate2")->center - centerOf(truth)).norm(), 0.05);
}

// ---- filter reprojection (the default): a per-gate EKF on the markers' pixels ----

// Views from 30 m with 1 px noise: the pixels fix the gate across the line of sight far better than along it,
// and the filter's covariance says so; the error stays inside its 3 sigma on every axis.
TEST(Reprojection, FarViewsFixTheGateAcrossTheLineOfSight) {
  const auto nom = nominal();
  GatePerception gp(params(GatePerceptionParams::Filter::Reprojection), camera(), defaultBodyToCamera(), nom, kRace);
  const GateCorners truth = moved(nom.at("Gate2"), {0.8, -0.6, 0.3}, 2.0 * M_PI / 180);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Pose pose = facing(truth, 30.0);
  for (int n = 0; n < 30; ++n) {
    auto markers = projectMarkers(camera(), worldCamera(pose), "Gate2", truth);
    ASSERT_EQ(markers.size(), 4u);
    for (auto& m : markers) m.px += Eigen::Vector2d(noise(rng), noise(rng));
    gp.update(n / 60.0, markers, pose.p, pose.q);
  }
  const auto* e = gp.estimate("Gate2");
  EXPECT_GE(e->accepted, 27u);  // the first views may be refused while the pixel noise rests on one or two views
  const Eigen::Vector3d los = (centerOf(truth) - pose.p).normalized();
  const Eigen::Matrix3d P = e->covariance.topLeftCorner<3, 3>();
  const double along = std::sqrt(los.dot(P * los));
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ(), side = los.cross(up).normalized();
  const double across = std::sqrt(std::max(side.dot(P * side), up.dot(P * up)));
  EXPECT_GT(along, 4.0 * across) << "along " << along << " across " << across;
  const Eigen::Vector3d err = e->center - centerOf(truth);
  EXPECT_LT(std::abs(err.dot(side)), 0.05);
  EXPECT_LT(std::abs(err.dot(up)), 0.05);
  for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(err[a]), 3.0 * std::sqrt(P(a, a))) << "axis " << a;
  EXPECT_NEAR(gp.uncertainty(*e), std::sqrt(P.eigenvalues().real().maxCoeff()), 1e-9);
}

// The pose perception sees from is the estimator's, off by its covariance (a pitched, banked drone's: attitude
// error mostly in yaw about the body axis, correlated with the lateral position). Given that covariance, the
// filter's gate covariance is consistent (mean NEES of the centre near its 3 dof); with pixel_std alone it
// is overconfident. Anisotropic and correlated, so a Jacobian in the wrong frame or sign shows.
TEST(Reprojection, PoseCovarianceKeepsTheGateCovarianceConsistent) {
  const auto nom = nominal();
  GatePerceptionParams prm = params(GatePerceptionParams::Filter::Reprojection);
  prm.pixel_std = 0.3;
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Zero();  // [p world, theta body]
  const double deg = M_PI / 180.0;
  S.diagonal() << 0.02 * 0.02, 0.05 * 0.05, 0.02 * 0.02, std::pow(0.1 * deg, 2), std::pow(0.15 * deg, 2),
      std::pow(0.5 * deg, 2);
  S(1, 5) = S(5, 1) = 0.6 * 0.05 * 0.5 * deg;
  const Eigen::Matrix<double, 6, 6> L = S.llt().matrixL();
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  // frames: the filter's pose_error_frames; alike: one pose error for all views of a trial (an EKF's slow drift).
  auto meanNees = [&](bool with_covariance, double frames, bool alike, uint64_t* accepted) -> double {
    double sum = 0.0;
    const int trials = 60, views = 15;
    *accepted = 0;
    prm.pose_error_frames = frames;
    for (int trial = 0; trial < trials; ++trial) {
      GatePerception gp(prm, camera(), defaultBodyToCamera(), nom, kRace);
      const GateCorners truth = moved(nom.at("Gate2"), {0.5 * n01(rng), 0.5 * n01(rng), 0.2 * n01(rng)}, 0.02 * n01(rng));
      Eigen::Matrix<double, 6, 1> d;  // the estimator's error
      for (int v = 0; v < views; ++v) {
        Pose pose = facing(truth, 12.0 + v, 0.3 * (v % 3));
        pose.q = pose.q * Eigen::Quaterniond(Eigen::AngleAxisd(20.0 * deg, Eigen::Vector3d::UnitY())) *
                 Eigen::Quaterniond(Eigen::AngleAxisd(60.0 * deg, Eigen::Vector3d::UnitX()));  // pitched, banked
        auto markers = projectMarkers(camera(), worldCamera(pose), "Gate2", truth);
        EXPECT_EQ(markers.size(), 4u);
        for (auto& m : markers) m.px += prm.pixel_std * Eigen::Vector2d(n01(rng), n01(rng));
        if (v == 0 || !alike) {
          Eigen::Matrix<double, 6, 1> z;
          for (int i = 0; i < 6; ++i) z[i] = n01(rng);
          d = L * z;
        }
        const Eigen::Vector3d p = pose.p + d.head<3>();
        const Eigen::Quaterniond q = pose.q * Eigen::Quaterniond(Eigen::AngleAxisd(d.tail<3>().norm(),
                                                                                     d.tail<3>().normalized()));
        gp.update(v / 60.0, markers, p, q, with_covariance ? S : Eigen::Matrix<double, 6, 6>::Zero());
      }
      const auto* e = gp.estimate("Gate2");
      *accepted += e->accepted;
      const Eigen::Vector3d err = e->center - centerOf(truth);
      sum += err.dot(e->covariance.topLeftCorner<3, 3>().ldlt().solve(err));
    }
    return sum / trials;
  };
  uint64_t acc_with = 0, acc_without = 0, acc = 0;
  const double with = meanNees(true, 1.0, false, &acc_with), without = meanNees(false, 1.0, false, &acc_without);
  EXPECT_GT(with, 1.5);
  EXPECT_LT(with, 5.0);
  EXPECT_GE(acc_with, 60u * 15u * 95 / 100);  // and the views are used, not rejected
  EXPECT_GT(without, 4.0 * with) << "accepted without the covariance: " << acc_without;
  // One error for all 15 views: counted once per view (pose_error_frames 1) the views average it down and the
  // filter is overconfident; counted 15 times (the views it stays alike over) it is not.
  const double alike_1 = meanNees(true, 1.0, true, &acc), alike_15 = meanNees(true, 15.0, true, &acc);
  EXPECT_GT(alike_1, 8.0);
  EXPECT_LT(alike_15, 5.0);
  EXPECT_GT(alike_15, 0.5);
}

// A gate 5.7 m from its nominal place: beyond the 5 m trust ball of the PnP filters, which never accept it;
// the reprojection filter's chi2 test weighs the offset against its prior and finds the gate.
TEST(Reprojection, GateFarFromNominalIsFoundBeyondTheTrustBall) {
  const auto nom = nominal();
  const GateCorners truth = moved(nom.at("Gate13"), {4.0, -4.0, 0.0}, 3.0 * M_PI / 180);
  for (auto f : {GatePerceptionParams::Filter::Kalman, GatePerceptionParams::Filter::Reprojection}) {
    GatePerception gp(params(f), camera(), defaultBodyToCamera(), nom, kRace);
    for (int n = 0; n < 40; ++n) {
      const double d = 20.0 - 0.3 * n;
      const Pose pose = facing(truth, d, 0.3 * d);  // 17 deg off the gate's axis: the turn shows
      gp.update(n / 60.0, projectMarkers(camera(), worldCamera(pose), "Gate13", truth), pose.p, pose.q);
    }
    const double err = (gp.estimate("Gate13")->center - centerOf(truth)).norm();
    if (f == GatePerceptionParams::Filter::Kalman) {
      EXPECT_EQ(gp.estimate("Gate13")->accepted, 0u);
      EXPECT_GT(err, 5.0);
    } else {
      EXPECT_GE(gp.estimate("Gate13")->accepted, 39u);
      EXPECT_LT(err, 0.03);
      EXPECT_NEAR(gp.estimate("Gate13")->yaw, 3.0 * M_PI / 180, 1.0 * M_PI / 180);
    }
  }
}

// Near a gate the camera sees only part of it: two markers still correct the estimate (PnP needs three).
TEST(Reprojection, TwoMarkersStillCorrectTheGate) {
  const auto nom = nominal();
  const GateCorners truth = moved(nom.at("Gate10"), {0.0, 0.4, -0.3}, 0.0);
  GatePerception gp(params(GatePerceptionParams::Filter::Reprojection), camera(), defaultBodyToCamera(), nom, kRace);
  GatePerception pnp(params(GatePerceptionParams::Filter::Kalman), camera(), defaultBodyToCamera(), nom, kRace);
  for (int n = 0; n < 20; ++n) {
    const Pose pose = facing(truth, 6.0 - 0.1 * n);
    auto markers = projectMarkers(camera(), worldCamera(pose), "Gate10", truth);
    ASSERT_EQ(markers.size(), 4u);
    markers.resize(2);  // corners 1 and 2 only
    gp.update(n / 60.0, markers, pose.p, pose.q);
    pnp.update(n / 60.0, markers, pose.p, pose.q);
  }
  EXPECT_EQ(pnp.estimate("Gate10")->accepted, 0u);
  EXPECT_EQ(gp.estimate("Gate10")->accepted, 20u);
  EXPECT_LT((gp.estimate("Gate10")->center - centerOf(truth)).norm(), 0.1);
  EXPECT_GT((pnp.estimate("Gate10")->center - centerOf(truth)).norm(), 0.49);
}

// A marker 60 px off among four is left out (leave-one-out); a lone mislabelled marker is skipped.
TEST(Reprojection, WrongMarkerIsLeftOut) {
  const auto nom = nominal();
  GatePerception gp(params(GatePerceptionParams::Filter::Reprojection), camera(), defaultBodyToCamera(), nom, kRace);
  const GateCorners g13 = nom.at("Gate13");
  const Pose pose = facing(g13, 8.0);
  for (int n = 0; n < 10; ++n) gp.update(n, projectMarkers(camera(), worldCamera(pose), "Gate13", g13), pose.p, pose.q);
  const Eigen::Vector3d before = gp.estimate("Gate13")->center;
  auto four = projectMarkers(camera(), worldCamera(pose), "Gate13", g13);
  four[2].px += Eigen::Vector2d(60.0, -45.0);
  four.push_back({"Gate10", 1, four[0].px});  // Gate10: one marker, mislabelled
  gp.update(10, four, pose.p, pose.q);
  EXPECT_EQ(gp.estimate("Gate13")->accepted, 11u);  // with the three good markers
  EXPECT_LT((gp.estimate("Gate13")->center - before).norm(), 1e-3);
  EXPECT_EQ(gp.estimate("Gate10")->accepted + gp.estimate("Gate10")->rejected, 0u);
  EXPECT_EQ(gp.stats().skipped_gates, 1u);
}

// An estimate that is sure and wrong (here: a gate that moved after it converged) is rejected by every view;
// after reset_after_rejections views in a row it gets its prior covariance back and follows the views.
TEST(Reprojection, SureAndWrongResetsToThePrior) {
  const auto nom = nominal();
  auto p = params(GatePerceptionParams::Filter::Reprojection);
  GatePerception gp(p, camera(), defaultBodyToCamera(), nom, kRace);
  const GateCorners a = nom.at("Gate9"), b = moved(a, {0.0, 0.0, 1.0}, 0.0);
  for (int n = 0; n < 30; ++n) {
    const Pose pose = facing(a, 10.0);
    gp.update(n, projectMarkers(camera(), worldCamera(pose), "Gate9", a), pose.p, pose.q);
  }
  EXPECT_LT(gp.uncertainty(*gp.estimate("Gate9")), 0.1);  // sure: the 1 m move below is > 10 sigma
  const Pose pose = facing(b, 10.0);
  for (int n = 0; n < p.reset_after_rejections; ++n)
    gp.update(30 + n, projectMarkers(camera(), worldCamera(pose), "Gate9", b), pose.p, pose.q);
  EXPECT_EQ(gp.estimate("Gate9")->rejected, static_cast<uint32_t>(p.reset_after_rejections));
  EXPECT_EQ(gp.stats().covariance_resets, 1u);
  EXPECT_NEAR(gp.uncertainty(*gp.estimate("Gate9")), p.initial_std, 1e-9);
  for (int n = 0; n < 10; ++n)
    gp.update(50 + n, projectMarkers(camera(), worldCamera(pose), "Gate9", b), pose.p, pose.q);
  EXPECT_LT((gp.estimate("Gate9")->center - centerOf(b)).norm(), 0.01);
}

// ---- figures for the notes (run: test_perception --gtest_also_run_disabled_tests
//      --gtest_filter='*Figures*') ----

namespace {
std::map<std::string, GateCorners> trueGates(const std::string& file) {
  const YAML::Node n = YAML::LoadFile(file);
  std::map<std::string, GateCorners> out;
  for (const auto& kv : n) {
    GateCorners c;
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 3; ++i) c[k][i] = kv.second["location"][k][i].as<double>();
    out[kv.first.as<std::string>()] = c;
  }
  return out;
}
}  // namespace

TEST(DISABLED_Figures, ErrorVsDistance) {
  const auto nom = nominal();
  const auto truth = trueGates(alphapilotFile("testvectors/gate_locations_0.yaml"));
  std::mt19937 rng(11);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u(-1, 1);
  std::printf("single-frame PnP (no filter), race gates of test vector 0, 200 views per row,\n"
              "view from up to 25 deg off the gate axis; centre error and |yaw error|\n");
  std::printf("%8s %6s %10s %12s %12s %12s %10s\n", "dist m", "px", "accepted", "rms err m", "p95 err m",
              "rms yaw deg", "rms px");
  for (double noise : {0.0, 1.0}) {
    for (double d : {3.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0}) {
      std::vector<double> errs;
      double sq_yaw = 0, sq_px = 0;
      int tried = 0;
      for (int trial = 0; trial < 200; ++trial) {
        const std::string& name = kRace[trial % kRace.size()];
        GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
        const GateCorners& g = truth.at(name);
        const Pose pose = facing(g, d, d * std::tan(25.0 * M_PI / 180) * u(rng));
        auto markers = projectMarkers(camera(), worldCamera(pose), name, g);
        if (markers.size() < 4) continue;
        ++tried;
        for (auto& m : markers) m.px += noise * Eigen::Vector2d(n01(rng), n01(rng));
        GateMeasurement z;
        if (!gp.measure(name, markers, worldCamera(pose), &z)) continue;
        errs.push_back((z.center - centerOf(g)).norm());
        const auto& gn = nom.at(name);
        const Eigen::Vector3d wn = gn[1] - gn[0], wt = g[1] - g[0];
        const double true_yaw = wrapAngle(std::atan2(wt.y(), wt.x()) - std::atan2(wn.y(), wn.x()));
        sq_yaw += std::pow(wrapAngle(z.yaw - true_yaw) * 180 / M_PI, 2);
        sq_px += z.reprojection_error * z.reprojection_error;
      }
      std::sort(errs.begin(), errs.end());
      double sq = 0;
      for (double e : errs) sq += e * e;
      const size_t n = errs.size();
      std::printf("%8.0f %6.1f %6zu/%-3d %12.4f %12.4f %12.3f %10.3f\n", d, noise, n, tried,
                  n ? std::sqrt(sq / n) : NAN, n ? errs[std::min(n - 1, n * 95 / 100)] : NAN,
                  n ? std::sqrt(sq_yaw / n) : NAN, n ? std::sqrt(sq_px / n) : NAN);
    }
  }
}

// 10 % of the markers corrupted: half carry another visible gate's ID (moved into that gate's
// set), half are offset by 20..200 px. Three race gates per frame, 6..25 m, 1 px noise.
TEST(DISABLED_Figures, OutlierRejection) {
  const auto nom = nominal();
  const auto truth = trueGates(alphapilotFile("testvectors/gate_locations_0.yaml"));
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u(0, 1);
  for (double corrupt : {0.0, 0.1}) {
    GatePerception gp(params(), camera(), defaultBodyToCamera(), nom, kRace);
    int contaminated = 0, cont_rejected = 0, cont_accepted_bad = 0, cont_accepted_ok = 0;
    int clean = 0, clean_rejected = 0, markers_total = 0, markers_bad = 0;
    double worst_accepted = 0;
    for (int frame = 0; frame < 3000; ++frame) {
      std::array<std::string, 3> names;
      std::array<Pose, 3> poses;
      std::array<std::vector<MarkerPixel>, 3> sets;
      std::array<bool, 3> dirty{false, false, false};
      for (int j = 0; j < 3; ++j) {
        names[j] = kRace[(frame + 4 * j) % kRace.size()];
        poses[j] = facing(truth.at(names[j]), 6 + 19 * u(rng), 4 * (u(rng) - 0.5));
        sets[j] = projectMarkers(camera(), worldCamera(poses[j]), names[j], truth.at(names[j]));
        for (auto& m : sets[j]) m.px += Eigen::Vector2d(n01(rng), n01(rng));
      }
      std::array<std::vector<MarkerPixel>, 3> out;
      for (int j = 0; j < 3; ++j)
        for (auto m : sets[j]) {
          ++markers_total;
          if (u(rng) >= corrupt) {
            out[j].push_back(m);
            continue;
          }
          ++markers_bad;
          if (u(rng) < 0.5) {  // wrong gate ID
            const int other = (j + 1 + static_cast<int>(2 * u(rng))) % 3;
            m.gate = names[other];
            out[other].push_back(m);
            dirty[other] = true;
          } else {  // large offset
            const double a = 2 * M_PI * u(rng), r = 20 + 180 * u(rng);
            m.px += r * Eigen::Vector2d(std::cos(a), std::sin(a));
            out[j].push_back(m);
            dirty[j] = true;
          }
        }
      for (int j = 0; j < 3; ++j) {
        const auto* e = gp.estimate(names[j]);
        const uint32_t acc = e->accepted;
        gp.update(frame * 0.0167, out[j], poses[j].p, poses[j].q);
        const bool accepted = e->accepted > acc;
        GateMeasurement z;
        if (dirty[j]) {
          ++contaminated;
          if (!accepted) {
            ++cont_rejected;
          } else {
            // Accepted: judge the single-frame measurement against the truth.
            const double err = gp.measure(names[j], out[j], worldCamera(poses[j]), &z)
                                   ? (z.center - centerOf(truth.at(names[j]))).norm()
                                   : 0.0;
            worst_accepted = std::max(worst_accepted, err);
            if (err > 0.3) ++cont_accepted_bad; else ++cont_accepted_ok;
          }
        } else {
          ++clean;
          if (!accepted) ++clean_rejected;
        }
      }
    }
    double final_err = 0;
    for (const auto& e : gp.estimates()) final_err += (e.center - centerOf(truth.at(e.name))).norm() / kRace.size();
    std::printf("corruption %.0f %%: markers corrupted %d / %d; gate measurements with a bad marker %d: "
                "rejected %d (%.1f %%), accepted but within 0.3 m %d (bad marker removed as a duplicate), "
                "accepted > 0.3 m off %d (worst %.2f m); clean measurements rejected %d / %d; "
                "mean final centre error %.3f m\n",
                100 * corrupt, markers_bad, markers_total, contaminated, cont_rejected,
                contaminated ? 100.0 * cont_rejected / contaminated : 0.0, cont_accepted_ok, cont_accepted_bad,
                worst_accepted, clean_rejected, clean, final_err);
  }
}

// ---- hardening: one bad value never breaks a gate estimate for good -------------------------------

TEST(PerceptionHardening, NonFiniteCameraOrPoseIsRefusedAndGoodFramesStillConverge) {
  const auto nom = nominal();
  GatePerception perc(params(GatePerceptionParams::Filter::Kalman), camera(), defaultBodyToCamera(), nom, kRace);
  const GateCorners truth = moved(nom.at("Gate10"), Eigen::Vector3d(0.5, -0.3, 0.0), 0.05);
  const Pose pose = facing(truth, 8.0);
  const auto markers = projectMarkers(camera(), worldCamera(pose), "Gate10", truth);
  ASSERT_EQ(markers.size(), 4u);

  Eigen::Isometry3d bad = defaultBodyToCamera();
  bad.linear()(0, 0) = NAN;
  EXPECT_FALSE(perc.setBodyToCamera(bad));  // a NaN from tf: refused, the old transform kept
  Eigen::Isometry3d scaled = defaultBodyToCamera();
  scaled.linear() *= 2.0;
  EXPECT_FALSE(perc.setBodyToCamera(scaled));  // not a rotation
  CameraIntrinsics cam = camera();
  cam.fx = NAN;
  EXPECT_FALSE(perc.setCamera(cam));

  perc.update(0.0, markers, pose.p, Eigen::Quaterniond(NAN, 0, 0, 0));  // NaN vehicle attitude
  perc.update(0.0, markers, Eigen::Vector3d(NAN, 0, 0), pose.q);        // NaN vehicle position
  EXPECT_EQ(perc.stats().rejected_frames, 2u);
  std::vector<MarkerPixel> nan_px = markers;
  nan_px[0].px.x() = NAN;
  perc.update(0.01, nan_px, pose.p, pose.q);  // one NaN pixel: that marker is dropped, not the gate's estimate
  EXPECT_TRUE(perc.estimate("Gate10")->center.allFinite());
  Eigen::Matrix<double, 6, 6> nan_cov = Eigen::Matrix<double, 6, 6>::Identity() * 1e-6;
  nan_cov(2, 4) = NAN;
  perc.update(0.015, markers, pose.p, pose.q, nan_cov);  // a NaN pose covariance: counted, pixel_std alone
  nan_cov(2, 4) = 0.0;
  nan_cov(3, 3) = -1e-6;
  perc.update(0.016, markers, pose.p, pose.q, nan_cov);  // a negative variance: the same
  EXPECT_EQ(perc.stats().bad_pose_covariances, 2u);
  for (int k = 0; k < 60; ++k) perc.update(0.02 + k / 60.0, markers, pose.p, pose.q);
  const auto* e = perc.estimate("Gate10");
  ASSERT_TRUE(e->center.allFinite());
  EXPECT_LT((e->center - centerOf(truth)).norm(), 0.05);
  EXPECT_GE(e->accepted, 60u);
}

TEST(PerceptionHardening, MeasureRefusesMarkerIdsOutsideOneToFour) {
  const auto nom = nominal();
  GatePerception perc(params(), camera(), defaultBodyToCamera(), nom, kRace);
  const Pose pose = facing(nom.at("Gate10"), 8.0);
  auto markers = projectMarkers(camera(), worldCamera(pose), "Gate10", nom.at("Gate10"));
  ASSERT_EQ(markers.size(), 4u);
  GateMeasurement z;
  std::string why;
  ASSERT_TRUE(perc.measure("Gate10", markers, worldCamera(pose), &z, &why)) << why;
  for (int id : {0, 7, -1, 1 << 30}) {
    auto bad = markers;
    bad[2].id = id;
    EXPECT_FALSE(perc.measure("Gate10", bad, worldCamera(pose), &z, &why)) << id;
    EXPECT_NE(why.find("not 1..4"), std::string::npos) << why;
    perc.update(0.0, bad, pose.p, pose.q);  // through update(): counted as malformed, no crash
  }
  Eigen::Isometry3d nan_cam = worldCamera(pose);
  nan_cam.translation().x() = NAN;
  EXPECT_FALSE(perc.measure("Gate10", markers, nan_cam, &z, &why));
  EXPECT_GE(perc.stats().malformed_markers, 4u);
}
