# A component that throws in a callback stops its container with a failure naming it.
# expect-exit: 1
# expect-output: container 'failing' failed (exit code 1): component 'thrower' (demo::Thrower): /ping: thrown in a callback, as asked
containers:
  - name: failing
    components:
      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0}}
      - plugin: demo::Thrower
        name: thrower
        params: {where: callback}
        remap: {~/input: /ping}
