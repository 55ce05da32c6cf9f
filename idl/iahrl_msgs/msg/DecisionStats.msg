# Learning statistics of the high-level policy.
StepStamp stamp
uint64 updates
float64 critic_loss
float64 policy_loss
float64 alpha
float64 alpha_loss
float64 entropy
float64 mean_q
float64 last_episode_return
