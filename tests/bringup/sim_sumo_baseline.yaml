# The SUMO baseline for three episodes on the roundabout, with the metrics table at the end.
# expect-exit: 0
# expect-output: roundabout sumo over 3 episodes
# expect-output: | sumo |
containers:
  - name: baseline
    threads: 2
    components:
      - {plugin: sim::SumoBridge, name: sim, params: {task: roundabout, ego_driver: sumo, seed: 5}}
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: 3, task: roundabout, method: sumo, output_dir: smoke_results}
