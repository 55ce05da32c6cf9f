# All surrounding vehicles at one step; the first `count` entries are valid. Plain.
uint32 CAPACITY=64
StepStamp stamp
uint64 count
ObjectState[64] objects
