# Piecewise polynomial in x, y, z (and yaw), world frame.
# Segment i starts at t0 + sum(durations[0..i-1]); its local time runs from 0 to durations[i].
# coefficients: for each segment, for each of the 4 dimensions (x, y, z, yaw),
# (order + 1) coefficients c_0..c_order of p(s) = sum c_k s^k: segment-major, then dimension, then k.
Header header                       # stamp = t0, the trajectory's start time
uint32 order                        # polynomial degree
float64[] durations
float64[] coefficients
uint32 gate_index                   # index in the race list of the first gate this trajectory flies to
