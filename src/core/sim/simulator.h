// The ROS-free FlightGoggles stand-in: Quadrotor + Course + gate frames + IR camera + referee + rangefinder + IMU,
// stepped at the vehicle's fixed 1/960 s. Camera and rangefinder fire every 16th step (60 Hz), the IMU every step
// once armed.
#pragma once
#include <cmath>
#include <limits>
#include <deque>

#include "dynamics/quadrotor.h"
#include "sim/gate_frames.h"
#include "sim/ir_camera.h"
#include "sim/referee.h"

namespace dr {

struct SimParams {
  VehicleParams vehicle;
  CameraParams camera;
  GateFrameParams frames;
  double range_variance;   // m^2
  double range_max;        // m
  double range_rate;       // Hz
  double imu_rate;         // Hz (must equal 1 / dt: one sample per step)
  bool rangefinder_sees_gates = true;  // the ray also stops at gate bars, not only the ground
  bool camera_enabled = true;

  static SimParams fromYaml(const YamlFile& vehicle_yaml);  // config/vehicle/flightgoggles.yaml
};

// A rangefinder reading as FlightGoggles publishes it on /uav/sensors/downward_laser_rangefinder: the
// distance along the body's -z axis, negative (-(d + noise)), and -(range_max + 1) (-21 m) when nothing is
// within range. range_value: the simulator's (>= 0, +inf when nothing is hit).
inline double flightgogglesRange(double range_value, double range_max) {
  return std::isfinite(range_value) ? -range_value : -(range_max + 1.0);
}

// The distance back from such a reading (the racer's side): +inf for "nothing within range", NaN for a NaN reading (the
// estimator drops it and says so), else -range_msg (a reading of 0 or above, not FlightGoggles', is taken as it is).
inline double rangeFromFlightGoggles(double range_msg, double range_max) {
  if (std::isnan(range_msg)) return range_msg;
  if (!std::isfinite(range_msg) || range_msg <= -(range_max + 0.5)) return std::numeric_limits<double>::infinity();
  return std::abs(range_msg);
}

class Simulator {
 public:
  struct StepOutput {
    bool imu = false;
    ImuSample imu_sample;
    bool camera = false;
    std::vector<IRMarkerObs> markers;
    double camera_stamp = 0;  // s, when the beacons were rendered (now - camera latency): their stamp
    bool range = false;
    double range_value = 0;  // m; +inf when nothing within range_max (REP 117)
    bool collision = false;  // this step
    bool finished = false;   // the referee ended the run (this step or before)
  };

  // The vehicle starts at the course's init pose, disarmed. All randomness derives from seed.
  Simulator(const SimParams& params, const Course& course, uint64_t seed);

  bool setCommand(const RateThrustCommand& cmd);  // forwards; invalid ones are counted and ignored
  // No-op (finished = true) once the run has ended, unless goOn() was called.
  StepOutput step();
  void interrupt();   // ends the run as FlightGoggles' SIGINT
  // After the run has ended, step() goes on as FlightGoggles' world does after the last gate (commands, sensors,
  // collisions), without the referee; the first thing hit is collisionAfterFinish() ("" none, "ground", a gate).
  void goOn() { go_on_ = referee_.finished(); }
  const std::string& collisionAfterFinish() const { return after_finish_; }

  double time() const { return quad_.time(); }
  long steps() const { return steps_; }
  int invalidCommands() const { return invalid_commands_; }
  const Quadrotor& quadrotor() const { return quad_; }
  const Referee& referee() const { return referee_; }
  const Course& course() const { return course_; }
  const GateFrames& frames() const { return frames_; }
  const SimParams& params() const { return params_; }
  VehicleState truthState() const { return quad_.vehicleState(); }
  int sensorDecimation() const { return decimation_; }

 private:
  SimParams params_;
  Course course_;
  Quadrotor quad_;
  GateFrames frames_;
  IRCamera camera_;
  Referee referee_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  int decimation_;
  long latency_steps_;  // camera latency in steps
  struct Frame {
    long deliver_step;
    double stamp;
    std::vector<IRMarkerObs> markers;
  };
  std::deque<Frame> frames_in_flight_;  // rendered, not delivered yet
  long steps_ = 0;
  int invalid_commands_ = 0;
  bool go_on_ = false;
  std::string after_finish_;
};

}  // namespace dr
