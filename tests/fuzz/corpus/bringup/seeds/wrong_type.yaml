# expect: wrong_type.yaml:8:27: component 'talker' (demo::Talker): parameter 'rate_hz' must be of type double, got 'fast'
# expect: wrong_type.yaml:8:40: component 'talker' (demo::Talker): parameter 'count' must be of type integer, got '2.5'
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params: {rate_hz: fast, count: 2.5}
