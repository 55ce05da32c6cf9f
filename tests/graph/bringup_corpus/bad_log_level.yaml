# expect: bad_log_level.yaml:5:81: component 'talker' (demo::Talker): log_level must be debug, info, warn or error (got 'loud')
containers:
  - name: demo
    components:
      - {plugin: demo::Talker, name: talker, params: {rate_hz: 10.0, log_level: loud}}
