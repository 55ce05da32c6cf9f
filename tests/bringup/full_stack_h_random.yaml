# The whole stack in one container: SUMO, route, prediction, imagination, the H-RANDOM decision,
# the controller (lockstep through every component each step) and the metrics, two episodes.
# expect-exit: 0
# expect-output: episode 0 (four_way): reference of
# expect-output: four_way h_random over 2 episodes
containers:
  - name: stack
    threads: 2
    components:
      - {plugin: sim::SumoBridge, name: sim, params: {task: four_way, seed: 11}}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor}
      - {plugin: imagination::FrenetImagination, name: imagination}
      - {plugin: decision::RandomPolicy, name: decision, params: {mode: h_random, seed: 2}}
      - plugin: control::PidController
        name: controller
        params_file: ../../components/control/params.yaml
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: 2, task: four_way, method: h_random, output_dir: smoke_results}
