# expect: unknown_plugin.yaml:5:17: unknown plugin 'demo::Talkr'; did you mean 'demo::Talker'? (known: 
containers:
  - name: demo
    components:
      - plugin: demo::Talkr
        name: talker
