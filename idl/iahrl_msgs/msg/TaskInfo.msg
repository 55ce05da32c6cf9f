# The task of the episode that starts at `stamp` (transient local).
StepStamp stamp
string task             # three_way | four_way | five_way | roundabout | lane_change
uint64 seed
uint32 action_count     # number of high-level actions n
float64 target_speed_mps
geometry_msgs/Pose start
geometry_msgs/Pose goal
float64 goal_radius_m
string[] route_edges    # SUMO edge ids of the ego route
int64[] route_lanes     # LaneMap lane indices along the route
int64 target_lane       # lane change: LaneMap index of the target lane, else -1
