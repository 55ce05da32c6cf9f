# Position and orientation.
Point position
Quaternion orientation
