# The road network of the episode that starts at `stamp` (transient local).
StepStamp stamp
Lane[] lanes
