# The environment with the route planner and the predictor: every episode gets a reference from
# OMPL, and predictions flow every step (SUMO drives the ego so no controller is needed).
# expect-exit: 0
# expect-output: episode 0 (four_way): reference of
# expect-output: episode 1 (four_way): reference of
# expect-output: four_way sumo over 2 episodes
containers:
  - name: stack
    threads: 2
    components:
      - {plugin: sim::SumoBridge, name: sim, params: {task: four_way, ego_driver: sumo, seed: 3}}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor}
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: 2, task: four_way, method: sumo, output_dir: smoke_results}
