# One lane of the road network.
string id               # SUMO lane id
string edge_id
bool internal           # true for a lane inside a junction
float64 width_m
float64 speed_limit_mps
geometry_msgs/Point[] centerline
int64[] successors      # LaneMap indices of the lanes this one connects to
