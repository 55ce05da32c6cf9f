// The simulator's own core: the paper's low-level reward.
#include <gtest/gtest.h>

#include "sim_core.hpp"

namespace iahrl::sim {
namespace {

TEST(Reward, ThePapersTerms) {
  RewardConfig c;  // lambda_v 1, lambda_c 2, lambda_s 1, v_max 13.89
  EXPECT_DOUBLE_EQ(low_level_reward(c, 13.89, false, false), 1.0);
  EXPECT_DOUBLE_EQ(low_level_reward(c, 0, true, false), -2.0);
  EXPECT_DOUBLE_EQ(low_level_reward(c, 0, false, true), -1.0);
  c.lambda_v = 2;
  c.v_des_mps = 5.56;
  EXPECT_NEAR(low_level_reward(c, 8.33, false, false), 2 * (8.33 - 5.56) / 13.89, 1e-12);
  c = {};
  c.survive_per_step = true;
  EXPECT_DOUBLE_EQ(low_level_reward(c, 0, false, false), -1.0);
  EXPECT_DOUBLE_EQ(low_level_reward(c, 0, true, false), -2.0);
}
}  // namespace
}  // namespace iahrl::sim
