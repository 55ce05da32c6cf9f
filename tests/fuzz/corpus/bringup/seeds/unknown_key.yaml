# expect: unknown_key.yaml:8:9: unknown key 'parms' in a component (expected: plugin, name, namespace, params_file, params, remap); did you mean 'params'?
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params: {rate_hz: 10.0}
        parms: {count: 2}
