# Gate perception (src/core/perception/gate_perception.h), thesis sec. 6.2.
gate_perception:
  trust_ball_radius: 5.0        # m, a measurement farther than this from the current estimate is rejected
  moving_average_alpha: 0.9     # g = alpha g_prev + (1 - alpha) g_new
  max_reprojection_error: 3.0   # px, RMS over 4 markers (1 px pixel noise gives about 0.7 px)
  min_depth: 0.3                # m, every marker of a solution must be this far in front of the camera
  max_tilt_deg: 15.0            # deg, gates stand upright: a solution tilted more is rejected
  use_three_markers: true       # 3 markers: P3P, the solution closest to the prior is kept (false: skip)
  max_prior_angle_deg: 15.0     # deg, a solution turned more than this from the current estimate is
                                # rejected (perturbations turn a gate by at most 5 deg); among the
                                # PnP solutions (IPPE: 2, P3P: up to 4) the one closest to it is kept
  refine: true                  # refine IPPE's solutions by Levenberg-Marquardt on the reprojection error
