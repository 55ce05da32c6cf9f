# Deliberately padded: C++ pads this struct to 16 bytes, XCDR1 packs it into 9.
float64 a
uint8 b
