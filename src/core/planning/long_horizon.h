// Long-horizon planner (thesis ch. 5): a minimum-acceleration spline from the current state through every
// remaining gate in race order.
#pragma once
#include <array>

#include "planning/gate_sequencer.h"
#include "planning/min_time.h"

namespace dr {

// Where a re-solve starts: the previous trajectory's p, v and yaw at measured.t while the drone is within
// max_deviation of it (so tracking errors are not fed back into the plan, left for the controller to correct),
// else the measured state (first plan, large disturbance; max_deviation 0: always). from_previous: which one.
VehicleState replanStart(const Trajectory& previous, const VehicleState& measured, double max_deviation,
                         bool* from_previous = nullptr);

// m past the last gate along its normal where a free end (gates.free_end) puts the plan's end, else 0: at least
// v_max x min_piece_duration, so that the piece past the finish never caps the speed through it.
inline double lastExitDistance(const PlannerParams& p) {
  return p.gates.free_end ? std::max(p.gates.exit_distance, p.limits.v_max * p.allocation.min_piece_duration) : 0.0;
}

class LongHorizonPlanner {
 public:
  explicit LongHorizonPlanner(const PlannerParams& params);

  // Start: state p and v (the spline fixes derivatives 0..1 at its ends). Waypoints: gateWaypoints() of
  // remaining_gates, without the leading ones the drone is past or within min_waypoint_distance of. End: the last
  // waypoint, end_speed along the last gate's normal. Time: params.allocation. Yaw: along the velocity from the
  // state's yaw, or (yaw.gaze) facing the gate each piece flies to. t0 = state.t. Returns false (out untouched)
  // on invalid input (non-finite state or gates, no gate) or a failed solve.
  // Time-consistent re-plan (long_horizon.keep_timing, state from the last plan: from_previous): first_slot is
  // the race slot of remaining_gates[0]; a waypoint the last plan also had keeps its arrival time, and is dropped
  // once that is less than kMinLead ahead. With the same gates the re-plan is the last plan's tail (a minimum-
  // acceleration spline's tail is optimal for its own boundary state and times).
  bool plan(const VehicleState& state, const std::vector<GateWaypoint>& remaining_gates, Trajectory* out,
            int first_slot = 0, bool from_previous = false);
  static constexpr double kMinLead = 0.02;  // s
  bool lastPlanKeptTiming() const { return kept_timing_; }
  // The vehicle's drag (1/m) for the plans from now on (limits.drag_coefficient at start); a change re-allocates
  // the next plan's durations.
  void setDragCoefficient(double c);

  const std::vector<PathWaypoint>& waypoints() const { return last_.waypoints; }  // of the last plan (as crossed)
  const AllocationResult& lastAllocation() const { return result_; }

 private:
  // One re-plan's working set (plan() runs its steps on it in order).
  struct Draft {
    VehicleState state;
    const std::vector<GateWaypoint>* gates = nullptr;
    std::vector<PathWaypoint> w;  // the waypoints left; the last one the spline's end
    std::vector<long> keys;       // of w: race slot * 3 + rank within the gate
    bool timed = false;           // the last plan's timing may be kept (keep_timing, state taken from it)
    MinAccelerationSpline::State start, end;
    Eigen::Matrix3Xd base, points;       // inner waypoints: as the gates place them, and as crossed
    std::vector<Eigen::Vector3d> carry;  // each waypoint's crossing offset from the last plan
    std::vector<bool> stays;             // the crossing the drone flies to stays where it was
    Eigen::VectorXd kept;                // the last plan's durations
    bool times_kept = false, keep = false, first_kept = false;  // see keepTimes()
    int pieces() const { return static_cast<int>(w.size()); }
  };
  // The last plan, per waypoint.
  struct LastPlan {
    std::vector<PathWaypoint> waypoints;  // as crossed
    std::vector<long> keys;
    std::vector<double> arrival;          // absolute time
    std::vector<double> cap;              // m/s, approachCap of its gate (+inf: the gate was certain)
    std::vector<Eigen::Vector3d> offsets; // from its gate's own place (gates.free_crossings)
    std::vector<Eigen::Vector3d> velocity; // m/s, the plan's at the waypoint
    int find(long key) const;             // index of a key, -1 if not there
  };
  Draft draft(const VehicleState& state, const std::vector<GateWaypoint>& gates, int first_slot,
              bool from_previous) const;
  void carryCrossings(Draft* d) const;
  void keepTimes(Draft* d) const;
  bool solveKept(Draft* d, Trajectory* tr, AllocationResult* res);
  std::vector<CrossingGroup> crossingGroups(Draft* d) const;
  bool allocate(Draft* d, Trajectory* tr, AllocationResult* res);
  bool minTime(Draft* d, const std::vector<CrossingGroup>& groups, const Eigen::VectorXd* cap, Trajectory* tr,
               AllocationResult* res);
  void settle(Draft* d, bool settling, Trajectory* tr, AllocationResult* res);
  void assignYaw(const Draft& d, Trajectory* tr) const;
  void remember(Draft* d, const Trajectory& tr, const AllocationResult& res);
  double arrival(const Draft& d, long key) const;  // the last plan's arrival at key (NaN: none, or not timed)
  bool uncertain(const GateWaypoint& g) const;     // approached at v_unseen
  double approachCap(const GateWaypoint& g, const Eigen::Vector3d& p) const;  // m/s; +inf: none
  // The part of waypoint i's gate opening its crossing may use (gates.free_crossings); false: at its centre.
  bool crossingBox(const Draft& d, int i, CrossingGroup* box) const;

