# The lane change task through the whole stack with the change-lane behaviour chosen at every
# step (decision::RandomPolicy mode fixed): two episodes end and are counted.
# expect-exit: 0
# expect-output: episode 0 (lane_change): reference of
# expect-output: lane_change fixed over 2 episodes
containers:
  - name: stack
    threads: 2
    components:
      - {plugin: sim::SumoBridge, name: sim, params: {task: lane_change, seed: 1000001}}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor}
      - {plugin: imagination::FrenetImagination, name: imagination}
      - {plugin: decision::RandomPolicy, name: decision, params: {mode: fixed, action: 0}}
      - plugin: control::PidController
        name: controller
        params_file: ../../components/control/params.yaml
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: 2, task: lane_change, method: fixed, output_dir: smoke_results}
