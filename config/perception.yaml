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
  filter: reprojection          # reprojection (beyond the thesis, default: a per-gate EKF on the markers' pixels) |
                                # kalman (PnP, then a gain from distance) | moving_average (PnP, the thesis's filter).
                                # The trust ball and the PnP checks above act on kalman and moving_average only
  initial_std: 1.5              # m, kalman and reprojection: prior around the nominal centre (perturbations up to 2.5 m)
  sigma_min: 0.02               # m, kalman: measurement noise sigma(d) = sigma_min + sigma_per_m2 d^2
  sigma_per_m2: 0.001           # 1/m, from the PnP error at 1 px noise: 0.018 m at 5 m, 0.30 m at 20 m
  # reprojection: state = the gate's centre offset and rotation (about world x, y, z) from nominal, the vehicle
  # pose the odometry's (with its covariance); every view of >= min_markers markers corrects it by their pixel residuals (iterated
  # EKF). A view whose residuals fail the chi2 test (p = 0.001; then each leave-one-out subset) is rejected:
  # that test replaces the trust ball, so a gate metres off its nominal place is still found.
  pixel_noise: estimated        # estimated: the beacons' own noise per coordinate is estimated from the frames (the
                                # residual of each 4-marker view's 6-dof fit, median of the last 256 views; never below
                                # float32 rounding), from a prior of pixel_std | fixed: pixel_std always.
                                # The pose's error is the odometry's pose covariance, added per view
  pixel_std: 1.5                # px, the prior (fixed: the noise)
  partial_view_pixel_std: 0.1   # px, the least noise a view of 2 or 3 markers counts with: such a view leaves a direction
                                # of the gate's pose unseen, whose linearisation drifts as the estimate moves; with
                                # near-exact pixels the drift poses as information (AlphaPilot seed 3, 0 px: Gate15, seen
                                # by 2 markers, 3 cm off with a std of 1 mm). 0.1: seeds 0:49, 0 px, NEES/dof 1.1
  pixel_noise_prior_views: 2    # the prior's weight, in views (log scale; the log of a median of n views has variance 2.1/n).
                                # 0.25 (the prior within a factor 20 in variance) lost races at 1 px + 10 %: a gate seen
                                # first while the estimate rested on one or two views was made sure and wrong
  pose_error_frames: 15         # frames over which the odometry's pose error stays alike: each view's pose term
                                # counts 15 times, so alike views do not average it down. From the gate NEES with
                                # the EKF (batch_racer --estimator ekf, seeds 0:199, 0-2 px): 0.67-0.90 per dof at
                                # 15; 0.36-0.57 at 30, the attitude error's 1/e time (docs/results.md "Consistent
                                # uncertainty")
  initial_yaw_std_deg: 5.0      # deg, prior of the gate's turn about world z
  initial_tilt_std_deg: 2.0     # deg, about the horizontal axes (upright gates; course files may tilt them)
  min_markers: 2                # a gate seen with fewer markers is skipped (one marker cannot be told from a mislabel)
  reset_after_rejections: 10    # views of >= 3 markers rejected in a row: the prior covariance comes back
