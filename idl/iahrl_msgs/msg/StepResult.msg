# Outcome of one simulation step. Plain.
uint8 REASON_NONE=0
uint8 REASON_SUCCESS=1
uint8 REASON_COLLISION=2
uint8 REASON_TIMEOUT=3
uint8 REASON_OFF_ROUTE=4
uint8 REASON_ABORTED=5   # cut short by the bridge (a peer stopped answering): never a success
StepStamp stamp
float64 reward
float64 episode_return
uint32 episode_steps
bool done
uint8 reason
bool collision          # an overlap or a safe-distance violation this step
bool safe_distance_violation
