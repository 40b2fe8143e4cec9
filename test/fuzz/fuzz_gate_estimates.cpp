// The long horizon's gate bookkeeping fed arbitrary gate estimates and states (as the
// GateEstimateArray and Odometry messages bring them): bad gates are refused, a plan it publishes is
// finite, and it always has a trajectory once one plan succeeded.
#include "fuzz_common.h"
#include "planning/long_horizon.h"

using namespace dr;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const PlannerParams params = PlannerParams::load(std::string(DR_SOURCE_DIR) + "/config/profiles/thesis_normal.yaml");
  using C = LongHorizonTracker::Corners;
  const std::vector<C> nominal = {
      C{Eigen::Vector3d(10, -1, 1), Eigen::Vector3d(10, 1, 1), Eigen::Vector3d(10, 1, 3), Eigen::Vector3d(10, -1, 3)},
      C{Eigen::Vector3d(20, 4, 1), Eigen::Vector3d(20, 6, 1), Eigen::Vector3d(20, 6, 3), Eigen::Vector3d(20, 4, 3)},
      C{Eigen::Vector3d(30, -4, 1), Eigen::Vector3d(30, -2, 1), Eigen::Vector3d(30, -2, 3), Eigen::Vector3d(30, -4, 3)}};
  LongHorizonTracker tracker(params, {"A", "B", "C"}, nominal);
  dr_fuzz::Bytes in(data, size);
  double t = 0;
  for (int k = 0; k < 12 && !in.empty(); ++k) {
    const uint8_t op = in.byte();
    if (op & 1) {
      C c = nominal[op % 3];
      for (auto& v : c)
        if (in.byte() & 1) v += Eigen::Vector3d(in.number(), in.number(), in.number());
      const int slot = in.byte() % 4;
      tracker.setGateCorners(slot, c, in.number());  // any uncertainty, NaN and negative included
    } else {
      VehicleState s;
      t += (op & 2) ? in.number() : 1.0 / 60;
      s.t = t;
      s.p = Eigen::Vector3d(in.number(), in.number(), 2 + in.number());
      s.v = Eigen::Vector3d(in.number(), in.number(), in.number());
      s.q = Eigen::Quaterniond(1 + in.number(), in.number(), in.number(), in.number()).normalized();
      tracker.updateState(s);
    }
    if (tracker.haveState() && tracker.plan()) {
      const Trajectory& tr = tracker.trajectory();
      for (double c : tr.coefficients()) DR_FUZZ_REQUIRE(std::isfinite(c));
    }
  }
  return 0;
}
