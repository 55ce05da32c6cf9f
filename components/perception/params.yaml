# Reference parameters of perception::Predictor (ROS 2 parameter-file format); all optional.
predictor:
  ros__parameters:
    max_vehicles: 5          # m in [1, 16]: the nearest relevant vehicles, padding after them
    points: 6                # K + 1 in [1, 32]: the first at the current step
    dt_s: 0.5                # spacing of the points
    model: constant_speed    # constant_speed | constant_accel (never backwards) | car_following (README)
    accel_mps2: 2.0          # car_following: the driver's acceleration towards the road's speed
    decel_mps2: 3.0          # car_following: its braking for a slower lane ahead and behind a vehicle
    headway_s: 1.0           # car_following: its time gap to the vehicle ahead (> 0)
    min_gap_m: 2.5           # car_following: its gap to the vehicle ahead at a standstill
    noise_sigma_m: 0.0       # Gaussian noise on every predicted x and y (the robustness study)
    noise_seed: 0            # noise of step k is drawn from (noise_seed, k)
    range_m: 100.0           # farther vehicles are ignored
    paths: lanes             # lanes | routes (privileged) | signals: what vehicles are followed along (README)
