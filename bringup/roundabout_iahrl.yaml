# Evaluates the trained iahrl high level on roundabout: 100 episodes with seeds 1000000... (disjoint
# from training), greedy, results in results/roundabout_iahrl.{json,csv,md}. The shipped policy
# bringup/policies/roundabout_iahrl.policy comes from bringup/train/roundabout_iahrl.yaml (--set decision.checkpoint=...
# to evaluate another policy file or checkpoint).
ros_distro: jazzy
containers:
  - name: roundabout_iahrl
    threads: 2
    wake: lazy      # a sequential chain stays on one thread (graph/include/iahrl/graph/executor.hpp)
    components:
      - plugin: sim::SumoBridge
        name: sim
        params: {task: roundabout, seed: 1000000}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor, params_file: params/junctions.yaml}
      - {plugin: imagination::FrenetImagination, name: imagination, params_file: params/junctions.yaml}
      - plugin: decision::AttentionSac
        name: decision
        params_file: ../components/decision/params.yaml
        params: {policy: iahrl, mode: eval, actions: 2, checkpoint: bringup/policies/roundabout_iahrl.policy}
      - plugin: control::PidController
        name: controller
        params_file: ../components/control/params.yaml
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: 100, task: roundabout, method: iahrl}
