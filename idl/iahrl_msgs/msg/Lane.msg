# One lane of the road network.
uint8 TURN_UNKNOWN=0
uint8 TURN_STRAIGHT=1
uint8 TURN_LEFT=2
uint8 TURN_PARTLEFT=3
uint8 TURN_RIGHT=4
uint8 TURN_PARTRIGHT=5
uint8 TURN_TURNAROUND=6
string id               # SUMO lane id
string edge_id
bool internal           # true for a lane inside a junction
float64 width_m
float64 speed_limit_mps
geometry_msgs/Point[] centerline
int64[] successors      # LaneMap indices of the lanes this one connects to
uint8[] successor_turns # how each connection turns (TURN_*), one per successor; empty: not known
