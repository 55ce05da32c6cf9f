# A pose with a stamp and a frame.
std_msgs/Header header
Pose pose
