# expect: undeclared_param.yaml:8:66: component 'listener' (demo::Listener) does not declare parameter 'speed' (it declares: log_level, expect, ping_reliability)
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params: {rate_hz: 10.0}
      - {plugin: demo::Listener, name: listener, params: {speed: 3}}
