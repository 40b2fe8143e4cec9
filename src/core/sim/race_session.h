// One simulated race as the batch racer, the Python simulator and sim_bridge run it: the simulator, the command gate
// that takes the racer's commands (sim/command_gate.h), the control period, the time limit and the world going on
// after the finish. The driver: commands go through offer(), at each controlTick() the last one offered is taken
// (takeCommand()), then step() until done().
#pragma once
#include "sim/command_gate.h"
#include "sim/simulator.h"

namespace dr {

class RaceSession {
 public:
  struct Params {
    int control_period_steps = 4;  // physics steps per control period
    double max_time = 0.0;         // s: the race is interrupted at this sim time; 0: the course's timeout only
    double linger = 0.0;           // s the world goes on after the finish, the racer flying
    bool lockstep = true;          // a command must be stamped for the current control period
    void check() const;            // ConfigError naming the key and the allowed range
  };
  RaceSession(const SimParams& sim, const Course& course, uint64_t noise_seed, const Params& params);

  bool controlTick() const { return sim_.steps() % p_.control_period_steps == 0; }
  // A command judged at sim time `now`; taken by the next takeCommand() when accepted or clamped. The caller
  // serialises offer() and takeCommand() (the bridge takes commands on another thread).
  CommandGate::Verdict offer(RateThrustCommand* c, double now);
  bool takeCommand();  // the last command offered flies from now on; false if none was taken
  // One physics step; out.finished once the race is over (at the time limit it is interrupted). After the
  // finish the world goes on for linger s, then, or at the first thing hit after the finish, done().
  Simulator::StepOutput step();
  bool done() const { return done_; }
  bool lingering() const { return linger_end_ >= 0.0; }

  Simulator& sim() { return sim_; }
  const Simulator& sim() const { return sim_; }
  const CommandGate& gate() const { return gate_; }

 private:
  Params p_;
  Simulator sim_;
  CommandGate gate_;
  RateThrustCommand pending_;
  bool have_pending_ = false, done_ = false;
  double linger_end_ = -1.0;
};

}  // namespace dr
