# A plain benchmark sample of exactly 1048576 bytes.
int64 sent_steady_ns     # CLOCK_MONOTONIC at publish
uint64 seq
uint8[1048560] data
