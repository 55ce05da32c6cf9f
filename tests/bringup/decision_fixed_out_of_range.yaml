# The fixed policy names a behaviour the planner does not offer (four-way: go and yield only):
# a clear error naming the action and the count, and the launch fails.
# expect-exit: 1
# expect-output: action 2 out of range: the planner offers 2 behaviours
containers:
  - name: stack
    threads: 2
    components:
      - {plugin: sim::SumoBridge, name: sim, params: {task: four_way, seed: 11}}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor}
      - {plugin: imagination::FrenetImagination, name: imagination}
      - {plugin: decision::RandomPolicy, name: decision, params: {mode: fixed, action: 2}}
      - plugin: control::PidController
        name: controller
        params_file: ../../components/control/params.yaml
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: 1, task: four_way, method: fixed, output_dir: smoke_results}
