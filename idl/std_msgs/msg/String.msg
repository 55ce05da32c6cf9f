# A string, as in ROS 2 (the demo talker publishes it on /chatter).
string data
