# A sequence number and a send time: the demo talker's message, and liveness checks. Plain.
StepStamp stamp
uint64 seq
int64 sent_steady_ns    # sender's CLOCK_MONOTONIC at publish, for latency measurements
