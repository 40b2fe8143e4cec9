# One IR beacon seen by the camera (FlightGoggles' layout).
# landmarkID: gate name, e.g. "Gate10"; markerID: "1".."4" (corner index + 1).
# x, y: pixel coordinates, origin top-left; z: 0.
std_msgs/String landmarkID
std_msgs/String markerID
float32 x
float32 y
float32 z
