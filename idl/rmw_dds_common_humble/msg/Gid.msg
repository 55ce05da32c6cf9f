# Global id of a DDS entity (ROS 2 Humble: 24 bytes, GUID + 8 zero bytes).
char[24] data
