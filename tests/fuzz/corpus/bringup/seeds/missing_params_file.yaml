# expect: missing_params_file.yaml:8:22: component 'talker': params_file
# expect: missing_params_file.yaml:6:9: component 'talker' (demo::Talker): parameter 'rate_hz' (double) is required but not set
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params_file: no_such_file.yaml
