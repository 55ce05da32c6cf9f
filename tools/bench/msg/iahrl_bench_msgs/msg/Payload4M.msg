# A plain benchmark sample of exactly 4194304 bytes.
int64 sent_steady_ns     # CLOCK_MONOTONIC at publish
uint64 seq
uint8[4194288] data
