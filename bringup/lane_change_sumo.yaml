# The SUMO baseline on lane_change: SUMO's own driver model drives the ego on the task's route (the
# paper's "CARLA autopilot"), 100 evaluation episodes (seeds 1000000...), then AR/AS/SR/CR are
# written to results/lane_change_sumo.{json,csv,md}.
ros_distro: jazzy
containers:
  - name: lane_change_sumo
    threads: 2
    wake: lazy      # a sequential chain stays on one thread (graph/include/iahrl/graph/executor.hpp)
    components:
      - plugin: sim::SumoBridge
        name: sim
        params: {task: lane_change, ego_driver: sumo, seed: 1000000}
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: 100, task: lane_change, method: sumo}
