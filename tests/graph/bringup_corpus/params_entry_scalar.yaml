# expect: params_entry_scalar.params.yaml:1:9: entry 'talker' must hold a 'ros__parameters' map
# expect: params_entry_scalar.yaml:7:9: component 'talker' (demo::Talker): parameter 'rate_hz' (double) is required but not set
# (found by tests/fuzz: a scalar entry used to escape as yaml-cpp's BadSubscript)
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params_file: params_entry_scalar.params.yaml
