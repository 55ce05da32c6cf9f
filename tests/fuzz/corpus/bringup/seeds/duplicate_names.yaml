# expect: duplicate_names.yaml:13:5: duplicate container name 'demo' (first at
# expect: duplicate_names.yaml:9:9: duplicate component name /talker (first at
containers:
  - name: demo
    components:
      - plugin: demo::Talker
        name: talker
        params: {rate_hz: 10.0}
      - plugin: demo::Listener
        name: talker
  - name: other
    components: [{plugin: demo::Listener, name: listener}]
  - name: demo
    components: [{plugin: demo::Listener, name: listener2}]
