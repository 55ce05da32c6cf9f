# Three components in one container: talker -> echo -> listener, all loaned.
# expect-exit: 0
# expect-output: received all 5 pings; done
containers:
  - name: chain
    components:
      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0}}
      - plugin: demo::Echo
        name: relay
        remap: {~/input: /ping, ~/output: /relayed}
      - plugin: demo::Listener
        name: listener
        params: {expect: 5}
        remap: {ping: /relayed, chatter: /chatter}
