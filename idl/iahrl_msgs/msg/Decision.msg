# The high-level choice and what led to it. Plain.
uint32 MAX_ACTIONS=4
uint32 MAX_VEHICLES=16
StepStamp stamp
uint64 high_level_step  # index of the decision (one every H simulation steps)
uint64 action_count
uint64 chosen           # index of the chosen behaviour
float64[4] probabilities
uint64 vehicle_count
float64[64] attention   # row-major [action][vehicle]: attention of behaviour i on vehicle j
Behavior behavior       # the chosen behaviour, for the controller
