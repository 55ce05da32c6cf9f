# The m nearest relevant vehicles' predictions, nearest first; `count` slots are filled (valid or
# padding), the rest are zero. Plain.
uint32 CAPACITY=16
StepStamp stamp
uint64 count
PredictedTrajectory[16] objects
