// Controllers: fixed points, linearisation, closed-loop behaviour on the simulator
// core, saturation fuzz, fail-safe helpers, configuration errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "control/controller.h"
#include "control/flatness.h"
#include "control/geometric.h"
#include "control/limits.h"
#include "control/small_angle.h"
#include "dynamics/quadrotor.h"

using namespace dr;

namespace {

const std::string kVehicle = std::string(DR_SOURCE_DIR) + "/config/vehicle/flightgoggles.yaml";
const std::string kConfig = std::string(DR_SOURCE_DIR) + "/config/controller.yaml";

ControlLimits limits() {
  return ControlLimits::fromYaml(YamlFile::load(kVehicle), YamlFile::load(kConfig));
}

std::unique_ptr<Controller> make(const std::string& kind, ControllerOverrides o = {}) {
  return makeController(kind, YamlFile::load(kConfig), limits(), o);
}

VehicleParams vehicle(bool noise) {
  VehicleParams p = VehicleParams::fromYaml(YamlFile::load(kVehicle));
  p.process_noise = noise;
  return p;
}

Eigen::Quaterniond yawQ(double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

// Closed loop on the simulator core: the controller at every physics step.
struct Flight {
  Quadrotor quad;
  std::unique_ptr<Controller> ctrl;
  double max_tilt = 0;  // rad, largest tilt seen
  double min_z = 1e9;   // m, lowest altitude seen
  Flight(const std::string& kind, const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0, bool noise = false)
      : quad(vehicle(noise), 7), ctrl(make(kind)) {
    quad.reset(p0, q0, 0.0);
    while (quad.time() < quad.params().reset_timeout) quad.step();
  }
  void fly(const FlatReference& ref, double duration) {
    const double t_end = quad.time() + duration;
    while (quad.time() < t_end) {
      RateThrustCommand c = ctrl->compute(quad.vehicleState(), ref);
      if (!quad.armed()) c.thrust = std::max(c.thrust, quad.params().min_arming_thrust);
      ASSERT_TRUE(quad.setCommand(c));
      quad.step();
      const double tilt = std::acos(std::clamp(quad.state().q.toRotationMatrix()(2, 2), -1.0, 1.0));
      max_tilt = std::max(max_tilt, tilt);
      min_z = std::min(min_z, quad.state().p.z());
    }
  }
};

}  // namespace

TEST(ControlLimits, LoadsVehicleAndMargins) {
  const ControlLimits l = limits();
  EXPECT_DOUBLE_EQ(l.mass, 1.0);
  EXPECT_DOUBLE_EQ(l.gravity, 9.81);
  EXPECT_NEAR(l.vehicle_max_thrust, 4 * 1.91e-6 * 2200 * 2200, 1e-9);  // 36.98 N
  EXPECT_GT(l.max_thrust, l.hoverThrust());
  EXPECT_LE(l.max_thrust, l.vehicle_max_thrust);
  EXPECT_LT(l.min_thrust, l.hoverThrust());
  EXPECT_GT(l.max_tilt, 0.0);
  EXPECT_LT(l.max_tilt, M_PI / 2);
}

TEST(ControlLimits, BadConfigNamesKeyAndValue) {
  const YamlFile veh = YamlFile::load(kVehicle);
  const auto bad = YamlFile::fromString(
      "limits: {min_thrust: 1.0, max_thrust_fraction: 0.97, max_tilt_deg: 95.0, rate_command_max: [10, 10, 6]}",
      "bad.yaml");
  try {
    ControlLimits::fromYaml(veh, bad);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("max_tilt_deg"), std::string::npos) << m;
    EXPECT_NE(m.find("95"), std::string::npos) << m;
  }
  const auto low = YamlFile::fromString(
      "limits: {min_thrust: 1.0, max_thrust_fraction: 0.2, max_tilt_deg: 60, rate_command_max: [10, 10, 6]}",
      "low.yaml");
  EXPECT_THROW(ControlLimits::fromYaml(veh, low), ConfigError);  // 7.4 N < m g
  const auto neg = YamlFile::fromString(
      "limits: {min_thrust: 1.0, max_thrust_fraction: 0.9, max_tilt_deg: 60, rate_command_max: [10, -1, 6]}",
      "neg.yaml");
  EXPECT_THROW(ControlLimits::fromYaml(veh, neg), ConfigError);
}

