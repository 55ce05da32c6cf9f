# One log line of a node, as published on /rosout (field for field as in ROS 2 Jazzy).
# Severity levels.
byte DEBUG=10
byte INFO=20
byte WARN=30
byte ERROR=40
byte FATAL=50

# When the line was logged.
builtin_interfaces/Time stamp
# One of the levels above.
uint8 level
# The logger name: the node namespace and name joined by dots, e.g. robot.talker.
string name
# The message itself.
string msg
# Where it was logged: source file, function and line.
string file
string function
uint32 line
