# Reference parameters of the demo components (ROS 2 parameter-file format).
talker:
  ros__parameters:
    rate_hz: 10.0   # (0, 1000]: publications per second
    count: 0        # >= 0: stop after this many (0: forever)
listener:
  ros__parameters:
    expect: 0       # >= 0: stop the container after this many pings (0: never)
