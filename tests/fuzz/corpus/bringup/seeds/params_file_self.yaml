# a bringup that names the input itself as its parameter file
talker:
  ros__parameters:
    rate_hz: 20.0
    count: [1, 2, 3]
containers:
  - name: demo
    threads: 2
    wake: lazy
    components:
      - plugin: demo::Talker
        name: talker
        params_file: input.params.yaml
        params: {rate_hz: 5.0}
        remap: {chatter: /chat}
