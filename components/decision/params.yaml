# Reference parameters of decision::RandomPolicy (ROS 2 parameter-file format).
decision:
  ros__parameters:
    mode: h_random        # random (every step) | h_random (every horizon_steps)
    horizon_steps: 30     # H
    seed: 0
