# Evaluates the trained iahrl high level on three_way: 100 episodes with seeds 1000000... (disjoint
# from training), greedy, results in results/three_way_iahrl.{json,csv,md}. The shipped policy
# bringup/policies/three_way_iahrl.policy comes from bringup/train/three_way_iahrl.yaml (--set decision.checkpoint=...
# to evaluate another policy file or checkpoint).
ros_distro: jazzy
containers:
  - name: three_way_iahrl
    threads: 2
    wake: lazy      # a sequential chain stays on one thread (graph/include/iahrl/graph/executor.hpp)
    components:
      - plugin: sim::SumoBridge
        name: sim
        params: {task: three_way, seed: 1000000}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor, params_file: params/junctions.yaml}
      - {plugin: imagination::FrenetImagination, name: imagination, params_file: params/junctions.yaml}
      - plugin: decision::AttentionSac
        name: decision
        params_file: ../components/decision/params.yaml
        params: {policy: iahrl, mode: eval, actions: 2, checkpoint: bringup/policies/three_way_iahrl.policy}
      - plugin: control::PidController
        name: controller
        params_file: ../components/control/params.yaml
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: 100, task: three_way, method: iahrl}
