# The low level of the four junction tasks (three_way, four_way, five_way, roundabout), shared by
# every bringup of those tasks (evaluation, training, distributed training) through the
# predictor's and the imagination's params_file. The lane change keeps the components' defaults.
# Each value was chosen on the calibration seeds (7000000...) with baselines only; README,
# "Results", names the measurements. iahrl_rollout's reference_config (tools/rollout/pipeline.cpp)
# gives the same values, and tests/rollout (rollout_matches_graph) fails if the two part.
predictor:
  ros__parameters:
    paths: signals           # follow each vehicle along the branch its turn signal names
    model: car_following     # keep the road's speed limits, brake for a slower lane and the vehicle ahead
imagination:
  ros__parameters:
    collision_margin_growth_mps: 0.2  # the margin grows with the predictions' reach
    fallback: longest_safe   # no valid candidate: the stop if it touches nothing, else what violates latest