  PlannerParams params_;
  TimeAllocator<2> allocator_;
  MinTimeAllocator min_time_;  // allocation.method min_time
  LastPlan last_;
  bool kept_timing_ = false;
  bool realloc_pending_ = false;  // a re-allocation deferred by long_horizon.settle_time
  AllocationResult result_;
};

// A long horizon: gates and the drone's state in, the trajectory through the gates left out (the interface the
// long-horizon stage and its plugins share). Slots are the race's gates in order (a gate flown twice has two).
class LongHorizon {
 public:
  using Corners = std::array<Eigen::Vector3d, 4>;
  virtual ~LongHorizon() = default;
  // A gate estimate for race slot `slot` (uncertainty: m, the estimate's 1-sigma); false: refused.
  virtual bool setGateCorners(int slot, const Corners& corners, double uncertainty) = 0;
  // The drone's state; true when it just passed a gate (a re-plan is due).
  virtual bool updateState(const VehicleState& state) = 0;
  virtual bool haveState() const = 0;
  virtual bool finished() const = 0;  // every gate passed
  virtual int nextGate() const = 0;   // race slot of the next gate
  // Re-plans from the last state through the gates left; false: keep the last trajectory.
  virtual bool plan() = 0;
  virtual const Trajectory& trajectory() const = 0;
  // For rviz and warnings: the last plan's waypoints, and whether its timing met the limits.
  virtual std::vector<Eigen::Vector3d> waypoints() const { return {}; }
  virtual bool withinLimits() const { return true; }
  // The vehicle's drag as estimated in flight (1/m, a_drag = -c |v| v) for the plans from now on; false: not
  // taken (a planner that keeps its configured drag).
  virtual bool setDragCoefficient(double) { return false; }
};

// The thesis's long horizon: the race gates (nominal at start, then the estimates), the gate sequencer, and
// re-solves through the remaining gates from replanStart().
class LongHorizonTracker : public LongHorizon {
 public:
  // Race gates in order with their nominal corners.
  LongHorizonTracker(const PlannerParams& params, const std::vector<std::string>& names,
                     const std::vector<Corners>& nominal);

  // The gate keeps its flight direction. uncertainty: NaN or negative is refused; the nominal prior counts as
  // uncertain until the first call.
  bool setGateCorners(int slot, const Corners& corners, double uncertainty) override;
  // Orients the gates along the race on the first call (from this position), then advances the sequencer.
  bool updateState(const VehicleState& s) override;
  // False with no state yet, all gates passed, or a failed solve. The first plan after the last gate is the stop
  // (long_horizon.stop_accel): a braking piece to a hover point clear of the gates and the floor, held.
  bool plan() override;
  const Trajectory& trajectory() const override { return last_; }
  int nextGate() const override { return sequencer_.nextIndex(); }
  bool finished() const override { return sequencer_.finished(); }
  bool haveState() const override { return have_state_; }
  std::vector<Eigen::Vector3d> waypoints() const override;
  bool withinLimits() const override { return planner_.lastAllocation().within_limits; }
  bool setDragCoefficient(double c) override;
  const std::vector<GateWaypoint>& gates() const { return gates_; }

 private:
  PlannerParams params_;
  LongHorizonPlanner planner_;
  GateSequencer sequencer_;
  std::vector<GateWaypoint> gates_;
  bool stop();
  bool clear(const Eigen::Vector3d& p, double clearance, bool hover) const;
  bool have_state_ = false, stopped_ = false;
  VehicleState state_;
  Trajectory last_;
};

}  // namespace dr
