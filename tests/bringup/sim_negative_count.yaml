# A negative vehicle count is refused before SUMO starts.
# expect-exit: 1
# expect-output: spawn_count must be >= 0 (got -2)
containers:
  - name: sim
    components:
      - {plugin: sim::SumoBridge, name: sim, params: {task: four_way, spawn_count: -2}}
