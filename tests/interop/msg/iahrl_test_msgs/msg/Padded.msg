# Deliberately padded (tests only): fastddsgen calls it plain, but its C++ layout differs from
# XCDR1 after `inner`, so loaned samples put wrong bytes on the wire.
PaddedInner inner
uint8 tag
float64 value
uint32 count
