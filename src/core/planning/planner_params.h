// Parameters of the planning module, from a profile (one struct per section, validated on load; errors name the
// file, key and value).
#pragma once
#include <string>

#include "common/config.h"

namespace dr {

// Dynamic limits the trajectories must respect (sampled).
struct DynamicLimits {
  double v_max = 0.0;             // m/s, |v|
  double a_max = 0.0;             // m/s^2, |a|
  double thrust_accel_min = 0.0;  // m/s^2, collective thrust / mass lower bound, |a + g z|
  double thrust_accel_max = 0.0;  // m/s^2, upper bound (FlightGoggles: 36.98 N / 1 kg)
  double roll_pitch_rate_max = 0.0;     // rad/s, roll/pitch rate |w_xy| = |j_perp| / |a + g z|
  double tilt_max_deg = 90.0;     // deg, angle of a + g z from world z (a controller flies no steeper); >= 90: none
  // deg, m: within tilt_gate_distance of a waypoint (a crossing, an entry or exit point, the start and the end)
  // the min-time allocation keeps the tilt within tilt_gate_deg (raised as tilt_max_deg is by the boundary): a
  // reserve below the controller's limit for the feedback where the path must be precise and where the drone is
  // (a re-plan starts at its state). 0: off.
  double tilt_gate_deg = 0.0;
  double tilt_gate_distance = 0.0;
  // 1/m, the vehicle's drag (a_drag = -c |v| v): with it the thrust, tilt and body-rate limits apply to
  // a + c |v| v + g z, what the rotors must supply (FlightGoggles: 0.1, 29 m/s^2 at 17 m/s); 0: none.
  double drag_coefficient = 0.0;
  // m/s, speed limit on the approach to a gate whose estimate is still uncertain by more than unseen_std; 0: v_max.
  double v_unseen = 0.0;
  double unseen_std = 0.3;  // m
  // deg, the camera's vertical field of view, and the margin kept inside its half: the approach to an uncertain
  // gate is also capped at the speed whose steady drag tilt atan(c v^2 / g) is half the field of view less the
  // margin (70 deg, c 0.1, 1.5 deg: 8.06 m/s). 0: no such cap (also with drag_coefficient 0).
  double camera_vfov_deg = 0.0;
  double unseen_view_margin_deg = 0.0;
  // m/s: nearer than unseen_near_distance + unseen_ramp_distance to an uncertain gate, the cap falls linearly
  // to v_unseen_near at unseen_near_distance; 0: off.
  double v_unseen_near = 0.0;
  double unseen_near_distance = 2.0;  // m
  double unseen_ramp_distance = 4.0;  // m
  // m/s, the approach speed to an uncertain gate: v_unseen, at most the field of view's speed; 0: none.
  double unseenSpeed() const;
  // The same at a distance (m) from the gate, in steps of 0.5 m/s (a re-plan re-times only when it moves a step).
  double unseenSpeed(double distance) const;
  static DynamicLimits fromYaml(const YamlFile& y);
};

struct MinTimeParams {
  // The minimum-time allocation's solver (planning/min_time.h); the profile's time_allocation.min_time_* keys
  // set effort_weight, penalty_weight, margin and max_iterations.
  double effort_weight = 1e-4;    // w_e, s per (m^2/s^3) of int |a|^2 dt: a little smoothness
  double penalty_weight = 1e5;    // w_p, on the sampled limit penalties (x time)
  // Penalties act at margin * limit (thrust_accel_min / margin; tilt: margin * angle). The samples are
  // evaluateLimits()'s when samples_per_piece = check_samples, so a margin near 1 still passes it on samples.
  double margin = 0.99;
  int samples_per_piece = 16;     // K: samples at k / K of every piece, k = 0..K
  double min_duration = 0.02;     // s, every T_i stays above it
  double floor_z = -1e9;          // m, z below it is penalised (z - floor_z relative to 1 m); -1e9: none
  int max_iterations = 200;       // L-BFGS iterations (per phase: a cold start with free crossings has two)
  double max_seconds = 1.0;       // s, the optimiser's wall time: a safety net far above the iterations' (repeatable)
  int check_samples = 16;         // evaluateLimits() samples per piece of the result
  double init_speed_ratio = 0.6;  // cold start without durations: T_i = d_i / (ratio * v_max), at least 0.1 s
  // Terms of P (bits, for tests that isolate one term's gradient); default all.
  enum Term : unsigned { kSpeed = 1, kAccel = 2, kThrustMax = 4, kThrustMin = 8, kTilt = 16, kRate = 32, kFloor = 64 };
  unsigned terms = 127;
};

struct TimeAllocationParams {
  enum class Method { Thesis, MinTime };
  Method method = Method::Thesis;
  double nominal_speed = 0.0;       // v_m of eq. 5.13, m/s
  bool all_limits = false;          // (1) also enforces thrust_accel_max, tilt_max_deg and roll_pitch_rate_max
  double alpha_growth = 0.0;        // minimum factor on alpha_i per iteration (> 1)
  int max_iterations = 0;           // thesis iterations
  // After the thesis allocation: passes of coordinate descent that shorten each piece by tighten_step while
  // every limit still holds. 0: off.
  int tighten_passes = 0;
  double tighten_step = 0.9;
  double min_piece_duration = 0.0;  // s
  int samples_per_piece = 0;        // limit checks per piece
  MinTimeParams min_time;  // method min_time (planning/min_time.h), after (1): keys min_time_effort_weight, ...
  double min_time_floor = 0.5;             // m, z below it is penalised (lowered to the start's and waypoints')
  // A piece into an uncertain gate keeps (1)'s duration: min-time only re-times the rest.
  bool min_time_hold_uncertain = false;
  // A re-allocation starts from the last plan (its durations and crossings) when that plan reaches every
  // waypoint left (optional key; false: from (1)'s durations and the openings' centres).
  bool min_time_warm_start = false;
  static TimeAllocationParams fromYaml(const YamlFile& y);
};

struct GateParams {
  double approach_distance = 0.0;      // m; approach / exit points along the gate normal, 0 = centre only
  double collision_radius = 0.0;       // m, vehicle sphere (FlightGoggles 0.15 m)
  double sequencer_margin = 0.0;       // m, opening enlarged by this for a crossing to count
  double min_waypoint_distance = 0.0;  // m, leading waypoints closer than this (or behind) are dropped
  double end_speed = 0.0;              // m/s, speed along the last gate's normal at the end
  bool free_end = false;               // the end velocity free (the last gate flown through at the plan's speed)
  // An exit point exit_distance past a gate along its normal where the race turns by more than exit_turn_deg to
  // the next gate; 0: none.
  double exit_distance = 0.0;          // m
  double exit_turn_deg = 90.0;         // deg
  // An entry point entry_distance before a gate along its normal where the race arrives turning by more than
  // entry_turn_deg (the direction from the previous gate, or the start, against its normal; markEntries). 180: none.
  double entry_turn_deg = 180.0;       // deg
  double entry_distance = 0.0;         // m; 0: none
  // Crossing points free inside the opening (planning/crossings.h, LongHorizonPlanner::crossingBox): where the
  // long horizon's cost is least, within the opening less the margins below; false: at the centre.
  bool free_crossings = false;
  double crossing_margin = 0.5;        // m
  double crossing_std_factor = 2.0;    // the uncertainty's multiple added to the margin
  double crossing_depth = 0.0;         // m, half the frame's depth along the normal; 0: no oblique-pass margin
  double crossing_oblique_deg = 45.0;  // deg from the normal up to which crossing_margin alone holds
  double crossing_correction_accel = 0.0;  // m/s^2; 0: the whole multiple, however far the gate
  double crossing_min_height = 0.0;    // m above the ground (z = 0): a free crossing is never lower
  static GateParams fromYaml(const YamlFile& y);
};

struct YawParams {
  double yaw_rate_max = 0.0;  // rad/s
  double min_speed = 0.0;     // m/s horizontal; below it the last yaw is kept
  double sample_dt = 0.0;     // s, yaw sampling step
  double look_ahead = 0.0;    // s: face the trajectory's position this much later (0: the velocity)
  // Face the gate a piece flies to (farther than gaze_min_distance): None, Uncertain (only a gate not yet
  // certain, limits.unseen_std) or All; the short horizon then keeps the long plan's heading.
  enum class Gaze { None, Uncertain, All };
  Gaze gaze = Gaze::None;
  double gaze_min_distance = 3.0;  // m, horizontal
  static YawParams fromYaml(const YamlFile& y);
};

struct LongHorizonParams {
  double rate = 0.0;  // Hz, re-solve timer (>= 60)
  double max_deviation = 0.0;  // m, re-solve from the previous plan while the drone is this close to it
  bool keep_timing = false;    // a re-solve from the previous plan keeps its durations (LongHorizonPlanner::plan)
  // s; with keep_timing: a re-allocation that bends the piece the drone is on beyond settle_body_rate x
  // limits.roll_pitch_rate_max waits while the drone is less than this from the waypoint it flies to; 0: off.
  double settle_time = 0.0;
  double settle_body_rate = 1.0;
  // m/s^2, after the last gate: brake at this to a hover clear of the gates' frames by stop_clearance (m) and of
  // the floor (LongHorizonTracker::plan); 0: the plan ends at the last gate (optional keys).
  double stop_accel = 0.0;
  double stop_clearance = 1.0;
  // The drag in flight (estimation/drag_estimator.h, race/planning_stages.h): the long horizon plans with the
  // IMU's estimate of the vehicle's drag, limits.drag_coefficient its prior of 1-sigma drag_prior_std (1/m; 0:
  // off, the configured drag throughout), each IMU sample's body-x/y force drag_force_std (m/s^2) about the
  // model; the estimate is taken in steps of drag_step (1/m) held drag_hold (s): DragEstimator::planned.
  double drag_prior_std = 0.0;
  double drag_force_std = 0.7;
  double drag_step = 0.01;
  double drag_hold = 0.5;
  static LongHorizonParams fromYaml(const YamlFile& y);
};

struct ShortHorizonParams {
  double horizon = 0.0;          // t_h, s
  double max_deviation = 0.0;    // m, start from the last short horizon while the drone is this close
  double sample_interval = 0.0;  // t_d, s
  double merge_time = 0.0;       // s, waypoints carry the start's offset from the long trajectory, fading
                                 // to zero over this time (0, the thesis: waypoints on the long trajectory)
  double search_window = 0.0;    // s, t_c search window around the last t_c (6.3.2)
  double search_step = 0.0;      // s, coarse search step before refinement
  int decimation = 1;            // node: plan on every k-th odometry message
  double path_rate = 0.0;        // Hz, node: short-horizon Path publication
  static ShortHorizonParams fromYaml(const YamlFile& y);
};

struct PlannerParams {
  DynamicLimits limits;
  TimeAllocationParams allocation;
  GateParams gates;
  YawParams yaw;
  LongHorizonParams long_horizon;
  ShortHorizonParams short_horizon;
  static PlannerParams fromYaml(const YamlFile& y);
  static PlannerParams load(const std::string& path);  // fromYaml, every key of the file known
};

}  // namespace dr
