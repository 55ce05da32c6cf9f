# expect: missing_required.yaml:5:9: component 'talker' (demo::Talker): parameter 'rate_hz' (double) is required but not set
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params: {count: 3}
