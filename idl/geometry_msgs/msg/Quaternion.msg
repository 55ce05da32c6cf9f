# An orientation as a unit quaternion; the default is the identity.
float64 x 0
float64 y 0
float64 z 0
float64 w 1
