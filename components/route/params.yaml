# Reference parameters of route::OmplRoutePlanner (ROS 2 parameter-file format); all optional.
route:
  ros__parameters:
    planner: rrt_connect     # rrt_connect | rrt_star (uses the whole sample budget)
    turning_radius_m: 4.0    # Reeds-Shepp radius (the vehicle's own: 2.7 / tan(0.6) = 4.0 m)
    range_m: 8.0             # the planner's extension step
    max_iterations: 20000    # samples per attempt: the deterministic budget
    time_limit_s: 2.0        # wall-time guard per attempt (reported when it fires)
    prefetch_next_seed: true # plan the next seed's route (seed + 1, as sim::SumoBridge resets) ahead, on a thread of its own
    attempts: 4              # re-plans with the next sub-seed when a path is unusable
    heading_sigma_rad: 0.1   # sampled headings: lane direction + N(0, sigma)
    lane_margin_m: 0.3       # the footprint may exceed a lane edge by this much
    spacing_m: 0.5           # arc-length step of the reference (coarser if over 512 points)
    smoothing_iterations: 300
    smoothing_weight: 0.3    # [0, 0.5]: neighbour pull per iteration
    centering_weight: 0.8    # [0, 1]: smooth toward the lane centre (0: the planned path as is)
    max_curvature_1pm: 0.25  # the vehicle's limit, tan(max steer) / wheelbase
    vehicle:                 # the footprint, as sim::SumoBridge's vehicle
      length_m: 4.5
      width_m: 1.8
      rear_overhang_m: 0.8
      wheelbase_m: 2.7