TEST(Factory, KindsAndErrors) {
  EXPECT_EQ(make("small_angle")->name(), "small_angle");
  EXPECT_EQ(make("geometric")->name(), "geometric");
  EXPECT_THROW(make("pid"), ConfigError);
  const auto missing = YamlFile::fromString("geometric: {kp: [1, 1, 1], kv: [1, 1, 1]}", "m.yaml");
  try {
    makeController("geometric", missing, limits());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("k_r"), std::string::npos) << e.what();
  }
  const auto neg = YamlFile::fromString(
      "small_angle: {kp: [1, -1, 1], kd: [1, 1, 1], k_attitude: [1, 1, 1], feedforward: true, "
      "drag_feedforward: false}",
      "n.yaml");
  EXPECT_THROW(makeController("small_angle", neg, limits()), ConfigError);
  // Overrides win over the file.
  auto g = make("geometric", ControllerOverrides{false, true});
  auto* gc = dynamic_cast<GeometricController*>(g.get());
  ASSERT_NE(gc, nullptr);
  EXPECT_FALSE(gc->params().feedforward);
  EXPECT_TRUE(gc->params().drag_feedforward);
}

// Zero error at hover -> thrust m g, zero rates (both controllers, any yaw).
TEST(Hover, FixedPointBothControllers) {
  for (const std::string kind : {"small_angle", "geometric"}) {
    for (double yaw : {0.0, 1.0, -2.5, M_PI}) {
      auto c = make(kind);
      VehicleState s;
      s.p = {1, 2, 3};
      s.q = yawQ(yaw);
      FlatReference r;
      r.p = s.p;
      r.yaw = yaw;
      const RateThrustCommand cmd = c->compute(s, r);
      EXPECT_NEAR(cmd.thrust, 9.81, 1e-9) << kind << " yaw " << yaw;
      EXPECT_LT(cmd.rates.norm(), 1e-9) << kind << " yaw " << yaw;
    }
  }
}

