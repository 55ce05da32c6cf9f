# A plain benchmark sample of exactly 262144 bytes.
int64 sent_steady_ns     # CLOCK_MONOTONIC at publish
uint64 seq
uint8[262128] data
