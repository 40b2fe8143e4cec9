# A tight slalom: 10 gates 4.5 m apart, yawed alternately +50 and -50 deg (the flight direction turns by
# 100 deg between consecutive gates), offset 1.2 m left and right, heights 2-3 m.
course:
  name: slalom
  laps: 1
  timeout: 120.0
  gate_width: 0.3
  start: {position: [-6.0, 0.0, 1.5], yaw_deg: 0}
  order: [S1, S2, S3, S4, S5, S6, S7, S8, S9, S10]
  gates:
    S1: {center: [0.0, 1.2, 2.0], yaw_deg: -50, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S2: {center: [4.5, -1.2, 3.0], yaw_deg: 50, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S3: {center: [9.0, 1.2, 2.0], yaw_deg: -50, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S4: {center: [13.5, -1.2, 3.0], yaw_deg: 50, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S5: {center: [18.0, 1.2, 2.0], yaw_deg: -50, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S6: {center: [22.5, -1.2, 3.0], yaw_deg: 50, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S7: {center: [27.0, 1.2, 2.0], yaw_deg: -50, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S8: {center: [31.5, -1.2, 3.0], yaw_deg: 50, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S9: {center: [36.0, 1.2, 2.0], yaw_deg: -50, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S10: {center: [40.5, -1.2, 3.0], yaw_deg: 50, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
