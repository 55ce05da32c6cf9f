# Reference parameters of imagination::FrenetImagination (ROS 2 parameter-file format); all optional.
imagination:
  ros__parameters:
    cost:                    # C = k_lat C_lat + k_lon C_lon; C_x = k_j J_x + k_t T + k_p (end - target)^2
      k_j: 0.1
      k_t: 0.1
      k_p: 1.0
      k_lat: 1.0
      k_lon: 1.0
    grid:                    # the end states
      t_min_s: 2.0           # manoeuvre durations t_min..t_max every t_step (9)
      t_max_s: 6.0
      t_step_s: 0.5
      d_samples: 2           # lateral end offsets: target +- d_samples * d_step (5)
      d_step_m: 0.25
      v_step_mps: 0.5        # velocity keeping: every v_step in the action's speed band (half in the slow band)
      s_samples: 4           # following: the target station and s_samples * s_step short of it
      s_step_m: 1.0
      stop_samples: 12       # stopping: the stop line and stop_samples * stop_step short of it
      stop_step_m: 0.5
    speed_split_mps: 1.389   # 5 km/h: go / keep fast above, yield / keep slow below
    d0_m: 3.0                # following distance D0 + tau * v_lead
    tau_s: 2.5
    stop_margin_m: 1.0       # the stop line lies this far before the junction's first internal lane
    limits:
      max_speed_mps: 16.7
      max_accel_mps2: 3.0
      max_decel_mps2: 6.0
      max_curvature_1pm: 0.25
    collision_margin_m: 0.6  # the footprint grown by this on every side must not touch a prediction
    collision_margin_growth_mps: 0.0  # ... and by this much more per second ahead
    stitch_distance_m: 0.5   # plan from the previous cycle's state while the ego is this close to it
    stitch_speed_mps: 1.0
    horizon_s: 6.0           # the full-rate trajectory for the controller (>= 5 s, <= 80 points)
    dt_s: 0.1
    imagined_points: 6       # zeta for the decision: K + 1 points
    imagined_dt_s: 0.5
    obstacle_points: 0       # points of each prediction the collision checks read (0: all)
    fast_rejection: true     # witness samples first (the same behaviours; false: the full scan)
    fallback: stop           # no valid candidate: stop (full braking) or longest_safe (the braking if safe, else the trajectory whose first violation comes latest)
    vehicle:
      length_m: 4.5
      width_m: 1.8
      rear_overhang_m: 0.8
      wheelbase_m: 2.7
