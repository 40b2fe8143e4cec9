# Profile thesis_normal: the thesis's "normal speed" (v_max 12, a_max 15, v_m 8, approach points 1.0 m, the thesis
# time allocation). Figures: docs/results.md.
#
# Trajectory generation (thesis ch. 5 and 6.3). Units: m, s, rad.
limits:
  v_max: 12.0             # m/s, sampled |v| of every trajectory
  a_max: 15.0             # m/s^2, sampled |a|
  thrust_accel_min: 1.0   # m/s^2, T_min / m, |a + g z| (keeps the thrust direction defined)
  thrust_accel_max: 30.0  # m/s^2, T_max / m (vehicle: 36.98 N / 1.0 kg, ~20 % reserve for control)
  roll_pitch_rate_max: 6.0      # rad/s, roll/pitch rate of the flat trajectory
time_allocation:
  method: thesis          # thesis (eqs 5.13-5.15) | min_time (planning/min_time.h)
  nominal_speed: 8.0      # v_m, m/s: T_i = alpha_i d_i / v_m
  alpha_growth: 1.1       # alpha_i of a violating piece grows by at least this per iteration
  max_iterations: 40
  min_piece_duration: 0.2 # s
  samples_per_piece: 16
gates:
  approach_distance: 1.0     # m before and after each gate centre, along its normal (0: centre only)
  collision_radius: 0.15     # m, FlightGoggles collision sphere
  sequencer_margin: 0.3      # m, opening enlarged by this before a crossing counts
  min_waypoint_distance: 0.5 # m, leading waypoints nearer (or behind the drone) are dropped
  end_speed: 3.0             # m/s along the last gate's normal at the end of the long horizon
yaw:
  yaw_rate_max: 3.0       # rad/s
  min_speed: 0.5          # m/s horizontal; slower: keep the last yaw
  sample_dt: 0.02         # s
long_horizon:
  rate: 60.0              # Hz, re-solve timer (also re-solved on every gate update)
  max_deviation: 1.0      # m, re-solve from the previous plan while the drone is this close to it, else from the drone
short_horizon:
  horizon: 1.0            # t_h, s
  max_deviation: 1.0      # m, start from the last short horizon while the drone is this close to it
  sample_interval: 0.1    # t_d, s
  search_window: 0.3      # s, t_c search around the last t_c (6.3.2)
  search_step: 0.005      # s
  decimation: 1           # plan on every k-th odometry message
  path_rate: 10.0         # Hz, /drone_racing/short_horizon/path
