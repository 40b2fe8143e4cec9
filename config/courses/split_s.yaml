# A 3-D course of 7 gates with a split-S: gate UP (7 m up) is stacked above gate DOWN (2.5 m) and the two
# are flown through in opposite directions, the drone diving and turning back between them.
course:
  name: split_s
  laps: 1
  timeout: 120.0
  gate_width: 0.3
  start: {position: [0.0, 0.0, 1.5], yaw_deg: 0}
  order: [G1, G2, UP, DOWN, G5, G6, G7]
  gates:
    G1:   {center: [8.0, 0.0, 2.0], yaw_deg: 0, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    G2:   {center: [17.0, 3.0, 4.5], yaw_deg: 20, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    UP:   {center: [27.0, 4.0, 7.0], yaw_deg: 0, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    DOWN: {center: [27.0, 4.0, 2.5], yaw_deg: 180, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    G5:   {center: [15.0, -4.0, 3.0], yaw_deg: 200, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    G6:   {center: [5.0, -8.0, 5.0], yaw_deg: 180, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
    G7:   {center: [-6.0, -2.0, 2.5], yaw_deg: 120, size: [1.8, 1.8], perturbation_bound: [1.0, 1.0, 5.0]}
