// IR camera: projection against cv::projectPoints, visibility rules, optional noise.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>
#include <set>

#include "sim/ir_camera.h"
#include "sim_test_util.h"

using namespace dr;
using namespace dr_test;

namespace {
CameraParams loadCamera() {
  return CameraParams::fromYaml(YamlFile::load(DR_SOURCE_DIR "/config/vehicle/flightgoggles.yaml"));
}

// cv::projectPoints of a world point seen from body pose (p, q).
Eigen::Vector2d cvProject(const CameraParams& cam, const Eigen::Vector3d& pw, const Eigen::Vector3d& p,
                          const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R_cw = (q * cam.q_body_camera).toRotationMatrix().transpose();
  const Eigen::Vector3d t_cw = -R_cw * p;
  cv::Mat R(3, 3, CV_64F), rvec, tvec = (cv::Mat_<double>(3, 1) << t_cw.x(), t_cw.y(), t_cw.z());
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R.at<double>(i, j) = R_cw(i, j);
  cv::Rodrigues(R, rvec);
  const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  std::vector<cv::Point3d> obj{cv::Point3d(pw.x(), pw.y(), pw.z())};
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, rvec, tvec, K, cv::Mat(), img);
  return Eigen::Vector2d(img[0].x, img[0].y);
}
}  // namespace

