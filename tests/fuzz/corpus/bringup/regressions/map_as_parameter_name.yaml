# exy)
containers:
  - name: dem~ÿÿÿÿÿÿÿo
    components:
      - plugin: demo::Talker
        name: talker
        params: {ra½½Listener, name: listener,{speed: 2}}
