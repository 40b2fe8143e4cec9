# Controller gains (thesis chapter 4). Loaded by control/ (makeController, ControlLimits).
# Vehicle constants (mass, gravity, max thrust 4 kT wmax^2, drag) come from
# config/vehicle/flightgoggles.yaml, not from here.
# Gains per world axis x, y, z (position loop) or body axis x, y, z (attitude loop).

limits:
  min_thrust: 1.0              # N, floor: keeps the rotors turning so the rate loop keeps authority
  max_thrust_fraction: 0.97    # of the vehicle's 4 kT wmax^2 = 36.98 N (margin for the torques)
  max_tilt_deg: 80.0           # deg, thrust axis from world z (15 m/s on R = 10 m needs ~73 deg)
  rate_command_max: [10.0, 10.0, 6.0] # rad/s, body roll, pitch, yaw rate commands
  arm_duration: 0.2            # s after the first state: thrust at least the vehicle's arming thrust (FlightGoggles
                               # arms on the first command >= 9.9 N, above the hover thrust); 0: off

failsafe:                      # the controller's watchdog: what to fly when an input falls silent
  timeout: 0.05                # s: a state or reference older than this fails safe
  hover_time: 1.0              # s of level hover before the descent
  descent_speed: 0.5           # m/s
  land_height: 0.2             # m, where the descent ends
  level_gain: 5.0              # 1/s, body rate per rad of tilt while flying blind (no state: dead reckoning)
  vertical_gain: 2.0           # 1/s, vertical acceleration per m/s of vertical-speed error (blind)

small_angle:                   # thesis 4.16-4.21, 4.35-4.37 (same gains as geometric: compare the laws)
  kp: [20.0, 20.0, 20.0]       # 1/s^2, position error -> commanded acceleration
  kd: [8.0, 8.0, 8.0]          # 1/s, velocity error -> commanded acceleration
  k_attitude: [15.0, 15.0, 2.0]  # 1/s, roll, pitch, yaw angle error -> body rate
  max_tilt_deg: 35.0           # deg, limit of |(phi_des, theta_des)|: the linear model's range
  feedforward: true            # Euler-rate feed-forward from the reference jerk and yaw rate
  drag_feedforward: true       # + c |v_T| v_T (simulator drag) in the commanded acceleration
  inner_loop_boost: 4.0        # -, rate command omega_c + (b - 1)(omega_c - omega); 1 = off

geometric:                     # Mellinger & Kumar; thesis 4.26-4.32, 4.38
  kp: [20.0, 20.0, 20.0]       # 1/s^2, position error -> desired acceleration
  kv: [8.0, 8.0, 8.0]          # 1/s, velocity error -> desired acceleration
  k_r: [15.0, 15.0, 2.0]       # 1/s, attitude error e_R (vee map) -> body rate
  feedforward: true            # omega_T from differential flatness (thesis 3.2)
  drag_feedforward: true       # + m c |v_T| v_T in F_des (and its rate in the jerk): the sim's drag is known
  inner_loop_boost: 4.0        # -, rate command omega_c + (b - 1)(omega_c - omega); 1 = off
