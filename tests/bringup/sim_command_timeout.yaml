# Lockstep with nobody answering: the controller reads /sim/ego but has no behaviour to follow,
# so no /control/command comes and the bridge stops with an error naming the topic and step.
# expect-exit: 1
# expect-output: no /control/command for step 0 within 1.0
containers:
  - name: sim
    components:
      - {plugin: sim::SumoBridge, name: sim, params: {task: four_way, command_timeout_s: 1.0, wait_for_readers: 0}}
      - plugin: control::PidController
        name: controller
        params_file: ../../components/control/params.yaml
