// The C++ side of the Python package (ROS-free, on the core): one drone in its simulator stepped a control
// period at a time (as sim_bridge: commands through the bridge's command gate), the built-in racer as a policy
// on those periods (the batch racer's RaceStack fed by StackFeed), and N drones as a Gymnasium environment's
// observations, rewards and terminations, written in one call.
#pragma once
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "estimation/state_estimator.h"
#include "race/race_runner.h"

namespace dr::python {

// One physics step as the racer receives it (StackFeed::deliver's arguments) and the velocity after it.
struct StepRecord {
  double t = 0;
  Eigen::Vector3d p, v;
  Eigen::Quaterniond q;
  Simulator::StepOutput out;
};

// One control period of a drone: its physics steps (none in the first frame of a run: the pose at t = 0).
struct Frame {
  bool initial = true;
  std::vector<StepRecord> steps;
  double t = 0;
  Quadrotor::State state;
  bool collision = false, finished = false;
  int gates_passed = 0, next_gate = 0;
  std::string outcome = "running";
  double lap_time = NAN;  // s, race clock of the last gate; NaN unless completed
};

struct SimOptions {
  std::string config_dir;  // holds vehicle/flightgoggles.yaml; "" = the repository's config/
  int steps_per_command = 4;  // physics steps per control period (the race's control_decimation)
  bool camera = true;
  double pixel_noise = -1, dropout = -1, mislabel = -1;  // camera noise; < 0: the vehicle file's
  double max_time = 0;     // s: the run is interrupted there (0: the course's timeout only)
  bool keep_steps = true;  // record every physics step in the frame (the racer needs them)
};

std::string configDir(const std::string& given);  // given, or the repository's config/
SimParams simParams(const SimOptions& o);

// A drone in its simulator, one control period per step().
class Drone {
 public:
  Drone(const Course& course, const SimOptions& options);
  void reset(uint64_t noise_seed);  // a new run on the course's current true gates
  // One control period holding `cmd` (stamped here, checked by the command gate: false if dropped).
  bool step(RateThrustCommand cmd);
  Course& course() { return course_; }
  const Simulator& sim() const { return *sim_; }
  Simulator& sim() { return *sim_; }
  const Frame& frame() const { return frame_; }
  const SimParams& params() const { return params_; }
  const CommandGate& gate() const { return session_->gate(); }
  uint64_t noiseSeed() const { return noise_seed_; }

 private:
  void summarize();
  Course course_;
  SimOptions opt_;
  SimParams params_;
  std::unique_ptr<RaceSession> session_;
  Simulator* sim_ = nullptr;  // the session's
  Frame frame_;
  uint64_t noise_seed_ = 1;
};

// The built-in racer (RaceStack) as a policy on a drone's frames.
class Racer {
 public:
  Racer(const Course& course, const RaceConfig& config, uint64_t noise_seed);
  void observe(const Frame& f);           // hands the frame's steps not handed yet to the stack
  RateThrustCommand act(const Frame& f);  // observe, then the command for the period starting at f.t
  const RaceStack& stack() const { return stack_; }

 private:
  Course course_;
  RaceStack stack_;
  StackFeed feed_;
  bool started_ = false;
  double last_t_ = -1;
};

// What a batch_racer line reports, from a finished run.
struct Report {
  Referee referee;
  RaceRunResult::Failure failure;
  double max_gate_error = 0;
};
Report report(const Simulator& sim, const RaceStack& stack);

struct EnvOptions {
  int gates_ahead = 2;         // next race gates in the observation
  bool nominal_gates = false;  // the observation's gates: nominal (what the racer knows) instead of true
  bool pixels = false;         // the beacon pixels of the next gates' markers (last frame)
  bool ekf_state = false;      // the state part from the EKF (IMU + pose sensor) instead of the truth
  double collision_penalty = 10.0;
  double rate_penalty = 0.0;   // per rad/s of body rate, per step
  bool autoreset = true;       // a finished drone is reset at its next step (Gymnasium's next-step mode)
  double bound_scale = 1.0;    // seeded draws within this multiple of each gate's bound
};

// N drones on one course (each its own draw of the true gates), stepped with normalised actions.
class Envs {
 public:
  Envs(const Course& course, int n, const SimOptions& sim, const EnvOptions& env);
  int size() const { return static_cast<int>(slots_.size()); }
  int obsSize() const;
  // Drone i on draw `course_seed` (< 0: nominal gates) with noise `noise_seed`; its later autoresets draw
  // their seeds from a generator seeded with course_seed. Writes its observation row.
  void reset(int i, int64_t course_seed, uint64_t noise_seed, float* obs);
  // actions: n x 4 (body rates, thrust in [-1, 1]; clipped there). Throws std::invalid_argument naming the
  // drone for a non-finite action, before any drone moves.
  void step(const double* actions, float* obs, double* reward, bool* terminated, bool* truncated);
  // The command an action gives, and the action closest to giving a command (the racer as a policy).
  RateThrustCommand command(const double* a) const;
  void action(const RateThrustCommand& c, double* a) const;
  Drone& drone(int i) { return *slots_[i].drone; }
  const EnvOptions& options() const { return opt_; }

 private:
  struct Slot {
    std::unique_ptr<Drone> drone;
    std::vector<double> path;  // m, course length from the start to each race gate's centre
    std::vector<Eigen::Vector3d> centres;  // true race gates, race order
    std::vector<GateCorners> seen;         // the observation's race gates (true or nominal), race order
    std::vector<IRMarkerObs> markers;      // the last beacon frame
    double progress = 0;
    bool done = false;
    std::mt19937_64 rng;
    std::unique_ptr<StateEstimator> ekf;
    std::unique_ptr<PoseSensor> pose_sensor;
  };
  void start(int i, int64_t course_seed, uint64_t noise_seed);
  double progressOf(const Slot& s) const;
  void observe(Slot& s, float* obs) const;
  void feedSensors(Slot& s);
  Course course_;
  SimOptions sim_opt_;
  EnvOptions opt_;
  SimParams params_;
  StateEstimatorParams ekf_params_;
  PoseSensor::Params pose_params_;
  std::vector<Slot> slots_;
  double rate_scale_, thrust_scale_;
};

// The bare simulator loop of bench_sim on `n` drones: each holds one command per control period, 4 physics
// steps, restarted when its run ends or at sim.max_time. Returns the wall seconds for `periods` periods of all.
double bareLoop(const Course& course, int n, long periods, const SimOptions& sim, const std::vector<double>& commands);

}  // namespace dr::python
