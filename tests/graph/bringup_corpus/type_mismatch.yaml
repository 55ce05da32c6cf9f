# expect: type_mismatch.yaml: topic /ping has type std_msgs/msg/String at /talker but iahrl_msgs/msg/Ping at /talker
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params: {rate_hz: 10.0}
        remap: {chatter: /ping}
