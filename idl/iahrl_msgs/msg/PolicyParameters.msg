# The high-level policy, from the learner to its actors (decision::AttentionSac with role
# learner and actor): the policy network's flat parameter vector as the learner holds it
# (float64), with its version (the learner's update count), a CRC-32 of the network's signature
# (its shape: an actor with another network rejects the message) and a CRC-32 over the bytes of
# the `count` values. Plain, sized for the paper's networks (about 20K parameters).
uint32 MAX_PARAMETERS=32768
StepStamp stamp                 # of the newest transition the learner learnt from (zero before any)
uint64 version
uint64 env_steps                # environment steps the learner has learnt from
uint64 signature_crc32
uint64 values_crc32
uint64 count
float64[32768] values
