# FlightGoggles v2 vehicle as flown in the AlphaPilot 2019 qualifier.
# Every number is from FlightGoggles' own drone.yaml (../shared/alphapilot/drone.yaml) and its
# README unless marked otherwise. Units in the comments. Loaded by dynamics/vehicle_params.
vehicle:
  mass: 1.0                    # kg
  inertia: [0.0049, 0.0049, 0.0049]   # kg m^2, diagonal
  moment_arm: 0.08             # m, lever of each rotor on roll and on pitch (as FlightGoggles uses it)
  motor_time_constant: 0.02    # s, first-order rotor speed response
  thrust_coefficient: 1.91e-6  # N / (rad/s)^2
  torque_coefficient: 2.6e-7   # N m / (rad/s)^2
  max_prop_speed: 2200.0       # rad/s
  drag_coefficient: 0.1        # 1/m: a_drag = -c |v| v
  angular_process_noise: 0.00025   # (rad/s)^2 per s: variance per second, scaled by 1/dt per step
  linear_process_noise: 0.0005     # (m/s)^2 per s
  min_arming_thrust: 9.9       # N, first command at or above this arms the vehicle
  reset_timeout: 0.1           # s, arming is possible only this long after a reset
  gravity: 9.81                # m/s^2
  collider_radius: 0.15        # m, collision sphere at the centre of mass
  rate_input_max: 30.0  # rad/s per axis, ours (FlightGoggles has none): the bridge clamps commands here

integration:
  dt: 0.00104166666666666667   # s, 1/960
  method: euler                # euler (as FlightGoggles) | rk4
  process_noise: true          # FlightGoggles adds it; tests switch it off

lpf:                           # 2nd-order gyro low-pass filter (30 Hz, damping 0.707)
  gain_p: 35530.5758439217     # 1/s^2  (omega_n^2)
  gain_q: 266.572976289502     # 1/s    (2 zeta omega_n)

rate_pid:                      # per axis roll, pitch, yaw: angular-acceleration command
  kp: [9.0, 9.0, 9.0]          # 1/s
  ki: [3.0, 3.0, 3.0]          # 1/s^2
  kd: [0.3, 0.3, 0.3]          # -
  integral_bound: [1000.0, 1000.0, 1000.0]   # rad

imu:
  accelerometer_variance: 0.005   # (m/s^2)^2
  gyroscope_variance: 0.003       # (rad/s)^2
  rate: 960.0                     # Hz (one sample per integration step)

rangefinder:
  variance: 0.009              # m^2
  max_range: 20.0              # m
  rate: 60.0                   # Hz

camera:
  width: 1024                  # px
  height: 768                  # px
  fx: 548.4088134765625        # px (70 deg vertical field of view)
  fy: 548.4088134765625        # px
  cx: 512.0                    # px
  cy: 384.0                    # px
  rate: 60.0                   # Hz
  # uav/imu -> uav/camera/left: (0 0 0), yaw -pi/2, pitch 0, roll -pi/2 (optical frame)
  pixel_noise_std: 0.0         # px, 0 = noise-free as FlightGoggles
  dropout_probability: 0.0     # each marker is dropped with this probability
  mislabel_probability: 0.0    # each marker gets a wrong gate ID with this probability
  latency: 0.01666666666666666667  # s, render to arrival (frames are stamped with the render time): one
                               # frame, FlightGoggles' render round trip (a multiple of dt: 16 steps)
