# A task that does not exist: a clear error naming it and the known tasks, and nothing starts.
# expect-exit: 1
# expect-output: unknown task 'six_way' (one of three_way, four_way, five_way, roundabout, lane_change)
containers:
  - name: sim
    components:
      - {plugin: sim::SumoBridge, name: sim, params: {task: six_way}}
