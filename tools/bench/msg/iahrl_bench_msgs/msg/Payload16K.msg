# A plain benchmark sample of exactly 16384 bytes.
int64 sent_steady_ns     # CLOCK_MONOTONIC at publish
uint64 seq
uint8[16368] data
