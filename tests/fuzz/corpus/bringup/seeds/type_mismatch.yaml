# expect: type_mismatch.yaml:5:9: topic /ping: /talker publishes it as iahrl_msgs/msg/Ping (its 'ping'), but /talker publishes it as std_msgs/msg/String (its 'chatter') at 
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params: {rate_hz: 10.0}
        remap: {chatter: /ping}
