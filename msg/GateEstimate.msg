# Current estimate of one race gate (world frame).
string name
geometry_msgs/Point center
geometry_msgs/Point[] corners       # 4 corners, nominal corner order
uint32 accepted                     # measurements accepted by the trust ball
uint32 rejected                     # measurements outside the trust ball or bad PnP
time last_update                    # stamp of the last accepted measurement (0 if none)
float64 uncertainty                 # m, how far the centre may still be off per axis (prior: initial_std)
