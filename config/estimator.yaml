# State estimator (src/core/estimation/state_estimator.h). The IMU's white noise and gravity come
# from config/vehicle/flightgoggles.yaml; only the estimator's own choices are here.
state_estimator:
  mode: pose_differencing        # pose_differencing (thesis: ground-truth pose) | ekf (IMU + noisy pose)
                                 # | vio (IMU + IR beacons + rangefinder, gates estimated jointly; no ground truth)
  stale_timeout: 0.1             # s, no pose or no IMU for this long (ekf from its start pose: the IMU alone for
                                 # this long): state() false, node stops publishing

  pose_differencing:
    # alpha-beta filter on the position (velocity = filtered change of the pose). Benedict-Bordner
    # gains beta = alpha^2 / (2 - alpha): no lag at constant velocity (a first-order low-pass on the
    # differenced pose lags by its time constant), smooths stamp jitter and duplicated poses.
    alpha: 0.5
    beta: 0.1667
    max_pose_gap: 0.05           # s, a larger gap restarts the filter (velocity 0)
    # Covariance reported on /drone_racing/odometry (per-axis std). The pose is the ground truth's, passed on as it
    # comes: its error is none (the alpha-beta filter's own position, which lags by 2.5e-5 m RMS, is not reported).
    position_std: 0.0            # m
    attitude_std_deg: 0.0        # deg
    velocity_std: 0.02           # m/s (measured: see perception_readme, mode-1 velocity error)
    rate_std: 0.055              # rad/s (gyro white noise, sqrt 0.003)

  ekf:
    # Velocity change the accelerometer does not see, (m/s)^2/s. 0 for FlightGoggles: its linear process
    # noise is part of the specific force the accelerometer reads (variance 0.48 (m/s^2)^2 at 960 Hz), so
    # integrating the reading follows the velocity up to the sensor's own 0.005 (m/s^2)^2 white noise.
    velocity_process_noise: 0.0
    accel_bias_walk: 1.0e-6      # (m/s^2)^2/s (FlightGoggles' IMU has no bias; keep it small)
    gyro_bias_walk: 1.0e-8       # (rad/s)^2/s
    init_velocity_std: 0.5       # m/s at initialisation (vehicle at rest before arming)
    init_accel_bias_std: 0.05    # m/s^2
    init_gyro_bias_std: 0.01     # rad/s
    start_position_std: 0.01     # m: the drone rests at the course's start pose (init_pose) until its IMU starts,
    start_attitude_std_deg: 0.2  # deg; the filter starts there, not at the first noisy pose (5 cm, 1 deg)
    buffer_duration: 0.25        # s, IMU history kept to apply delayed poses in the past
    max_imu_dt: 0.05             # s, a larger IMU gap is not integrated
    compensate_latency: true     # false: apply each pose to the newest state (ignores the delay)
    pose_position_std: 0.05      # m, if /uav/sensors/pose carries no covariance
    pose_attitude_std_deg: 1.0   # deg

  vio:
    # Error-state EKF over the drone and the perturbed gates' offsets (dx, dy, dz, yaw), src/core/estimation/vio_ekf.h.
    # IMU white noise, gravity and the rangefinder's variance and range come from the vehicle yaml.
    velocity_process_noise: 0.0  # (m/s)^2/s, as ekf (FlightGoggles' process noise is in the accelerometer reading)
    accel_bias_walk: 1.0e-6      # (m/s^2)^2/s
    gyro_bias_walk: 1.0e-8       # (rad/s)^2/s
    init_position_std: 0.02      # m, the known start pose
    init_attitude_std_deg: 0.5   # deg
    init_velocity_std: 0.01      # m/s, at rest
    init_accel_bias_std: 0.05    # m/s^2
    init_gyro_bias_std: 0.01     # rad/s
    gate_prior_scale: 0.577      # gate offset prior std = this x the perturbation bound (uniform draw: 1/sqrt(3))
    pixel_noise: estimated       # estimated: the beacons' noise per coordinate from the frames (as perception's,
                                 # config/perception.yaml), from a prior of pixel_std, plus model_pixel_std | fixed:
                                 # pixel_std always
    pixel_std: 1.0               # px per coordinate: the prior (fixed: the noise)
    pixel_noise_prior_views: 2   # the prior's weight, in views (log scale)
    model_pixel_std: 0.18        # px, added in quadrature to the estimate: the filter's own model errors (IMU
                                 # integration, timing) are not the beacons'; without it a noise-free camera makes
                                 # the filter sure and wrong (docs/results.md "Consistent uncertainty"); 0.18: the
                                 # largest that puts a noise-free camera's gate NEES/dof in 0.5-2 (seeds 0:199)
    min_marker_depth: 0.2        # m
    chi2_scale: 1.0              # a gate's markers are rejected above chi2_scale x chi2(2k dof, p = 0.001)
    range_max_tilt_deg: 45.0     # deg, the rangefinder is used only this close to vertical
    range_gate_chi2: 10.83       # chi2(1 dof, p = 0.001): a ray on a gate bar is rejected
    buffer_duration: 0.1         # s, IMU steps kept to apply the beacon frames (rendered 1/60 s earlier)
    divergence_frames: 30        # frames in a row with every visible gate rejected: diverged (fail-safe hover)
    gate_reset_frames: 10        # a perturbed gate rejected 10 frames in a row gets its prior covariance back
    gate_refit_radius: 6.0       # m: and, seen with four markers, its offset fitted to that view if within this of
                                 # nominal (a gate drawn beyond its bound never passes the test from its prior);
                                 # perception's trust ball (config/perception.yaml); 0: never
    max_position_std: 3.0        # m, position std above this: diverged

# The noisy, delayed pose sensor the simulator runs for mode ekf (src/core/sim/pose_sensor.h).
pose_sensor:
  rate: 100.0                    # Hz
  position_std: 0.05             # m, per axis
  attitude_std_deg: 1.0          # deg, per axis (body rotation vector)
  latency: 0.02                  # s, delivery delay; stamps are the sample times
