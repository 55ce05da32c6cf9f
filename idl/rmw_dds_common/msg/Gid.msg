# Global id of a DDS entity (ROS 2 Iron and later: 16 bytes, GUID prefix + entity id).
char[16] data
