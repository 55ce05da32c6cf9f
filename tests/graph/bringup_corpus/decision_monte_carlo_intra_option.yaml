# Monte Carlo targets chain one transition per option, so they refuse the default intra-option
# transitions with a problem that says what to set.
# expect: decision_monte_carlo_intra_option.yaml:7:9: component 'decision' (decision::AttentionSac): sac.targets monte_carlo chains one transition per option: it needs sac.intra_option_stride: 0
containers:
  - name: train
    components:
      - plugin: decision::AttentionSac
        name: decision
        params: {policy: iahrl, mode: train, actions: 2, checkpoint: /tmp/iahrl_unused.ckpt,
                 sac.targets: monte_carlo}
