# expect: bad_values.yaml:10:12: bringup: 'domain_id' must be in [0, 232], got 300
# expect: bad_values.yaml:11:13: ros_distro must be jazzy or humble, got 'iron'
# expect: bad_values.yaml:14:14: container 'demo': 'threads' must be in [1, 64], got 0
# expect: bad_values.yaml:15:15: on_error must be shutdown or continue, got 'explode'
# expect: bad_values.yaml:16:19: container 'demo': 'use_sim_time' must be true or false, got 'sometimes'
# expect: bad_values.yaml:17:11: wake must be eager or lazy, got 'fast'
# expect: bad_values.yaml:18:25: container 'demo': 'parameter_services' must be true or false, got 'maybe'
# expect: bad_values.yaml:21:15: node name 'talker-1' has the character '-' (allowed: letters, digits, '_')
# expect: bad_values.yaml:22:20: namespace 'relative' must start with '/'
domain_id: 300
ros_distro: iron
containers:
  - name: demo
    threads: 0
    on_error: explode
    use_sim_time: sometimes
    wake: fast
    parameter_services: maybe
    components:
      - plugin: demo::Listener
        name: talker-1
        namespace: relative
