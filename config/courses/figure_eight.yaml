# A figure-eight of 6 gates, flown twice: every gate is passed twice (course-file example with laps).
# The two loops (radius ~8 m) cross at the origin at different times; no gate stands at the crossing.
# yaw_deg is the heading of the flight direction through a gate (0 = +x, 90 = +y).
course:
  name: figure_eight
  laps: 2
  timeout: 120.0
  gate_width: 0.3
  start: {position: [-5.0, -5.0, 2.0], yaw_deg: 45}
  order: [RT, RE, RB, LT, LE, LB]
  gates:
    RT: {center: [12.0, 8.0, 3.0], yaw_deg: 0, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    RE: {center: [20.0, 0.0, 4.0], yaw_deg: -90, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    RB: {center: [12.0, -8.0, 3.0], yaw_deg: 180, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    LT: {center: [-12.0, 8.0, 2.5], yaw_deg: 180, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    LE: {center: [-20.0, 0.0, 3.5], yaw_deg: -90, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    LB: {center: [-12.0, -8.0, 2.5], yaw_deg: 0, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
