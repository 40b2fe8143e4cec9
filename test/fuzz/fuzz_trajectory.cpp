// Trajectories as a PolynomialTrajectory message brings them (t0, order, durations, coefficients), and
// the spline solver on arbitrary boundary states, waypoints and durations: a trajectory is refused
// (exception / false) or evaluates finite; sampling and yaw assignment are bounded work.
#include <stdexcept>

#include "fuzz_common.h"
#include "planning/spline.h"
#include "planning/trajectory.h"
#include "planning/yaw.h"

using namespace dr;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  dr_fuzz::Bytes in(data, size);
  const uint8_t op = in.byte();
  if (op & 1) {  // a message
    const int order = in.byte() % 18 - 1;
    const int pieces = in.byte() % 6;
    std::vector<double> T(pieces), c;
    for (auto& d : T) d = in.number();
    const size_t nc = (op & 2) ? in.byte() : static_cast<size_t>(std::max(0, pieces * 4 * (order + 1)));
    for (size_t k = 0; k < nc; ++k) c.push_back(in.number());
    try {
      Trajectory tr(in.number(), order, T, c);
      const double t = tr.t0() + in.number();
      const FlatReference r = tr.reference(std::isfinite(t) ? t : tr.t0());
      DR_FUZZ_REQUIRE(r.p.allFinite() || !std::isfinite(tr.duration()));
      tr.sample(in.number());
      YawParams yp;
      yp.yaw_rate_max = 3.0, yp.min_speed = 0.5, yp.sample_dt = 0.01;
      assignYawFromVelocity(&tr, in.number(), yp);
    } catch (const std::invalid_argument&) {
    }
  } else {  // a solve
    const int N = 1 + in.byte() % 8;
    MinSnapSpline::State a, b;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) a(i, j) = in.number(), b(i, j) = in.number();
    Eigen::Matrix3Xd pts(3, N - 1);
    for (int i = 0; i < pts.cols(); ++i) pts.col(i) = Eigen::Vector3d(in.number(), in.number(), in.number());
    Eigen::VectorXd T(N);
    for (int i = 0; i < N; ++i) T[i] = in.number();
    MinSnapSpline s;
    Trajectory tr;
    if (s.solve(a, b, pts, T, &tr)) {
      for (double c : tr.coefficients()) DR_FUZZ_REQUIRE(std::isfinite(c));
      DR_FUZZ_REQUIRE(tr.reference(tr.t0() + 0.5 * tr.duration()).p.allFinite());
    }
  }
  return 0;
}
