// Gate perception on arbitrary beacon frames (ids, pixels, vehicle poses, camera and tf updates):
// never a crash, and every gate estimate stays finite whatever it was fed.
#include "fuzz_common.h"
#include "perception/gate_perception.h"

using namespace dr;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const auto nominal = loadNominalGates(YamlFile::fromString(
      "Gate1:\n  nominal_location: [[10, -1, 1], [10, 1, 1], [10, 1, 3], [10, -1, 3]]\n"
      "Gate2:\n  nominal_location: [[20, 4, 1], [20, 6, 1], [20, 6, 3], [20, 4, 3]]\n",
      "nominal"));
  static const GatePerceptionParams params = [] {
    GatePerceptionParams p = GatePerceptionParams::fromYaml(YamlFile::load(std::string(DR_SOURCE_DIR) + "/config/perception.yaml"));
    return p;
  }();
  CameraIntrinsics cam;
  cam.width = 1024, cam.height = 768, cam.fx = cam.fy = 548.4, cam.cx = 512, cam.cy = 384;
  dr_fuzz::Bytes in(data, size);
  GatePerceptionParams p = params;
  p.filter = (in.byte() & 1) ? GatePerceptionParams::Filter::Kalman : GatePerceptionParams::Filter::MovingAverage;
  p.use_three_markers = in.byte() & 1;
  GatePerception perc(p, cam, defaultBodyToCamera(), nominal, {"Gate1", "Gate2"});
  double t = 0;
  for (int frame = 0; frame < 16 && !in.empty(); ++frame) {
    const uint8_t op = in.byte();
    if (op == 0xfe) {  // a camera_info
      CameraIntrinsics c = cam;
      c.fx = in.number(), c.fy = in.number(), c.cx = in.number(), c.cy = in.number();
      perc.setCamera(c);
      continue;
    }
    if (op == 0xff) {  // a tf
      Eigen::Isometry3d T = defaultBodyToCamera();
      T.translation() = Eigen::Vector3d(in.number(), in.number(), in.number());
      T.linear()(in.byte() % 3, in.byte() % 3) = in.number();
      perc.setBodyToCamera(T);
      continue;
    }
    std::vector<MarkerPixel> markers;
    const int n = op % 9;
    for (int k = 0; k < n; ++k) {
      MarkerPixel m;
      m.gate = (in.byte() & 1) ? "Gate1" : ((in.byte() & 1) ? "Gate2" : "Other");
      m.id = static_cast<int8_t>(in.byte());
      m.px = Eigen::Vector2d(512 + in.number() * 4, 384 + in.number() * 3);
      markers.push_back(m);
    }
    const Eigen::Vector3d pos(in.number(), in.number(), 2 + in.number());
    const Eigen::Quaterniond q(1 + in.number(), in.number(), in.number(), in.number());
    t += (in.byte() & 1) ? in.number() : 1.0 / 60;
    perc.update(t, markers, pos, q);
    for (const auto& e : perc.estimates()) {
      DR_FUZZ_REQUIRE(e.center.allFinite());
      DR_FUZZ_REQUIRE(std::isfinite(e.yaw));
      for (const auto& c : e.corners) DR_FUZZ_REQUIRE(c.allFinite());
    }
  }
  return 0;
}
