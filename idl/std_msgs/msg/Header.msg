# Stamp and coordinate frame of the data that follows.
builtin_interfaces/Time stamp
string frame_id
