# Reference parameters of sim::SumoBridge (ROS 2 parameter-file format). Only `task` is
# required; the rest are the defaults.
sim:
  ros__parameters:
    task: four_way          # three_way | four_way | five_way | roundabout | lane_change
    seed: 0                 # episode i runs with seed + i * seed_stride (SUMO's and ours)
    seed_stride: 1          # N actors with seeds 0..N-1 and stride N share one run's seeds
    episodes: 0             # >= 0: end the launch after this many episodes (0: never)
    ego_driver: model       # model: bicycle model from /control/command; sumo: SUMO drives (baseline)
    mode: lockstep          # lockstep: step when the command of the step arrived; real_time: every step_s
    command_timeout_s: 10.0 # lockstep: no command for this long is an error (on_command_timeout)
    start_retry_s: 1.0      # lockstep: the run's first start, unanswered and unacknowledged this long, is published again (until command_timeout_s)
    wait_for_readers: 1     # start when /sim/step has this many readers
    wait_for_ego_readers: 1 # lockstep: ... and /sim/ego this many, >= 1 (a stack in another container: all of its)
    on_command_timeout: fail  # lockstep with the model driver: fail (an error) | abort (end the episode as aborted, go on)
    recover_timeout_s: 300.0  # abort: an episode start unanswered this long is an error (0: never)
    backend: libsumo        # libsumo (in-process) | libtraci (a sumo/sumo-gui process)
    sumo_binary: sumo       # libtraci: sumo | sumo-gui, started by the bridge
    sumo_host: localhost    # libtraci with sumo_port > 0: attach to `sumo --remote-port`
    sumo_port: 0
    network_file: ""        # default <build>/sumo/<task>.net.xml
    step_s: 0.1
    max_steps: 600          # episode horizon T
    spawn_count: 7          # task default: 7 (intersections), 10 (roundabout), 20 (lane change)
    spawn_radius_m: 70.0    # task default: 70, 80, 50 (around the ego for the lane change)
    min_spawn_gap_m: 12.0   # task default: 12 (9 for the lane change)
    target_speed_mps: 8.33  # the "go" behaviour's target, reported in TaskInfo
    safe_distance_m: 0.5    # a footprint gap below this counts as a collision (CR)
    off_route_m: 4.0        # farther than this from the route's lanes ends the episode
    vehicle:
      wheelbase_m: 2.7
      length_m: 4.5
      width_m: 1.8
      rear_overhang_m: 0.8
      max_steer_rad: 0.6
      max_steer_rate_radps: 0.8
      max_accel_mps2: 3.0
      max_brake_mps2: 6.0
      max_speed_mps: 16.7
    reward:                 # r = lambda_v (v - v_des) / v_max - lambda_c 1_c - lambda_s 1_s
      lambda_v: 1.0         # task default: 1 (2 for the lane change)
      lambda_c: 2.0
      lambda_s: 1.0
      v_max_mps: 13.89
      v_des_mps: 0.0        # task default: 0 (8.33 for the lane change)
      survive_penalty: on_failure   # on_failure (timeout/off route) | per_step
    background:             # SUMO vType attributes of the other vehicles
      ignore_foe_prob: 1.0  # jmIgnoreFoeProb and jmIgnoreJunctionFoeProb (1: nobody yields, as in the paper)
      inflow_vph: 200.0     # vehicles/hour entering per entry edge during the episode; task default:
                            # 200 (three-way), 150 (four-way), 300 (five-way), 400 (roundabout), 0 (lane change)
      impatience: 0.5
      sigma: 0.5
      lc_assertive: 3.0
      lane_change_duration_s: 3.0   # SUMO lane changes take this long (0: instant)
