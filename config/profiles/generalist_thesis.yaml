# Profile generalist_thesis: generalist.yaml with the thesis allocation alone (no minimum-time allocation, no
# long_horizon.settle_time): the baseline the minimum-time allocation is compared against
# (race_matches_batch_min_time.test, bench_planning, docs/results.md "Minimum-time allocation").
#
# Trajectory generation (thesis ch. 5 and 6.3). Units: m, s, rad.
limits:
  v_max: 18.0            # m/s, sampled |v| of every trajectory
  a_max: 30.0            # m/s^2, sampled |a|: thrust, tilt and body rate bind before it at speed; at low speed it keeps
                         # a thrust margin for feedback (35: official median 17.31 s too, but the VIO race of seed 0 hits the
                         # ground after Gate1, found 3 m off)
  thrust_accel_min: 1.0   # m/s^2, T_min / m, |a + g z| (keeps the thrust direction defined)
  thrust_accel_max: 34.0  # m/s^2, T_max / m (vehicle 36.98 N / 1 kg); enforced by all_limits
  roll_pitch_rate_max: 6.0      # rad/s, roll/pitch rate of the flat trajectory (enforced: all_limits)
  tilt_max_deg: 75.0      # deg, a + g z from world z (the controller's limit is 80): no inverted pulls
  drag_coefficient: 0.1   # 1/m, the vehicle's (config/vehicle/flightgoggles.yaml): thrust, tilt and body rate are
                          # those of a + c |v| v + g z (at 17 m/s the drag alone takes 29 of the 34 m/s^2)
  v_unseen: 8.0           # m/s, approach speed to a gate whose estimate is uncertain (the prior may be off by
                          # the perturbation bound; a slower drone tilts less, so its camera sees farther)
  unseen_std: 0.3         # m, "uncertain": perception's uncertainty above this (1.5 m before any view)
  camera_vfov_deg: 70.0   # deg, the camera's vertical field of view (config/vehicle/flightgoggles.yaml: fy 548.4 px, 768 px)
  unseen_view_margin_deg: 1.5 # deg: the approach to an uncertain gate is also capped where the drag's steady tilt,
                          # atan(c v^2 / g), is half the field of view minus this: 8.06 m/s here, so v_unseen binds.
                          # Faster, a gate at the drone's height is above the view (docs/planning.md)
time_allocation:
  method: thesis          # thesis (eqs 5.13-5.15) | min_time (planning/min_time.h)
  all_limits: true        # (1) also enforces thrust_accel_max, tilt_max_deg and roll_pitch_rate_max
  nominal_speed: 13.0     # v_m, m/s: T_i = alpha_i d_i / v_m
  alpha_growth: 1.1       # alpha_i of a violating piece grows by at least this per iteration
  max_iterations: 40
  tighten_passes: 4       # after the thesis allocation, 4 passes shortening each piece by 5 % (tighten_step) while
                          # every limit holds (the thesis only lengthens pieces); a piece into a gate not yet seen is
                          # left as it is (docs/results.md "Lap-time push")
  tighten_step: 0.95
  min_piece_duration: 0.2 # s
  samples_per_piece: 16
gates:
  approach_distance: 0.0     # m before and after each gate centre, along its normal (0: centre only)
  collision_radius: 0.15     # m, FlightGoggles collision sphere
  sequencer_margin: 0.3      # m, opening enlarged by this before a crossing counts
  min_waypoint_distance: 1.0 # m, leading waypoints nearer (or behind the drone) are dropped
  end_speed: 3.0             # m/s along the last gate's normal at the end of the long horizon
  exit_distance: 1.0         # m, exit point past a gate after which the race turns by more than
  exit_turn_deg: 60.0        # deg: the path leaves the frame straight before the turn (split-S, slalom)
  entry_distance: 1.0        # m, entry point before a gate the race turns into by more than
  entry_turn_deg: 75.0       # deg (the direction from the previous gate against its normal): the path crosses the
                             # frame straight after the turn, not curving through the frame's depth (docs/tracks.md)
  free_crossings: true       # a certain gate (uncertainty <= limits.unseen_std) is crossed where the long
                             # horizon's cost is least inside its opening (planning/crossings.h), not at its centre
  crossing_margin: 0.5       # m from the opening's edges, plus twice the gate's uncertainty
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
short_horizon:
  horizon: 1.0            # t_h, s
  max_deviation: 1.0      # m, start from the last short horizon while the drone is this close to it
  sample_interval: 0.1    # t_d, s
  merge_time: 0.3         # s, waypoints carry the start's offset from the long trajectory, fading to 0 over
                          # 0.3 s (0: the thesis, on it from the first waypoint; docs/results.md "No cliff")
  search_window: 0.3      # s, t_c search around the last t_c (6.3.2)
  search_step: 0.005      # s
  decimation: 1           # plan on every k-th odometry message
  path_rate: 10.0         # Hz, /drone_racing/short_horizon/path
