# A sequence of poses for a robot to follow.
std_msgs/Header header
geometry_msgs/PoseStamped[] poses
