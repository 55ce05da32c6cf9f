# One imagined ego behaviour for one high-level action. Plain.
# imagined_*: the trajectory zeta^ego sampled at K+1 points for the decision network.
# x_m..curvature_1pm: the full-rate trajectory for the controller.
uint32 MAX_IMAGINED_POINTS=32
uint32 MAX_TRAJECTORY_POINTS=80
uint64 action           # the high-level action index this behaviour realises
uint64 feasible         # 1: cheapest valid candidate; 0: no valid candidate, emergency stop
uint64 candidates_checked
float64 cost
uint64 imagined_count
float64 imagined_dt_s
float64[32] imagined_x_m
float64[32] imagined_y_m
float64[32] imagined_yaw_rad
float64[32] imagined_speed_mps
uint64 point_count
float64 dt_s
float64[80] x_m
float64[80] y_m
float64[80] yaw_rad
float64[80] speed_mps
float64[80] accel_mps2
float64[80] curvature_1pm
