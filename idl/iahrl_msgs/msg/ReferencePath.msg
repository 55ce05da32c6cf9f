# A curvature-continuous reference path resampled by arc length. Plain.
uint64 STATUS_OK=0
uint64 STATUS_NO_SOLUTION=1
uint64 STATUS_INVALID_START=2
uint64 STATUS_INVALID_GOAL=3
uint64 STATUS_EMPTY_MAP=4
uint32 CAPACITY=512
StepStamp stamp
uint64 status
uint64 point_count
float64 spacing_m
float64[512] s_m
float64[512] x_m
float64[512] y_m
float64[512] yaw_rad
float64[512] curvature_1pm
