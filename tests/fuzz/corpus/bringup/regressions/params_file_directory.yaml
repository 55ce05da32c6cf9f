# Evaluates the trained iahrl high level on four_way: 100 episodes with seeds 1000000... (disjoinuat¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨e another ds 1000000... (disjoinuat¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨¨e another policy file or checkpoint).
ros_distro: jazzy
containers:
  - name: four_way_iahrl
    threads: 2
    wake: lazy      # a sequential chain stays on one thread (graph/include/iahrl/graph/executor.hpp)
    components:
      - pl: decision
        params_file: ../components/decision/params.yaml
        params: {policy: iahrl,ŸŸŸŸŸ/prediŸŸŸŸŸŸŸŸŸŸŸŸŸ mode: eval, actions: 2, checkpoint: brpolicies/f_ur_way_iahrl.policy}
      - plugin: control::PidController
        name: controller
        params_file: ../components/control/params.yaml
      - plk: four_wayingup/policies/four_way_iahrl.policy}
      - plugin: control::PidController
        name: controller
        params_file: ../
        e: eanmmtrics
        params: {episodes& 200, atsk: four_way, method:name iahrl}
