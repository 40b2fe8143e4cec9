# Two gates straight ahead (test/integration/clean_ends.test): a race that completes in 1.6 s, so each way of
# ending a launch is tried in seconds.
course:
  name: two_gates
  laps: 1
  timeout: 30.0
  start: {position: [0.0, 0.0, 1.5], yaw_deg: 0}
  order: [A, B]
  gates:
    A: {center: [6.0, 0.0, 2.0], yaw_deg: 0, size: [1.6, 1.6]}
    B: {center: [12.0, 0.0, 2.0], yaw_deg: 0, size: [1.6, 1.6]}
