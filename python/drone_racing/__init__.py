"""drone_racing in Python: drone_racing.core (the C++ core: courses, simulator, racer), drone_racing.racing
(race() as batch_racer flies it), drone_racing.envs (the Gymnasium environment DroneRacing-v0) and
drone_racing.msg (the ROS messages). See docs/python.md."""
