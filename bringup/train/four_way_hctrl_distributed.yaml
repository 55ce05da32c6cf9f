# Trains the hctrl high level on four_way spread over containers (Ape-X's shape): `actor` runs N
# copies (actor_0 .. actor_N-1, 2 by default; more with --set actor.replicas=N), each its own SUMO,
# route, predictor, imagination, controller and an acting policy in the namespace /actor_<i>; the
# one learner keeps the replay buffer, updates and checkpoints. Actor i drives the episodes with
# seeds i, i + N, i + 2N, ... (seed $(replica), seed_stride $(replicas)): together they run the
# seeds of the single-container training (four_way_hctrl.yaml) without overlap. Transitions go to the
# learner on /decision/transitions, the policy back on /decision/parameters every 10 updates.
# The learner ends the launch after 150K environment steps of all actors together. Every
# container is respawned when it fails: a restarted actor rejoins, a restarted learner resumes
# from its checkpoint (build/policies/four_way_hctrl_distributed.ckpt) and the actors take its parameters.
# Across hosts: run the learner and each actor with `iahrl container FILE NAME` on its host,
# with ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET or ROS_STATIC_PEERS (README, "Distributed training").
ros_distro: jazzy
containers:
  - name: learner
    respawn: true
    respawn_delay: 1.0
    components:
      - plugin: decision::AttentionSac
        name: decision
        params_file: ../../components/decision/params.yaml
        params: {role: learner, policy: hctrl, mode: train, actions: 2, train_steps: 150000,
                 checkpoint: build/policies/four_way_hctrl_distributed.ckpt,
                 policy_file: build/policies/four_way_hctrl_distributed.policy}
  - name: actor
    replicas: 2
    respawn: true
    respawn_delay: 1.0
    components:
      - plugin: sim::SumoBridge
        name: sim
        params: {task: four_way, seed: $(replica), seed_stride: $(replicas), command_timeout_s: 60.0}
      - {plugin: route::OmplRoutePlanner, name: route}
      - {plugin: perception::Predictor, name: predictor, params_file: ../params/junctions.yaml}
      - {plugin: imagination::FrenetImagination, name: imagination, params_file: ../params/junctions.yaml}
      - plugin: decision::AttentionSac
        name: decision
        params_file: ../../components/decision/params.yaml
        params: {role: actor, policy: hctrl, mode: train, actions: 2, seed: $(replica)}
      - plugin: control::PidController
        name: controller
        params_file: ../../components/control/params.yaml
