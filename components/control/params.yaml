# Reference parameters of control::PidController (ROS 2 parameter-file format).
controller:
  ros__parameters:
    speed:
      kp: 1.5               # >= 0: acceleration (m/s^2) per m/s of speed error
      ki: 0.3               # >= 0: per m of integrated speed error
      kd: 0.0               # >= 0
      integral_limit: 2.0   # >= 0: bound of the integrated error (m)
      integral_zone_mps: 0.5  # > 0: integrate only while |speed error| is below this
    lookahead_min_m: 3.0    # > 0: pure pursuit look-ahead at standstill
    lookahead_time_s: 0.6   # >= 0: look-ahead grows by this times the speed
    stop_speed_mps: 0.2     # a reference below this holds the vehicle with hold_brake
    hold_brake: 0.5         # [0, 1]
    step_s: 0.1             # the simulation step the commands are for
    vehicle:                # must match sim::SumoBridge's vehicle
      wheelbase_m: 2.7
      max_steer_rad: 0.6
      max_accel_mps2: 3.0
      max_brake_mps2: 6.0
