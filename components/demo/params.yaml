# Reference parameters of the demo components (ROS 2 parameter-file format).
talker:
  ros__parameters:
    rate_hz: 10.0   # (0, 1000]: publications per second
    count: 0        # >= 0: stop after this many (0: forever)
    ping_reliability: reliable   # reliable | best_effort: the QoS of ~/ping
listener:
  ros__parameters:
    expect: 0       # >= 0: stop the container after this many pings (0: never)
    ping_reliability: reliable   # reliable | best_effort: the QoS of ~/ping
