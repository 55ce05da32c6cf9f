# Trains the hctrl high level on five_way in the loop (discrete SAC, 150K environment steps,
# training seeds 0...), checkpointing to build/policies/five_way_hctrl.ckpt every 500 updates (and the policy alone to
# build/policies/five_way_hctrl.policy); a killed run resumes from its checkpoint. Ship a policy by copying
# its .policy file to bringup/policies/; evaluate with bringup/five_way_hctrl.yaml.
ros_distro: jazzy
containers:
  - name: train_five_way_hctrl
    threads: 2
    wake: lazy      # a sequential chain stays on one thread (graph/include/iahrl/graph/executor.hpp)
    components:
      - plugin: sim::SumoBridge
        name: sim
        params: {task: five_way, seed: 0, command_timeout_s: 60.0}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor, params_file: ../params/junctions.yaml}
      - {plugin: imagination::FrenetImagination, name: imagination, params_file: ../params/junctions.yaml}
      - plugin: decision::AttentionSac
        name: decision
        params_file: ../../components/decision/params.yaml
        params: {policy: hctrl, mode: train, actions: 2, train_steps: 150000,
                 checkpoint: build/policies/five_way_hctrl.ckpt,
                 policy_file: build/policies/five_way_hctrl.policy}
      - plugin: control::PidController
        name: controller
        params_file: ../../components/control/params.yaml
