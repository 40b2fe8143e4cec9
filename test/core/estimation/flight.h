// Synthetic flights for the estimator tests: a smooth racing-like trajectory integrated at
// 960 Hz with the same zero-order hold the EKF assumes (the IMU sample at t_k is the specific
// force and rate applied over [t_k, t_k+1]), IMU readings with FlightGoggles' noise. As in
// FlightGoggles the linear process noise is an acceleration the accelerometer reads
// (kick_in_accel; false: an unmeasured velocity kick).
#pragma once
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace dr::test {

struct FlightSample {
  double t;
  Eigen::Vector3d p, v, a;     // world truth
  Eigen::Quaterniond q;        // body -> world truth
  Eigen::Vector3d w;           // body rate truth
  Eigen::Vector3d f_meas, w_meas;  // IMU (with noise and bias)
};

class Flight {
 public:
  struct Options {
    double dt = 1.0 / 960.0;
    double accel_variance = 0.005, gyro_variance = 0.003;  // FlightGoggles
    double linear_process_noise = 0.0005;                   // (m/s)^2/s
    bool kick_in_accel = true;
    double gravity = 9.81;
    Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero(), gyro_bias = Eigen::Vector3d::Zero();
    uint64_t seed = 1;
  };
  explicit Flight(const Options& o) : o_(o), rng_(o.seed) {
    s_.t = 0;
    s_.p = Eigen::Vector3d(0, 0, 3);
    s_.v = velocity(0);
    s_.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
    fill();
  }
  // Analytic acceleration (world) and body rate of the flight: speeds to ~13 m/s, 1.2 g.
  static Eigen::Vector3d velocity(double t) {
    return {20 * 0.6 * std::cos(0.6 * t), 15 * 0.9 * std::cos(0.9 * t), 1.5 * 1.3 * std::cos(1.3 * t)};
  }
  static Eigen::Vector3d acceleration(double t) {
    return {-20 * 0.36 * std::sin(0.6 * t), -15 * 0.81 * std::sin(0.9 * t), -1.5 * 1.69 * std::sin(1.3 * t)};
  }
  static Eigen::Vector3d rate(double t) {
    return {1.2 * std::sin(1.1 * t), 0.9 * std::cos(0.7 * t), 0.6 * std::sin(0.3 * t + 0.4)};
  }
  const FlightSample& sample() const { return s_; }
  void step() {
    const double dt = o_.dt;
    FlightSample n = s_;
    n.t = s_.t + dt;
    const Eigen::Vector3d a = s_.a + kick_;
    n.p = s_.p + s_.v * dt + 0.5 * a * dt * dt;
    n.v = s_.v + a * dt;
    const Eigen::Vector3d r = s_.w * dt;
    n.q = (s_.q * Eigen::Quaterniond(Eigen::AngleAxisd(r.norm(), r.normalized()))).normalized();
    s_ = n;
    fill();
  }

 private:
  void fill() {
    s_.a = acceleration(s_.t);
    s_.w = rate(s_.t);
    const double sl = std::sqrt(o_.linear_process_noise / o_.dt);
    for (int i = 0; i < 3; ++i) kick_(i) = sl * normal_(rng_);
    const double sa = std::sqrt(o_.accel_variance), sg = std::sqrt(o_.gyro_variance);
    const Eigen::Vector3d na(normal_(rng_), normal_(rng_), normal_(rng_));
    const Eigen::Vector3d ng(normal_(rng_), normal_(rng_), normal_(rng_));
    const Eigen::Vector3d seen = o_.kick_in_accel ? kick_ : Eigen::Vector3d::Zero();
    s_.f_meas = s_.q.conjugate() * (s_.a + seen + Eigen::Vector3d(0, 0, o_.gravity)) + o_.accel_bias + sa * na;
    s_.w_meas = s_.w + o_.gyro_bias + sg * ng;
  }
  Options o_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  FlightSample s_;
  Eigen::Vector3d kick_ = Eigen::Vector3d::Zero();  // process-noise acceleration over the next step
};

// Chi-square quantile (Wilson-Hilferty approximation, good to <1 % for k >= 10).
inline double chi2Quantile(double k, double z /* standard normal quantile */) {
  const double h = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - h + z * std::sqrt(h), 3);
}

}  // namespace dr::test
