# expect: params_file_directory.yaml:9:22: component 'talker': params_file
# expect: params_file_directory.yaml:7:9: component 'talker' (demo::Talker): parameter 'rate_hz' (double) is required but not set
# (found by tests/fuzz: a directory as the parameter file escaped as std::ios_base::failure)
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params_file: .
