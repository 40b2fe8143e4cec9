// FlightGoggles' reporter rules (flightgoggles_reporter): a race gate is passed when the vehicle position is
// strictly inside the axis-aligned box of its 4 corners inflated by 0.1 m and closer than gate_width to the plane
// through corners 0, 1, 2 (no direction check); gates count in order, and if a later gate fires first the skipped
// ones are failed. The clock starts at arming. Outcome: completed (the last gate fired), timeout, collision (ends
// the run) or interrupted. Laps, and gates that recur: the race list is every lap's gates in order; a lap counts
// only with each of its gates passed in order; the gate that fired last cannot fire again before another one has
// (else one pass, or hovering in its plane, would count its next occurrence).
#pragma once

#include "sim/course.h"

namespace dr {

class Referee {
 public:
  enum class Outcome { Running, Completed, Timeout, Collision, Interrupted };
  struct GateResult {
    std::string name;
    bool passed = false;
    bool failed = false;  // skipped: a later gate fired first
    double time = 0;      // race clock (s since arming) of the pass
    Eigen::Vector3d location = Eigen::Vector3d::Zero();  // vehicle position at the pass
  };

  // Race gates (true locations) in order, gate_width and timeout from the course.
  explicit Referee(const Course& course, double inflation = 0.1);
  // gates_per_lap 0: one lap of all race gates.
  Referee(const std::vector<Gate>& race_gates, double gate_width, double timeout, double inflation = 0.1,
          int gates_per_lap = 0);

  void start(double t_arm);  // the race clock starts
  // One check at sim time t (s) with the vehicle at p (m) moving at v (m/s). No-op before start()
  // or once finished. Returns the number of gates that fired in this call (0 or 1).
  int update(double t, const Eigen::Vector3d& p, const Eigen::Vector3d& v);
  void collision(double t, const std::string& what);  // ends the run
  void interrupt(double t);                           // ends the run

  // FlightGoggles' gate event test.
  static bool isEvent(const Gate& gate, const Eigen::Vector3d& p, double inflation, double gate_width);

  bool started() const { return started_; }
  bool finished() const { return outcome_ != Outcome::Running; }
  Outcome outcome() const { return outcome_; }
  static std::string outcomeName(Outcome o);  // completed | timeout | collision | interrupted | running
  const std::vector<GateResult>& gates() const { return results_; }
  int nextGate() const { return next_; }  // index of the next gate to pass
  int gatesPassed() const;
  double raceTime() const { return last_t_ - t_start_; }  // s since arming (to the end if finished)
  double lapTime() const;   // race clock of the last gate; NaN unless completed
  int laps() const { return static_cast<int>(gates_.size()) / gates_per_lap_; }
  // Duration of each lap (race clock from the previous lap's last gate, or from arming); NaN for a lap
  // not finished or with a skipped gate.
  std::vector<double> lapSplits() const;
  int lapsCompleted() const;  // laps with every gate in order
  double score() const;     // 10 x gates passed - lap time if completed, else 0
  double maxSpeed() const { return max_speed_; }
  double meanSpeed() const;  // time average of |v| since arming
  const std::string& collisionWith() const { return collision_with_; }

  std::string resultsYaml() const;
  void writeResultsYaml(const std::string& path) const;  // throws std::runtime_error if unwritable

 private:
  std::vector<Gate> gates_;
  std::vector<GateResult> results_;
  double gate_width_, timeout_, inflation_;
  bool started_ = false;
  Outcome outcome_ = Outcome::Running;
  int next_ = 0, gates_per_lap_ = 1;
  int blocked_ = -1;  // race index of the gate that fired last
  double t_start_ = 0, last_t_ = 0, lap_time_ = 0;
  double max_speed_ = 0, speed_integral_ = 0;
  std::string collision_with_;
};

}  // namespace dr
