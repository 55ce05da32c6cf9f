#include "sim_core.hpp"

namespace iahrl::sim {

double low_level_reward(const RewardConfig& c, double speed, bool collision, bool failed_end) {
  double r = c.lambda_v * (speed - c.v_des_mps) / c.v_max_mps;
  if (collision) r -= c.lambda_c;
  if (c.survive_per_step ? !collision : failed_end) r -= c.lambda_s;
  return r;
}

}  // namespace iahrl::sim
