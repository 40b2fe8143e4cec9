// One race in one process: the simulator core and the RaceStack exchanging, at the node
// graph's rates, exactly what the nodes exchange over topics (truth pose every step, IMU
// at 960 Hz, pose sensor, beacons at 60 Hz, a command every control period).
#pragma once
#include <cmath>

#include "common/nees.h"
#include "race/race_stack.h"
#include "sim/pose_sensor.h"
#include "sim/race_session.h"

namespace dr {

struct RaceRunOptions {
  uint64_t noise_seed = 1;   // simulator noise (process, IMU, camera, pose sensor)
  double max_sim_time = 0;   // s, 0 = the challenge timeout only
  bool record = false;       // keep a 60 Hz log of truth, reference and speed
  bool verbose = false;      // one line per simulated second on stdout
  RaceStack::KnownGates known_gates = RaceStack::KnownGates::Off;  // diagnostic: the planner gets the true gates
  double linger = 0;         // s the world goes on after a completed race (Simulator::goOn), the racer flying
};

struct RaceLogSample {
  double t;
  Eigen::Vector3d p, v, ref_p;
  std::vector<double> gate_error;  // m, |estimated - true centre| per estimate (a recurring gate once)
  double yaw = 0, ref_yaw = 0;     // rad, true heading and the reference's
  // ekf / vio: truth - estimate of position, velocity, attitude (body rotation vector, rad), and the
  // estimator's standard deviation of each (NaN in pose_differencing and before arming).
  Eigen::Matrix<double, 9, 1> est_error = Eigen::Matrix<double, 9, 1>::Constant(NAN);
  Eigen::Matrix<double, 9, 1> est_std = Eigen::Matrix<double, 9, 1>::Constant(NAN);
  std::vector<double> gate_std;  // m, perception's uncertainty of each estimate (what limits.unseen_std tests)
};

struct RaceRunResult {
  Referee referee;
  int invalid_commands = 0;
  std::vector<RaceLogSample> log;
  double maxGateError = 0;  // m, worst |estimate - truth| over race gates at the end
  struct GateEstimateReport {
    std::string name;
    uint32_t accepted, rejected;
    double error;  // m, |estimated centre - true centre| at the end
    double error_at_pass;  // m, the same when the referee counted the gate (NaN if never)
  };
  std::vector<GateEstimateReport> gates;
  // The estimator against the truth, once per beacon frame from arming to the end (ekf and vio modes):
  // sums of squared errors and the NEES of position, velocity, attitude (body rotation vector, as the error
  // state) and the three together.
  struct EstimationReport {
    long samples = 0;
    Eigen::Vector3d sq_error = Eigen::Vector3d::Zero();  // m^2, (m/s)^2, rad^2
    NeesSum nees[4];                                     // p, v, attitude, all 9
    double max_position_error = 0;                       // m
  };
  EstimationReport estimation;
  // Each gate estimate a beacon frame updated, its centre against the true centre, with the centre covariance
  // perception reports (vio: the estimator's, of the gate relative to the drone, against that error).
  NeesSum gate_nees;
  double pixel_std = NAN;  // px, the beacons' noise perception (vio: the estimator) used at the end
  // 1/m at the end: the drag estimated in flight, and the drag the long horizon was last given (NaN: the
  // configured one throughout, or not estimated).
  double drag_estimate = NAN, drag_planned = NAN;
  // Why a race did not complete with every gate (kind "" for one that did): what ended it, the gate it
  // concerns (the one hit, else the next one to pass, or the first skipped), that gate's role in a split-S
  // (the upper gate has the next race gate straight below it, the lower one is that gate), the part of its
  // true frame hit (top, bottom, left, right bar, seen along the flight direction), and the moment: speed,
  // distance to the reference, the gate estimate's error and whether perception had accepted a view of it.
  struct Failure {
    std::string kind;  // "" | collision | ground | timeout | skipped | interrupted
    std::string gate, role, side;
    double speed = NAN, tracking_error = NAN, gate_error = NAN;
    bool gate_seen = false;
    std::string summary() const;  // one phrase: "collision with G3 (split-S lower, bottom bar) at 9.1 m/s, ..."
  };
  Failure failure;
  // Within RaceRunOptions::linger after the finish: what the drone hit ("" nothing), and whether the controller
  // failed safe (a reference or state lost).
  std::string after_finish;
  bool failsafe_after_finish = false;
};

// The failure of a finished race (kind "" if it completed with every gate), from the referee, the vehicle's state
// at the end and the stack's reference and gate estimates.
RaceRunResult::Failure classifyFailure(const Course& course, const Referee& referee, const Quadrotor::State& state,
                                       const RaceStack& stack);
// The split-S role of race gate i: "upper" when the next race gate stands below it (centres within 1.5 m
// horizontally, >= 2 m lower, flown the other way), "lower" for that gate, else "".
std::string splitSRole(const std::vector<Gate>& race_gates, int i);
// The bar of a gate's frame a point is nearest beyond (top, bottom, left, right as seen along the flight
// direction `heading`, a unit vector); for a point inside the opening's outline, the edge it is nearest.
std::string frameSide(const Gate& gate, const Eigen::Vector3d& heading, const Eigen::Vector3d& p);

// The simulator's outputs handed to a RaceStack as the nodes receive them (flyRace, the Python racer): after each physics
// step the truth pose (ekf: the pose sensor's), IMU, beacon pixels as float32, range as sensor_msgs/Range carries it.
class StackFeed {
 public:
  StackFeed(const SimParams& sim_params, const RaceConfig& config, uint64_t noise_seed);
  // Before the first step: the pose at t = 0, and vio's start from the map and start pose of the rosparams.
  void start(const Course& course, double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, RaceStack& stack);
  void deliver(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Simulator::StepOutput& out, RaceStack& stack);

 private:
  double range_max_;
  std::unique_ptr<PoseSensor> pose_sensor_;  // ekf
};

RaceRunResult flyRace(const SimParams& sim_params, const Course& course, const RaceConfig& config,
                      const RaceRunOptions& options = {});

}  // namespace dr
