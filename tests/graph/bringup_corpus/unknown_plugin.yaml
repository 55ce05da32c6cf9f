# expect: unknown_plugin.yaml:5:17: unknown plugin 'demo::Talkr' (known: demo::Echo, demo::Listener, demo::Talker, demo::Thrower
containers:
  - name: demo
    components:
      - plugin: demo::Talkr
        name: talker
