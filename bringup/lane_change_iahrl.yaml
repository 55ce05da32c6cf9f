# Evaluates the trained iahrl high level on lane_change: 100 episodes with seeds 1000000... (disjoint
# from training), greedy, results in results/lane_change_iahrl.{json,csv,md}. The shipped policy
# bringup/policies/lane_change_iahrl.policy comes from bringup/train/lane_change_iahrl.yaml (--set decision.checkpoint=...
# to evaluate another policy file or checkpoint).
ros_distro: jazzy
containers:
  - name: lane_change_iahrl
    threads: 2
    wake: lazy      # a sequential chain stays on one thread (graph/include/iahrl/graph/executor.hpp)
    components:
      - plugin: sim::SumoBridge
        name: sim
        params: {task: lane_change, seed: 1000000}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor}
      - {plugin: imagination::FrenetImagination, name: imagination}
      - plugin: decision::AttentionSac
        name: decision
        params_file: ../components/decision/params.yaml
        params: {policy: iahrl, mode: eval, actions: 3, checkpoint: bringup/policies/lane_change_iahrl.policy}
      - plugin: control::PidController
        name: controller
        params_file: ../components/control/params.yaml
      - plugin: eval::Metrics
        name: metrics
        params: {episodes: 100, task: lane_change, method: iahrl}
