# The AlphaPilot 2019 final course (the default): FlightGoggles' own challenge and nominal gate files,
# read unchanged from the AlphaPilot data folder (--data / alphapilot_data:=, $DR_ALPHAPILOT_DATA or
# ../shared/alphapilot; they are never copied here). 11 gates, one lap, gates perturbed by up to
# 2.5 m / 5 deg about their pivots (FlightGoggles' perturbation model).
course:
  flightgoggles: {challenge: challenge_final.yaml, nominal: nominal_gate_locations.yaml}
  laps: 1
