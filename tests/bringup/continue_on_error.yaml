# on_error: continue isolates the failing component; the others finish the job.
# expect-exit: 0
# expect-output: received all 5 pings; done
containers:
  - name: tolerant
    on_error: continue
    components:
      - {plugin: demo::Talker, name: talker, params: {rate_hz: 20.0}}
      - {plugin: demo::Thrower, name: thrower, params: {where: callback}, remap: {~/input: /ping}}
      - {plugin: demo::Listener, name: listener, params: {expect: 5}}
