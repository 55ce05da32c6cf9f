# One high-level transition, from an actor to the learner (decision::AttentionSac with role
# actor and learner): the observations of s and s' as the networks read them (the ego-behaviour
# tokens, the vehicle tokens, the vehicles' mask, H-CtRL's flat state stack), the option's
# action, its discounted reward and its length. Plain: the tensors are fixed arrays sized for
# the paper's networks (up to 4 behaviours and 16 vehicles of 6 points, (x, y) each), with the
# numbers used per state in the *_count fields.
uint32 MAX_EGO=48
uint32 MAX_VEHICLE=192
uint32 MAX_MASK=16
uint32 MAX_FLAT=81
StepStamp stamp          # the step that ended the option
uint64 serial            # the actor's transitions, counted from 0: a gap is a lost transition
uint64 env_steps         # the actor's environment steps when it published this
uint64 ego_count
uint64 vehicle_count
uint64 mask_count
uint64 flat_count
float64[48] ego          # of s
float64[192] vehicles
float64[16] mask
float64[81] flat
float64[48] ego_next     # of s'
float64[192] vehicles_next
float64[16] mask_next
float64[81] flat_next
uint64 action
float64 reward           # sum over the option's steps k of gamma^k r
float64 steps            # the simulation steps the option ran
uint64 done              # 1: s' is terminal (a collision or the goal; not a time limit)
