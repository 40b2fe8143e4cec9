# Perception for the withdrawn original 2019-02 draws (larger bounds): the Kalman filter (the default before issue 14)
# with a 6 m trust ball. The default reprojection filter (config/perception.yaml) needs no ball: it flies them 25/25.
# Gate perception (src/core/perception/gate_perception.h), thesis sec. 6.2.
gate_perception:
  trust_ball_radius: 6.0        # m: the withdrawn 2019-02 draws move Gate23 by up to 5 m (bound [5, 5, 5])
  moving_average_alpha: 0.9     # g = alpha g_prev + (1 - alpha) g_new
  max_reprojection_error: 3.0   # px, RMS over 4 markers (1 px pixel noise gives about 0.7 px)
  min_depth: 0.3                # m, every marker of a solution must be this far in front of the camera
  max_tilt_deg: 15.0            # deg, gates stand upright: a solution tilted more is rejected
  use_three_markers: true       # 3 markers: P3P, the solution closest to the prior is kept (false: skip)
  max_prior_angle_deg: 15.0     # deg, a solution turned more than this from the current estimate is
                                # rejected (perturbations turn a gate by at most 5 deg); among the
                                # PnP solutions (IPPE: 2, P3P: up to 4) the one closest to it is kept
  refine: true                  # refine IPPE's solutions by Levenberg-Marquardt on the reprojection error
  filter: kalman                # kalman (beyond the thesis: gain from distance; halves the error at the gate pass) | moving_average (thesis)
  initial_std: 1.5              # m, kalman: prior around the nominal centre (perturbations up to 2.5 m)
  sigma_min: 0.02               # m, kalman: measurement noise sigma(d) = sigma_min + sigma_per_m2 d^2
  sigma_per_m2: 0.001           # 1/m, from the PnP error at 1 px noise: 0.018 m at 5 m, 0.30 m at 20 m
