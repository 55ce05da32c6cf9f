# The whole stack on three_way with the H-RANDOM baseline: a uniformly random behaviour every H = 30 steps. SUMO environment, OMPL route, prediction, Frenet
# imagination, tracking controller; 100 evaluation episodes (seeds 1000000...), results in
# results/three_way_h_random.{json,csv,md}.
ros_distro: jazzy
containers:
  - name: three_way_h_random
    threads: 2
    wake: lazy      # a sequential chain stays on one thread (graph/include/iahrl/graph/executor.hpp)
    components:
      - plugin: sim::SumoBridge
        name: sim
        params: {task: three_way, seed: 1000000}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor, params_file: params/junctions.yaml}
      - {plugin: imagination::FrenetImagination, name: imagination, params_file: params/junctions.yaml}
      - plugin: decision::RandomPolicy
        name: decision
        params: {mode: h_random, horizon_steps: 30, seed: 1}
      - plugin: control::PidController
        name: controller
        params_file: ../components/control/params.yaml
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: 100, task: three_way, method: h_random}
