# One surrounding vehicle (map frame, centre of the footprint). Plain.
uint32 MAX_NEXT_LANES=8
uint64 TURN_SIGNAL_NONE=0
uint64 TURN_SIGNAL_LEFT=1
uint64 TURN_SIGNAL_RIGHT=2
uint64 TURN_SIGNAL_BOTH=3    # the hazard lights
uint64 id               # numeric id, stable within an episode
int64 lane_index        # index into LaneMap.lanes, -1 when not on a lane
float64 lane_s_m        # distance along that lane
float64 x_m
float64 y_m
float64 yaw_rad
float64 speed_mps
float64 accel_mps2
float64 length_m
float64 width_m
# The lanes its route takes after lane_index, in order (internal lanes included): the first
# next_lane_count of next_lanes (0: its route is unknown).
uint64 next_lane_count
int64[8] next_lanes
# Its turn indicators, as observed: TURN_SIGNAL_* (64 bits: a plain type has no padding).
uint64 turn_signal
