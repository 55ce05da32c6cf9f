# expect: yaml_syntax.yaml:6:13: YAML error: end of sequence flow not found
containers:
  - name: demo
    components:
      - plugin: [demo::Talker
        name: talker