TEST(IRCamera, FlightGogglesMountAndIntrinsics) {
  const CameraParams cam = loadCamera();
  EXPECT_EQ(cam.width, 1024);
  EXPECT_EQ(cam.height, 768);
  EXPECT_NEAR(cam.fx, 548.41, 0.01);
  // Optical z (forward) = body x, optical x (right) = body -y, optical y (down) = body -z.
  EXPECT_TRUE((cam.q_body_camera * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE((cam.q_body_camera * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE((cam.q_body_camera * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  // 70 deg vertical field of view.
  EXPECT_NEAR(2 * std::atan(cam.height / 2.0 / cam.fy) * 180 / M_PI, 70.0, 0.01);
}

TEST(IRCamera, PixelsEqualProjectPointsOnTheRealCourse) {
  const CameraParams cam = loadCamera();
  Course c = nominalCourse();
  c.setTrueFromSeed(5);
  const GateFrames frames(c.trueGates(), GateFrameParams());
  IRCamera camera(cam, c.trueGates(), &frames, 1);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int reported = 0, hidden = 0;
  // From the start pose and from points in front of each race gate, looking at it.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Quaterniond>> poses{{c.initPosition(), c.initOrientation()}};
  for (const Gate& g : c.trueRaceGates())
    for (double side : {-1.0, 1.0}) {
      const Eigen::Vector3d p = g.center() + side * 6.0 * g.normal() + Eigen::Vector3d(u(rng), u(rng), 0.5 * u(rng));
      const double yaw = std::atan2(g.center().y() - p.y(), g.center().x() - p.x()) + 0.2 * u(rng);
      const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.2 * u(rng), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(0.2 * u(rng), Eigen::Vector3d::UnitX()));
      poses.push_back({p, q});
    }
  for (const auto& [p, q] : poses) {
    const std::vector<IRMarkerObs> obs = camera.observe(p, q);
    std::set<std::pair<std::string, int>> seen;
    for (const IRMarkerObs& m : obs) {
      seen.insert({m.gate, m.id});
      const Eigen::Vector3d pw = c.trueGate(m.gate).corners[m.id - 1];
      EXPECT_LT((m.px - cvProject(cam, pw, p, q)).norm(), 1e-6) << m.gate << " " << m.id;
      EXPECT_GE(m.px.x(), 0);
      EXPECT_LT(m.px.x(), cam.width);
      EXPECT_GE(m.px.y(), 0);
      EXPECT_LT(m.px.y(), cam.height);
      ++reported;
    }
    // Every marker not reported is behind the camera, outside the image, or occluded.
    for (const Gate& g : c.trueGates())
      for (int k = 0; k < 4; ++k) {
        if (seen.count({g.name, k + 1})) continue;
        Eigen::Vector2d px;
        const bool in_image = camera.project(g.corners[k], p, q, &px);
        EXPECT_TRUE(!in_image || frames.markerOccluded(p, g.corners[k], g.name)) << g.name << " " << k + 1;
        hidden += in_image;
      }
  }
  std::printf("[ camera ] %zu poses: %d markers reported, %d in the image but occluded\n", poses.size(), reported, hidden);
  EXPECT_GT(reported, 50);
  EXPECT_GT(hidden, 0);
}

TEST(IRCamera, HiddenBehindFrameBehindCameraOrOutsideImage) {
  const CameraParams cam = loadCamera();
  // GateA at x = 10 (2 x 2 m), GateB at x = 20 (4.4 x 4.4 m): from (0, 0, 3) GateB's corners
  // line up with GateA's bars (at x = 10 they are 1.1 m off the centre, inside the 0.2 m bars).
  Gate a, b, behind, side;
  a.name = "GateA";
  a.corners = {Eigen::Vector3d(10, -1, 2), Eigen::Vector3d(10, 1, 2), Eigen::Vector3d(10, 1, 4), Eigen::Vector3d(10, -1, 4)};
  b.name = "GateB";
  b.corners = {Eigen::Vector3d(20, -2.2, 0.8), Eigen::Vector3d(20, 2.2, 0.8), Eigen::Vector3d(20, 2.2, 5.2),
               Eigen::Vector3d(20, -2.2, 5.2)};
  behind.name = "GateC";
  behind.corners = {Eigen::Vector3d(-10, -1, 2), Eigen::Vector3d(-10, 1, 2), Eigen::Vector3d(-10, 1, 4),
                    Eigen::Vector3d(-10, -1, 4)};
  side.name = "GateD";  // 61 deg off the axis: outside the 86 deg wide horizontal field of view
  side.corners = {Eigen::Vector3d(5, 9, 2), Eigen::Vector3d(5, 11, 2), Eigen::Vector3d(5, 11, 4), Eigen::Vector3d(5, 9, 4)};
  const std::vector<Gate> gates{a, b, behind, side};
  const GateFrames frames(gates, GateFrameParams());
  const Eigen::Vector3d p(0, 0, 3);
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // facing +x
  IRCamera occluding(cam, gates, &frames, 1), clear(cam, gates, nullptr, 1);
  std::set<std::string> with, without;
  for (const auto& m : occluding.observe(p, q)) with.insert(m.gate + ":" + std::to_string(m.id));
  for (const auto& m : clear.observe(p, q)) without.insert(m.gate + ":" + std::to_string(m.id));
  EXPECT_EQ(with, (std::set<std::string>{"GateA:1", "GateA:2", "GateA:3", "GateA:4"}));
  EXPECT_EQ(without, (std::set<std::string>{"GateA:1", "GateA:2", "GateA:3", "GateA:4", "GateB:1", "GateB:2",
                                            "GateB:3", "GateB:4"}));
  // Turning around shows GateC only.
  std::set<std::string> back;
  for (const auto& m : occluding.observe(p, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()))))
    back.insert(m.gate);
  EXPECT_EQ(back, std::set<std::string>{"GateC"});
  // Markers below the ground are never seen (the ground occludes).
  Gate buried = a;
  buried.name = "GateE";
  for (auto& k : buried.corners) k.z() -= 5;
  IRCamera ground(cam, {buried}, &frames, 1);
  EXPECT_TRUE(ground.observe(p, Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()))).empty());
}

TEST(IRCamera, OptionalNoiseDropoutAndMislabelling) {
  CameraParams cam = loadCamera();
  const Course c = twoGateCourse();
  const Eigen::Vector3d p(0, 0, 2);
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  IRCamera ideal(cam, c.trueGates(), nullptr, 1);
  const std::vector<IRMarkerObs> ref = ideal.observe(p, q);
  ASSERT_EQ(ref.size(), 8u);
  cam.dropout_probability = 1.0;
  EXPECT_TRUE(IRCamera(cam, c.trueGates(), nullptr, 1).observe(p, q).empty());
  cam.dropout_probability = 0.0;
  cam.mislabel_probability = 1.0;
  {
    const auto obs = IRCamera(cam, c.trueGates(), nullptr, 1).observe(p, q);
    ASSERT_EQ(obs.size(), ref.size());
    for (size_t i = 0; i < obs.size(); ++i) {
      EXPECT_NE(obs[i].gate, ref[i].gate);  // every label wrong, but a real gate name
      EXPECT_GE(c.gateIndex(obs[i].gate), 0);
      EXPECT_EQ(obs[i].px, ref[i].px);
    }
  }
  cam.mislabel_probability = 0.0;
  cam.pixel_noise_std = 2.0;
  IRCamera noisy(cam, c.trueGates(), nullptr, 9);
  double sum2 = 0;
  int n = 0;
  for (int frame = 0; frame < 200; ++frame) {
    const auto obs = noisy.observe(p, q);
    ASSERT_EQ(obs.size(), ref.size());
    for (size_t i = 0; i < obs.size(); ++i) {
      sum2 += (obs[i].px - ref[i].px).squaredNorm() / 2;
      ++n;
    }
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 2.0, 0.1);
}
