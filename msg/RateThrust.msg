# FlightGoggles' rate + thrust command (field layout of mav_msgs/RateThrust).
# angular_rates: body rates in rad/s (x forward, y left, z up).
# thrust: collective thrust in N; only z is used.
Header header
geometry_msgs/Vector3 angular_rates
geometry_msgs/Vector3 thrust
