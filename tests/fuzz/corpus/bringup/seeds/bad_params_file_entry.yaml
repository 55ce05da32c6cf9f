# expect: bad_params_file_entry.params.yaml:4:3: unknown key 'parameters' (expected: ros__parameters)
# expect: bad_params_file_entry.yaml:6:9: component 'talker' (demo::Talker): parameter 'rate_hz' (double) is required but not set
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params_file: bad_params_file_entry.params.yaml
