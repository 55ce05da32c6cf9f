talker:
  ros__parameters:
    count: 3
  parameters:
    rate_hz: 5.0