// The thrust direction of the small-angle inversion, run through the full
// nonlinear model a = u1/m R(phi, theta, psi) e3 - g e3, reproduces the commanded
// acceleration to first order: its Jacobian at hover equals the identity.
TEST(SmallAngle, InversionMatchesLinearisedModel) {
  const double m = 1.0, g = 9.81;
  for (double yaw : {0.0, 0.7, -2.0}) {
    auto accel = [&](const Eigen::Vector3d& a_cmd) {
      const Eigen::Vector3d u = smallAngleInversion(a_cmd, yaw, m, g);
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(u[2], Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(u[1], Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      return Eigen::Vector3d(u[0] / m * R.col(2) - Eigen::Vector3d(0, 0, g));
    };
    Eigen::Matrix3d J;
    const double h = 1e-5;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(i);
      J.col(i) = (accel(d) - accel(-d)) / (2 * h);
    }
    EXPECT_LT((J - Eigen::Matrix3d::Identity()).norm(), 1e-6) << "yaw " << yaw << "\n" << J;
    // Second-order residual: small for 0.1 m/s^2, grows quadratically.
    const Eigen::Vector3d a(0.1, -0.1, 0.05);
    EXPECT_LT((accel(a) - a).norm(), 2e-3);
  }
  // Euler extraction is the inverse of Rz Ry Rx.
  const Eigen::Vector3d e(0.3, -0.2, 1.1);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(e[2], Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(e[1], Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(e[0], Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_LT((eulerZYX(R) - e).norm(), 1e-12);
}

// The small-angle law near hover is the linear map of the thesis: for small
// errors (position, velocity, attitude) the output equals the linear model
// built from the gains (u1 = m(g + kp_z e_z + kd_z e_vz), rates = K_att (angle_des - angle),
// then the inner-loop boost b omega_c - (b - 1) omega).
TEST(SmallAngle, MatchesLinearModelNearHover) {
  auto c = make("small_angle", ControllerOverrides{false, false});
  const auto p = dynamic_cast<SmallAngleController*>(c.get())->params();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (double yaw : {0.0, 0.9}) {
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d ep(u(rng), u(rng), u(rng)), ev(u(rng), u(rng), u(rng));
      const Eigen::Vector3d att(u(rng), u(rng), u(rng));  // roll, pitch, yaw offsets
      VehicleState s;
      s.w = Eigen::Vector3d(u(rng), u(rng), u(rng));  // measured rates (inner-loop boost term)
      s.q = Eigen::AngleAxisd(yaw + att[2], Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(att[1], Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(att[0], Eigen::Vector3d::UnitX());
      FlatReference r;
      r.p = ep;
      r.v = ev;
      r.yaw = yaw;
      const RateThrustCommand cmd = c->compute(s, r);
      const Eigen::Vector3d a = p.kp.cwiseProduct(ep) + p.kd.cwiseProduct(ev);
      const double g = 9.81, sy = std::sin(yaw), cy = std::cos(yaw);
      const double phi_des = (a.x() * sy - a.y() * cy) / g, theta_des = (a.x() * cy + a.y() * sy) / g;
      Eigen::Vector3d rates(p.k_attitude[0] * (phi_des - att[0]), p.k_attitude[1] * (theta_des - att[1]),
                                  p.k_attitude[2] * (-att[2]));
      const double b = p.inner_loop_boost;  // omega_sent = b omega_c - (b - 1) omega
      rates = b * rates - (b - 1) * s.w;
      EXPECT_NEAR(cmd.thrust, 1.0 * (g + a.z()), 1e-9);
      EXPECT_LT((cmd.rates - rates).norm(), 1e-8) << cmd.rates.transpose() << " vs " << rates.transpose();
    }
  }
}

TEST(Flatness, BodyRatesOfACoordinatedTurn) {
  // Level circle at speed V radius R, yaw along the velocity: the exact body
  // rates are the turn rate V/R about world z, expressed in the body.
  const double V = 8, Rr = 10, w = V / Rr, g = 9.81;
  const double th = 0.4;
  const Eigen::Vector3d er(std::cos(th), std::sin(th), 0), et(-std::sin(th), std::cos(th), 0);
  const Eigen::Vector3d a = -V * V / Rr * er, j = -V * V * V / (Rr * Rr) * et;
  const Eigen::Vector3d f = a + Eigen::Vector3d(0, 0, g);
  const Eigen::Matrix3d R = attitudeFromThrustAxis(f.normalized(), th + M_PI / 2);
  const Eigen::Vector3d rates = flatBodyRates(R, f.norm(), j, w);
  const Eigen::Vector3d exact = R.transpose() * Eigen::Vector3d(0, 0, w);
  EXPECT_LT((rates - exact).norm(), 1e-9) << rates.transpose() << " vs " << exact.transpose();
  // vee is the inverse of the hat map.
  Eigen::Matrix3d S;
  S << 0, -3, 2, 3, 0, -1, -2, 1, 0;
  EXPECT_EQ(vee(S), Eigen::Vector3d(1, 2, 3));
  // Attitude from thrust axis: orthonormal, z column is the axis, heading kept.
  const Eigen::Matrix3d Rd = attitudeFromThrustAxis(Eigen::Vector3d(0.3, -0.2, 0.9).normalized(), 1.2);
  EXPECT_LT((Rd.transpose() * Rd - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(Rd.determinant(), 1.0, 1e-12);
  const Eigen::Matrix3d Rs = attitudeFromThrustAxis(Eigen::Vector3d(1, 0, 0), 0.0);  // singular case
  EXPECT_TRUE(Rs.allFinite());
  EXPECT_NEAR(Rs.determinant(), 1.0, 1e-9);
}

TEST(Flatness, DragCompensation) {
  const Eigen::Vector3d v(3, 4, 0), a(1, 0, 0);
  EXPECT_LT((dragCompensation(0.1, v) - Eigen::Vector3d(1.5, 2.0, 0)).norm(), 1e-12);
  // Rate = numerical derivative along v + a t.
  const double h = 1e-6;
  const Eigen::Vector3d num = (dragCompensation(0.1, v + h * a) - dragCompensation(0.1, v - h * a)) / (2 * h);
  EXPECT_LT((dragCompensationRate(0.1, v, a) - num).norm(), 1e-6);
  EXPECT_EQ(dragCompensationRate(0.1, Eigen::Vector3d::Zero(), a), Eigen::Vector3d::Zero());
}

// 1 m step in x, y and z from hover in the simulator: converges, overshoot < 5 % (measured:
// < 0.5 %, 90 % rise in 0.66-0.86 s with the gains of config/controller.yaml).
TEST(ClosedLoop, StepConvergesWithBoundedOvershoot) {
  for (const std::string kind : {"small_angle", "geometric"}) {
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d p0(0, 0, 5);
      Flight f(kind, p0, yawQ(0.3));
      FlatReference r;
      r.p = p0 + Eigen::Vector3d::Unit(axis);
      r.yaw = 0.3;
      double overshoot = 0;
      for (int k = 0; k < 600; ++k) {  // 6 s in 10 ms slices
        f.fly(r, 0.01);
        overshoot = std::max(overshoot, f.quad.state().p[axis] - r.p[axis]);
      }
      const double err = (f.quad.state().p - r.p).norm();
      std::printf("  %s step axis %d: overshoot %.3f m, final error %.4f m\n", kind.c_str(), axis,
                  overshoot, err);
      EXPECT_LT(err, 0.03) << kind << " axis " << axis;
      EXPECT_LT(overshoot, 0.05) << kind << " axis " << axis;  // bound: 5 % of the step
      EXPECT_LT(f.quad.state().v.norm(), 0.05) << kind << " axis " << axis;
    }
  }
}

// Geometric controller recovers from 150 deg initial roll (upside down, almost).
TEST(ClosedLoop, GeometricRecoversFrom150DegRoll) {
  const Eigen::Vector3d p0(0, 0, 20);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(150.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  Flight f("geometric", p0, q0);
  FlatReference r;
  r.p = p0;
  f.fly(r, 1.0);
  const Eigen::Matrix3d R1 = f.quad.state().q.toRotationMatrix();
  EXPECT_GT(R1(2, 2), std::cos(30.0 * M_PI / 180.0));  // nearly upright after 1 s (measured 19 deg)
  f.fly(r, 7.0);
  const Eigen::Matrix3d R = f.quad.state().q.toRotationMatrix();
  std::printf("  150 deg roll: tilt after 1 s %.1f deg, altitude lost %.2f m, final error %.4f m\n",
              std::acos(R1(2, 2)) * 180 / M_PI, p0.z() - f.min_z, (f.quad.state().p - r.p).norm());
  EXPECT_LT(p0.z() - f.min_z, 5.0);
  EXPECT_GT(R(2, 2), std::cos(2.0 * M_PI / 180.0));  // level within 2 deg
  EXPECT_LT((f.quad.state().p - r.p).norm(), 0.1);
  EXPECT_LT(f.quad.state().v.norm(), 0.1);
}

// Random fuzz over states and references (including NaN and huge values): the
// output is always finite, thrust within [min, max], rates within the limits.
TEST(Saturation, FuzzNeverNaNAndWithinLimits) {
  const ControlLimits l = limits();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_real_distribution<double> e(-3, 6);  // log10 of the magnitude
  auto big = [&]() { return u(rng) * std::pow(10.0, e(rng)); };
  auto vec = [&]() { return Eigen::Vector3d(big(), big(), big()); };
  for (const std::string kind : {"small_angle", "geometric"}) {
    for (bool drag : {false, true}) {
      auto c = make(kind, ControllerOverrides{true, drag});
      for (int k = 0; k < 20000; ++k) {
        VehicleState s;
        s.p = vec();
        s.v = vec();
        s.w = vec();
        s.q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
        FlatReference r;
        r.p = vec();
        r.v = vec();
        r.a = vec();
        r.j = vec();
        r.yaw = big();
        r.yaw_rate = big();
        if (k % 7 == 0) s.p.x() = NAN;
        if (k % 11 == 0) r.a.y() = INFINITY;
        if (k % 13 == 0) s.q.coeffs() *= 2.0;  // not a unit quaternion
        if (k % 17 == 0) {  // exactly singular directions
          r.a = Eigen::Vector3d(0, 0, -9.81);
          r.p = s.p.allFinite() ? s.p : Eigen::Vector3d::Zero();
          r.v = s.v;
        }
        const RateThrustCommand cmd = c->compute(s, r);
        ASSERT_TRUE(isValid(cmd)) << kind << " k " << k;
        ASSERT_GE(cmd.thrust, l.min_thrust) << kind;
        ASSERT_LE(cmd.thrust, l.max_thrust) << kind;
        ASSERT_TRUE((cmd.rates.cwiseAbs().array() <= l.rate_command_max.array()).all()) << kind;
      }
    }
  }
}

// Saturation keeps the thrust direction (attitude first) and gives up magnitude.
TEST(Saturation, KeepsDirectionGivesUpMagnitude) {
  const ControlLimits l = limits();
  auto c = make("geometric");
  auto* g = dynamic_cast<GeometricController*>(c.get());
  VehicleState s;
  s.p = {0, 0, 5};
  FlatReference r;
  r.p = s.p;
  r.a = {25, 0, 25};  // |a + g| = 42 m/s^2 > max thrust / m, tilt 33 deg < limit
  c->compute(s, r);
  s.q = Eigen::Quaterniond(g->debug().R_des);  // vehicle already at the desired attitude
  const RateThrustCommand cmd = c->compute(s, r);
  EXPECT_DOUBLE_EQ(cmd.thrust, l.max_thrust);  // |F| = 42 N > max: clamped
  EXPECT_LT(cmd.rates.norm(), 1e-9);
  const Eigen::Vector3d z_des = g->debug().R_des.col(2);
  const Eigen::Vector3d want = Eigen::Vector3d(25, 0, 25 + 9.81).normalized();
  EXPECT_LT((z_des - want).norm(), 1e-12);
  // Beyond the tilt limit: the vertical part is kept, the horizontal shortened.
  const Eigen::Vector3d F = limitTilt(Eigen::Vector3d(100, 0, 9.81), l);
  EXPECT_NEAR(F.z(), 9.81, 1e-12);
  EXPECT_NEAR(std::atan2(F.x(), F.z()), l.max_tilt, 1e-12);
  // Downward force: on the cone, never below zero.
  const Eigen::Vector3d D = limitTilt(Eigen::Vector3d(1, 0, -5), l);
  EXPECT_GE(D.z(), 0.0);
  EXPECT_TRUE(D.allFinite());
  EXPECT_EQ(limitTilt(Eigen::Vector3d(0, 0, -5), l), Eigen::Vector3d::Zero());
}

TEST(FailSafe, Helpers) {
  const ControlLimits l = limits();
  const RateThrustCommand h = hoverCommand(l, 2.5);
  EXPECT_DOUBLE_EQ(h.t, 2.5);
  EXPECT_DOUBLE_EQ(h.thrust, 9.81);
  EXPECT_EQ(h.rates, Eigen::Vector3d::Zero());
  RateThrustCommand bad;
  bad.t = 1;
  bad.rates = {NAN, 0, 0};
  bad.thrust = 20;
  EXPECT_DOUBLE_EQ(applyLimits(bad, l).thrust, 9.81);
  EXPECT_EQ(applyLimits(bad, l).rates, Eigen::Vector3d::Zero());
  bad.rates = {0, 0, 0};
  bad.thrust = NAN;
  EXPECT_TRUE(isValid(applyLimits(bad, l)));
  EXPECT_DOUBLE_EQ(clampThrust(-5, l), l.min_thrust);
  EXPECT_DOUBLE_EQ(clampThrust(1e9, l), l.max_thrust);
  EXPECT_EQ(clampRates(Eigen::Vector3d(100, -100, NAN), l), Eigen::Vector3d(l.rate_command_max[0], -l.rate_command_max[1], 0));
  VehicleState s;
  s.t = 4;
  s.p = {1, 2, 3};
  s.v = {5, 0, 0};
  s.q = yawQ(0.8);
  const FlatReference r = holdReference(s);
  EXPECT_EQ(r.p, s.p);
  EXPECT_EQ(r.v, Eigen::Vector3d::Zero());
  EXPECT_NEAR(r.yaw, 0.8, 1e-12);
  // A controller given an invalid state or reference falls back to level hover.
  for (const std::string kind : {"small_angle", "geometric"}) {
    auto c = make(kind);
    VehicleState ns = s;
    ns.v.x() = NAN;
    const RateThrustCommand a = c->compute(ns, r);
    EXPECT_DOUBLE_EQ(a.thrust, 9.81);
    EXPECT_EQ(a.rates, Eigen::Vector3d::Zero());
    FlatReference nr = r;
    nr.yaw = NAN;
    EXPECT_DOUBLE_EQ(c->compute(s, nr).thrust, 9.81);
  }
}
