// Both state estimators on arbitrary IMU and pose streams (any stamps, any values): never a crash,
// and whenever state() reports a state it is finite.
#include "estimation/state_estimator.h"
#include "fuzz_common.h"

using namespace dr;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const StateEstimatorParams base = StateEstimatorParams::fromYaml(
      YamlFile::load(std::string(DR_SOURCE_DIR) + "/config/estimator.yaml"),
      YamlFile::load(std::string(DR_SOURCE_DIR) + "/config/vehicle/flightgoggles.yaml"), "ekf");
  dr_fuzz::Bytes in(data, size);
  StateEstimatorParams p = base;
  p.mode = (in.byte() & 1) ? StateEstimatorParams::Mode::Ekf : StateEstimatorParams::Mode::PoseDifferencing;
  StateEstimator est(p);
  double t = 0;
  for (int k = 0; k < 64 && !in.empty(); ++k) {
    const uint8_t op = in.byte();
    t = (op & 2) ? in.number() : t + 1.0 / 960;
    if (op & 1) {
      const Eigen::Vector3d pos(in.number(), in.number(), in.number());
      const Eigen::Quaterniond q(1 + in.number(), in.number(), in.number(), in.number());
      if (op & 4) {
        StateEstimator::Mat6 cov = StateEstimator::Mat6::Identity() * 1e-3;
        cov(in.byte() % 6, in.byte() % 6) = in.number();
        est.onPose(t, pos, q, cov);
      } else {
        est.onPose(t, pos, q);
      }
    } else {
      est.onImu(t, Eigen::Vector3d(in.number(), in.number(), 9.81 + in.number()),
                Eigen::Vector3d(in.number(), in.number(), in.number()));
    }
    VehicleState s;
    if (est.state(&s)) {
      DR_FUZZ_REQUIRE(s.p.allFinite() && s.v.allFinite() && s.a.allFinite() && s.w.allFinite());
      DR_FUZZ_REQUIRE(s.q.coeffs().allFinite());
      DR_FUZZ_REQUIRE(est.poseCovariance().allFinite() && est.twistCovariance().allFinite());
    }
  }
  return 0;
}
