// Noisy, delayed pose sensor (a stand-in for a visual-inertial or motion-capture pose): the simulator pushes the
// true pose every step; at `rate` a sample is taken, Gaussian noise added (position, and attitude as a small
// rotation vector in the body frame), and delivered `latency` s later, stamped with the time it was taken. Seeded.
#pragma once
#include <Eigen/Dense>
#include <cstdint>
#include <deque>
#include <random>
#include <vector>

#include "common/config.h"

namespace dr {

struct PoseMeasurement {
  double t = 0.0;  // s, when the pose was sampled (the message stamp)
  Eigen::Vector3d p = Eigen::Vector3d::Zero();            // world, m
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // body -> world
  // Covariance of [position (world), attitude error (body rotation vector)], m^2 and rad^2.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

class PoseSensor {
 public:
  struct Params {
    double rate = 0.0;          // Hz
    double position_std = 0.0;  // m, per axis
    double attitude_std = 0.0;  // rad, per axis of the body rotation vector
    double latency = 0.0;       // s, delivery delay
    // The `pose_sensor` section of config/estimator.yaml: rate, position_std, attitude_std_deg, latency.
    static Params fromYaml(const YamlFile& section);
  };

  PoseSensor(const Params& params, uint64_t seed);

  // The true pose at time t (call every simulation step, t increasing). Takes a sample
  // when one is due (the first call samples at once).
  void push(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);
  // Measurements whose delivery time (sample time + latency) is <= now, oldest first.
  std::vector<PoseMeasurement> poll(double now);

  const Params& params() const { return params_; }

 private:
  Params params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double next_sample_ = -1e300;
  std::deque<PoseMeasurement> pending_;
};

}  // namespace dr
