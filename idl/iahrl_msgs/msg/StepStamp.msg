# Which simulation step a sample belongs to. Every iahrl message carries one, so components
# act on matching inputs only and a run is deterministic for a seed.
uint64 step                        # simulation step index of the run (0-based, never reset)
uint64 episode                     # episode index (0-based)
builtin_interfaces/Time sim_time   # simulation time of the step
