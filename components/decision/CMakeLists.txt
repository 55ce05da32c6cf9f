# The decision layer: the baselines (RANDOM, H-RANDOM); the attention SAC comes with the learning stack.
iahrl_add_component(iahrl_decision_components SOURCES random_policy_component.cpp)
