# Profile generalist, the default: fastest.yaml's limits, made to fly any course without a per-course profile.
#  - time allocation: the thesis allocation with its tightening passes (4 x 5 %, never on a piece into a gate not
#    yet seen), then the minimum-time allocation (planning/min_time.h), kept only when faster and within every
#    limit the thesis plan met; a re-allocation starts from the last plan (min_time_warm_start) and waits while
#    the drone is within settle_time of its next waypoint if it would bend its piece beyond the body-rate limit;
#  - time-consistent re-plans (long_horizon.keep_timing): a re-solve keeps the last plan's durations unless a gate
#    moved more than 0.3 m, changed certainty or its approach cap;
#  - every limit sampled with the vehicle's drag (thrust, tilt 80 deg, 75 within 2 m of a waypoint, body rate),
#    a_max 30, v_max 18;
#  - a gate not yet localised (uncertainty above limits.unseen_std) is approached at v_unseen at most and faced by
#    the camera (yaw.gaze);
#  - crossings free inside every opening from the first estimate (gates.free_crossings), less a margin from the
#    gate's uncertainty; entry and exit points where the race turns hard into or out of a gate;
#  - the last gate flown through at the plan's speed (gates.free_end), then a brake to a hover clear of the gates
#    (long_horizon.stop_accel).
# Tuned on the train range only (AlphaPilot seeds 0:999, generated tracks 0:999); figures, the held-out tracks and
# every main parameter at -30 % and +30 %: docs/results.md.
#
# Trajectory generation (thesis ch. 5 and 6.3). Units: m, s, rad.
limits:
  v_max: 18.0            # m/s, sampled |v| of every trajectory
  a_max: 30.0            # m/s^2, sampled |a|: thrust, tilt and body rate bind before it at speed; at low speed it keeps
                         # a thrust margin for feedback
  thrust_accel_min: 1.0   # m/s^2, T_min / m, |a + g z| (keeps the thrust direction defined)
  thrust_accel_max: 33.5  # m/s^2, T_max / m (vehicle 36.98 N / 1 kg); enforced by all_limits. 3.5 m/s^2 left for
                          # feedback: at 34 the free end's dash into the last gate lost races at 1 px (docs/results.md)
  roll_pitch_rate_max: 6.0      # rad/s, roll/pitch rate of the flat trajectory (enforced: all_limits)
  tilt_max_deg: 80.0      # deg, a + g z from world z (the controller's limit, 80): no inverted pulls
  tilt_gate_deg: 75.0     # deg, the tilt within tilt_gate_distance of a waypoint: 5 deg (tan 80 / tan 75 = 1.5x
  tilt_gate_distance: 2.0 # m   the horizontal force) left for the feedback where the path must be precise
  drag_coefficient: 0.1   # 1/m, the vehicle's (config/vehicle/flightgoggles.yaml): thrust, tilt and body rate are
                          # those of a + c |v| v + g z (at 17 m/s the drag alone takes 29 of the 33.5 m/s^2)
  v_unseen: 8.0           # m/s, approach speed to a gate whose estimate is uncertain (the prior may be off by
                          # the perturbation bound; a slower drone tilts less, so its camera sees farther)
  unseen_std: 0.3         # m, "uncertain": perception's uncertainty above this (1.5 m before any view)
  v_unseen_near: 3.0      # m/s: within unseen_near_distance + unseen_ramp_distance (6 m) of an uncertain gate the
  unseen_near_distance: 2.0 # cap falls to this at 2 m: a gate not found by then (above the view, or beside it
  unseen_ramp_distance: 4.0 # after a turn) is approached slowly enough to brake it into view (docs/results.md)
  camera_vfov_deg: 70.0   # deg, the camera's vertical field of view (config/vehicle/flightgoggles.yaml: fy 548.4 px, 768 px)
  unseen_view_margin_deg: 1.5 # deg: the approach to an uncertain gate is also capped where the drag's steady tilt,
                          # atan(c v^2 / g), is half the field of view minus this: 8.06 m/s here, so v_unseen binds.
                          # Faster, a gate at the drone's height is above the view (docs/planning.md)
time_allocation:
  method: min_time        # thesis (eqs 5.13-5.15) | min_time (planning/min_time.h)
  min_time_effort_weight: 0.001 # s per (m^2/s^3) of int |a|^2
  min_time_hold_uncertain: true # a piece into an uncertain gate keeps its thesis time
  min_time_warm_start: true # a re-allocation starts from the last plan's durations and crossings
  all_limits: true        # (1) also enforces thrust_accel_max, tilt_max_deg and roll_pitch_rate_max
  nominal_speed: 13.0     # v_m, m/s: T_i = alpha_i d_i / v_m
  alpha_growth: 1.1       # alpha_i of a violating piece grows by at least this per iteration
  max_iterations: 40
  tighten_passes: 4       # after the thesis allocation, 4 passes shortening each piece by 5 % (tighten_step) while
                          # every limit holds (the thesis only lengthens pieces); a piece into a gate not yet seen is
                          # left as it is
  tighten_step: 0.95
  min_piece_duration: 0.2 # s
  samples_per_piece: 16
