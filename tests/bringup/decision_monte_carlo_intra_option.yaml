# Monte Carlo targets chain one transition per option, so they refuse the default intra-option
# transitions with an error that says what to set; nothing runs.
# expect-exit: 2
# expect-output: sac.targets monte_carlo chains one transition per option: it needs sac.intra_option_stride: 0
containers:
  - name: train
    components:
      - plugin: decision::AttentionSac
        name: decision
        params: {policy: iahrl, mode: train, actions: 2, checkpoint: /tmp/iahrl_unused.ckpt,
                 sac.targets: monte_carlo}
