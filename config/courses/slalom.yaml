# A tight slalom: 10 gates 5 m apart in a row, yawed alternately +45 and -45 deg, so the flight direction
# turns by 90 deg between consecutive gates (the path zig-zags 2.5 m to either side between them).
course:
  name: slalom
  laps: 1
  timeout: 120.0
  gate_width: 0.3
  start: {position: [-6.0, -3.0, 1.5], yaw_deg: 30}
  order: [S1, S2, S3, S4, S5, S6, S7, S8, S9, S10]
  gates:
    S1: {center: [0.0, 0.0, 2.2], yaw_deg: 45, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S2: {center: [5.0, 0.0, 2.8], yaw_deg: -45, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S3: {center: [10.0, 0.0, 2.2], yaw_deg: 45, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S4: {center: [15.0, 0.0, 2.8], yaw_deg: -45, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S5: {center: [20.0, 0.0, 2.2], yaw_deg: 45, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S6: {center: [25.0, 0.0, 2.8], yaw_deg: -45, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S7: {center: [30.0, 0.0, 2.2], yaw_deg: 45, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S8: {center: [35.0, 0.0, 2.8], yaw_deg: -45, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S9: {center: [40.0, 0.0, 2.2], yaw_deg: 45, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
    S10: {center: [45.0, 0.0, 2.8], yaw_deg: -45, size: [1.6, 1.6], perturbation_bound: [0.5, 0.5, 5.0]}
