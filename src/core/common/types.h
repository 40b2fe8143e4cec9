// Plain types shared by the core modules (no ROS). World frame: x, y, z up, metres.
// Body frame: x forward, y left, z up. Quaternions map body to world.
#pragma once
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace dr {

constexpr double kGravity = 9.81;  // m/s^2, as FlightGoggles
constexpr double kDeg = M_PI / 180.0;  // rad per degree

// Kinematic state of the vehicle, as the estimator reports it.
struct VehicleState {
  double t = 0.0;                                             // s
  Eigen::Vector3d p = Eigen::Vector3d::Zero();                // m, world
  Eigen::Vector3d v = Eigen::Vector3d::Zero();                // m/s, world
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();      // body -> world
  Eigen::Vector3d w = Eigen::Vector3d::Zero();                // rad/s, body
  Eigen::Vector3d a = Eigen::Vector3d::Zero();                // m/s^2, world (if known)
};

// Differentially-flat reference: position and derivatives plus yaw.
struct FlatReference {
  double t = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d j = Eigen::Vector3d::Zero();
  double yaw = 0.0;       // rad
  double yaw_rate = 0.0;  // rad/s
};

// The vehicle's only input: body rates + collective thrust (FlightGoggles' RateThrust).
struct RateThrustCommand {
  double t = 0.0;
  Eigen::Vector3d rates = Eigen::Vector3d::Zero();  // rad/s, body
  double thrust = 0.0;                              // N, collective, along body z
};

// A time as a ROS header stamp carries it (whole nanoseconds: ros::Time::fromSec, then toSec). The batch
// racer hands its racer these numbers, the very ones the nodes receive, so that a lockstep ROS race and a
// batch race are the same computation.
inline double stampTime(double t) {
  if (!(t >= 0.0) || t > 4294967295.0) return t;
  const double sec = std::floor(t);
  uint64_t nsec = static_cast<uint64_t>(std::round((t - sec) * 1e9));
  const uint64_t s = static_cast<uint64_t>(sec) + nsec / 1000000000ull;
  nsec %= 1000000000ull;
  return static_cast<double>(s) + 1e-9 * static_cast<double>(nsec);
}

// A value as a float32 message field carries it (FlightGoggles' IRMarker pixels). Through a volatile:
// GCC 12 at -O3 dropped a plain (double)(float) round trip here.
inline double asFloat32(double v) {
  volatile float f = static_cast<float>(v);
  return f;
}

// A double as a rosparam carries it (XmlRpc writes "%.16g": the 17th digit is lost). The batch racer hands
// its racer the map and start pose the nodes read from the simulator's rosparams.
inline double asXmlRpcDouble(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.16g", v);
  return std::strtod(buf, nullptr);
}

// For `return refuse(why, "reason")`: the reason into *why when given; false.
inline bool refuse(std::string* why, const std::string& reason) {
  if (why) *why = reason;
  return false;
}

inline bool isValid(const RateThrustCommand& c) {
  return c.rates.allFinite() && std::isfinite(c.thrust) && c.thrust >= 0.0;
}

inline bool isValid(const VehicleState& s) {
  return std::isfinite(s.t) && s.p.allFinite() && s.v.allFinite() && s.q.coeffs().allFinite() &&
         s.w.allFinite() && std::abs(s.q.norm() - 1.0) < 1e-3;
}

inline bool isValid(const FlatReference& r) {
  return std::isfinite(r.t) && r.p.allFinite() && r.v.allFinite() && r.a.allFinite() &&
         r.j.allFinite() && std::isfinite(r.yaw) && std::isfinite(r.yaw_rate);
}

inline double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

inline double yawOf(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

}  // namespace dr
