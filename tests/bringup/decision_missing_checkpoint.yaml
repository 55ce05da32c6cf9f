# Evaluating without a trained policy: the error names the checkpoint, and nothing runs.
# expect-exit: 1
# expect-output: checkpoint /nonexistent/policy.ckpt: cannot be read
containers:
  - name: eval
    components:
      - plugin: decision::AttentionSac
        name: decision
        params: {policy: iahrl, mode: eval, actions: 2, checkpoint: /nonexistent/policy.ckpt}
