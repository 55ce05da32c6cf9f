# Talker and listener in two containers (two processes): /ping crosses with data sharing.
# expect-exit: 0
# expect-output: received all 5 pings; done
containers:
  - name: source
    components:
      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0}}
  - name: sink
    components:
      - {plugin: demo::Listener, name: listener, params: {expect: 5}}
