# Reference parameters of skeleton::EgoSpeedLimit (ROS 2 parameter-file format).
skeleton:
  ros__parameters:
    limit_mps: 13.89   # (0, 100]: speeds above this are clamped on ~/output/ego