gates:
  approach_distance: 0.0     # m before and after each gate centre, along its normal (0: centre only)
  collision_radius: 0.15     # m, FlightGoggles collision sphere
  sequencer_margin: 0.3      # m, opening enlarged by this before a crossing counts
  min_waypoint_distance: 1.0 # m, leading waypoints nearer (or behind the drone) are dropped
  end_speed: 3.0             # m/s along the last gate's normal at the end of the long horizon (free_end: false)
  free_end: true             # the finish is flown through: the plan ends free (its speed the fastest) at an exit
                             # point past the last gate (v_max x min_piece_duration), then stop_accel brakes
  exit_distance: 1.0         # m, exit point past a gate after which the race turns by more than
  exit_turn_deg: 60.0        # deg: the path leaves the frame straight before the turn (split-S, slalom)
  entry_distance: 1.0        # m, entry point before a gate the race turns into by more than
  entry_turn_deg: 75.0       # deg (the direction from the previous gate against its normal): the path crosses the
                             # frame straight after the turn, not curving through the frame's depth (docs/tracks.md)
  free_crossings: true       # every gate is crossed where the long horizon's cost is least inside its opening
                             # (planning/crossings.h), not at its centre, from its first estimate
  crossing_margin: 0.5       # m from the opening's edges, plus crossing_std_factor x the gate's uncertainty
  crossing_std_factor: 2.0   # x the gate's uncertainty, added to crossing_margin, less
  crossing_correction_accel: 0.0 # m/s^2: of a gate not yet localised, accel x tau^2 / 6 of that multiple is
                             # taken off, what a correction can still fly out in the time tau left to the gate once it
                             # is seen; 0: none (docs/results.md "The default of issue 40")
  crossing_depth: 0.1        # m, half the frame's depth (the simulator's bars are 0.2 m deep): a pass more oblique
  crossing_oblique_deg: 45.0 # deg than this from the normal needs more than crossing_margin from the edges, as the
                             # margin across the path and the depth crossed slantwise grow (long_horizon.cpp
                             # crossingBox; docs/planning.md "An oblique pass")
  crossing_min_height: 1.8   # m: never lower (nor a gate whose centre is lower crossed below it): the plan has
                             # no ground constraint
yaw:
  look_ahead: 0.3         # s, face the trajectory 0.3 s ahead (the camera turns into a turn before the drone)
  yaw_rate_max: 3.0       # rad/s
  min_speed: 0.5          # m/s horizontal; slower: keep the last yaw
  sample_dt: 0.02         # s
  gaze: uncertain         # face the gate a piece flies to while it is not yet certain (limits.unseen_std): the
                          # camera finds it before the velocity turns to it; all: every gate; none: along the
                          # velocity (look-ahead)
  gaze_min_distance: 3.0  # m, nearer than this (horizontal): the velocity's heading again
long_horizon:
  rate: 60.0              # Hz, re-solve timer (also re-solved on every gate update)
  max_deviation: 1.0      # m, re-solve from the previous plan while the drone is this close to it, else from the drone
  keep_timing: true       # a re-solve from the previous plan keeps its durations (time-consistent plans)
  settle_time: 0.15       # s: a re-allocation that bends the piece the drone is on beyond settle_body_rate x
  settle_body_rate: 1.0   # roll_pitch_rate_max waits while the drone is this close to its next waypoint
                          # (LongHorizonPlanner::plan)
  stop_accel: 10.0        # m/s^2: after the last gate, brake at this (up to 2x, clear of the gates' frames by
                          # stop_clearance 1 m) to a hover not below crossing_min_height, held until shut down
  drag_prior_std: 0.05    # 1/m: plan with the drag the IMU measures in flight, limits.drag_coefficient its prior
  drag_force_std: 0.7     # m/s^2, an IMU sample's body-x/y force about the drag model (FlightGoggles' noise)
  drag_step: 0.01         # 1/m: the estimate is taken in these steps, off the prior once 3 sigma off it,
  drag_hold: 0.5          # s: each step once called for this long (DragEstimator::planned)
short_horizon:
  horizon: 1.0            # t_h, s
  max_deviation: 1.0      # m, start from the last short horizon while the drone is this close to it
  sample_interval: 0.1    # t_d, s
  merge_time: 0.3         # s, waypoints carry the start's offset from the long trajectory, fading to 0 over
                          # 0.3 s (0: the thesis, on it from the first waypoint)
  search_window: 0.3      # s, t_c search around the last t_c (6.3.2)
  search_step: 0.005      # s
  decimation: 1           # plan on every k-th odometry message
  path_rate: 10.0         # Hz, /drone_racing/short_horizon/path
