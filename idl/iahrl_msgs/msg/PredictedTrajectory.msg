# A surrounding vehicle's predicted trajectory zeta^i: point_count points dt_s apart, the first at
# the current step. Plain.
uint32 MAX_POINTS=32
uint64 object_id
uint64 valid            # 1 when this slot holds a vehicle, 0 for a padding slot (masked out)
uint64 point_count
float64 dt_s
float64 length_m
float64 width_m
float64[32] x_m
float64[32] y_m
float64[32] yaw_rad
float64[32] speed_mps
