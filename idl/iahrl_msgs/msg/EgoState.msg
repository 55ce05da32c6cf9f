# The ego vehicle's state at one step (map frame, rear-axle reference point). Plain.
StepStamp stamp
int64 lane_index        # index into LaneMap.lanes, -1 when not on a lane
float64 x_m
float64 y_m
float64 yaw_rad         # heading, counter-clockwise from +x
float64 speed_mps
float64 accel_mps2
float64 yaw_rate_radps
float64 steer_rad       # front-wheel steering angle
float64 length_m
float64 width_m
float64 wheelbase_m
