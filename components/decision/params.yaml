# Reference parameters of decision::AttentionSac (ROS 2 parameter-file format). decision::RandomPolicy
# takes mode (random | h_random), horizon_steps (30) and seed (0).
decision:
  ros__parameters:
    # decision::AttentionSac (policy, mode, actions and checkpoint are set per bringup)
    role: local              # local (act and learn) | actor (act, publish transitions) | learner (learn, publish parameters)
    publish_every: 10        # learner: updates between /decision/parameters messages
    transition_depth: 1000   # actor and learner: /decision/transitions keeps this many samples
    vehicles: 5              # m
    points: 6                # K + 1 points per trajectory (as the imagination and the predictor)
    position_scale_m: 10.0   # ego-frame positions are divided by this
    clearance: false         # each token also carries its least time-aligned distance to the other side's tokens and when
                             # (a function of the points; README, Results, "What the learner lacks"; policies trained with it need it)
    hidden: 64               # width of the two hidden layers: W_q/W_k/W_v (iahrl), the MLP (hctrl)
    seed: 0
    checkpoint_every: 500    # updates between checkpoints (train)
    snapshot_every: 0        # train: the policy every this many steps as <policy_file>_step<N>.policy (0: none)
    checkpoint_replay: true  # include the replay buffer (exact resume); false for small policy files
    resume: true             # train: continue from the checkpoint when it exists
    train_steps: 0           # train: end the launch after this many environment steps (0: never)
    sac:
      gamma: 0.99
      horizon_steps: 30      # H: a decision every H steps
      bootstrap: gamma_h     # gamma_h: gamma^k for an option of k steps (SMDP); gamma: the paper's gamma
      targets: bootstrap     # bootstrap: r + gamma^k V(s'); monte_carlo: each option's discounted return to the episode's end
      lr: 0.0003             # Adam (the paper: 3e-5; see README: 5,000 updates in 150K steps)
      lr_alpha: 0.0003
      batch: 128
      replay: 50000
      warmup: 256            # transitions before the first update
      updates_per_transition: 1   # SAC updates after each transition, intra-option ones too (update-to-data ratio)
      intra_option_stride: 5      # >0: every this many steps into an option, one more transition from there
                                  # to the option's end (same behaviour, shorter duration); 0: one per option
                                  # (the paper's; README, Results: 5 measured against 0)
      extra_collision_penalty: 0.0  # subtracted from the reward learnt from at a collision, on top of the task's
                                  # lambda_c (2); the reported reward stays the task's. 0: the paper's reward;
                                  # 8 (10 in all): README, Results, Levers (lc10)
      tau: 0.005             # Polyak
      alpha0: 0.4            # initial temperature
      target_entropy_ratio: 0.6   # of log n
      precision: float32     # the networks' arithmetic: float32 | float64 (parameters, Adam and checkpoints stay float64)
