// skeleton::EgoSpeedLimit: the core's boundaries and bad parameters, and the component in the
// harness (a clamped copy per input, a rejected sample, a missing tunable).
#include <gtest/gtest.h>

#include <chrono>
#include <limits>

#include "iahrl/testing/harness.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "skeleton_core.hpp"

namespace {

using namespace std::chrono_literals;
using iahrl_msgs::msg::EgoState;
namespace core = iahrl::skeleton;

TEST(SkeletonCore, ClampsAboveTheLimitOnly) {
  core::Params p;
  p.limit_mps = 10;
  EXPECT_DOUBLE_EQ(core::limit_speed(p, 4).speed_mps, 4);
  EXPECT_DOUBLE_EQ(core::limit_speed(p, 4).excess_mps, 0);
  EXPECT_DOUBLE_EQ(core::limit_speed(p, 10).excess_mps, 0) << "the limit itself is allowed";
  EXPECT_DOUBLE_EQ(core::limit_speed(p, 12.5).speed_mps, 10);
  EXPECT_DOUBLE_EQ(core::limit_speed(p, 12.5).excess_mps, 2.5);
}

TEST(SkeletonCore, BadParametersAreNamed) {
  core::Params p;
  EXPECT_EQ(p.validate(), "");
  p.limit_mps = 0;
  EXPECT_NE(p.validate().find("limit_mps"), std::string::npos);
  p.limit_mps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(p.validate().find("limit_mps"), std::string::npos);
}

class EgoSpeedLimitComponent : public iahrl::testing::ComponentHarness {};

TEST_F(EgoSpeedLimitComponent, PublishesAClampedCopyOfEachEgoState) {
  load("skeleton::EgoSpeedLimit", "limiter", "{limit_mps: 5.0}");
  auto& out = inbox<EgoState>("/limiter/output/ego");
  auto pub = publisher<EgoState>("/sim/ego");
  ASSERT_TRUE(wait_matched(pub));
  for (uint64_t step = 0; step < 3; ++step) {
    EgoState e;
    e.stamp().step(step);
    e.x_m(1.5);
    e.speed_mps(3.0 * static_cast<double>(step + 1));  // 3, 6, 9
    pub.publish(e);
  }
  ASSERT_TRUE(out.wait(3, 10s));
  const auto got = out.samples();
  EXPECT_DOUBLE_EQ(got[0].speed_mps(), 3.0);
  EXPECT_DOUBLE_EQ(got[1].speed_mps(), 5.0);
  EXPECT_DOUBLE_EQ(got[2].speed_mps(), 5.0);
  EXPECT_EQ(got[2].stamp().step(), 2u);
  EXPECT_DOUBLE_EQ(got[2].x_m(), 1.5) << "every other field is copied";
}

TEST_F(EgoSpeedLimitComponent, DropsASampleThatFailsValidation) {
  load("skeleton::EgoSpeedLimit", "limiter", "{limit_mps: 5.0}");
  auto& out = inbox<EgoState>("/limiter/output/ego");
  auto pub = publisher<EgoState>("/sim/ego");
  ASSERT_TRUE(wait_matched(pub));
  EgoState bad;
  bad.speed_mps(std::numeric_limits<double>::infinity());
  pub.publish(bad);
  EgoState good;
  good.stamp().step(7);
  good.speed_mps(1.0);
  pub.publish(good);
  ASSERT_TRUE(out.wait(1, 10s));
  EXPECT_FALSE(out.wait(2, 300ms)) << "the infinite speed must not come through";
  EXPECT_EQ(out.samples()[0].stamp().step(), 7u);
}

TEST_F(EgoSpeedLimitComponent, AMissingTunableFailsAtLoad) {
  EXPECT_THROW(load("skeleton::EgoSpeedLimit", "limiter", "{}"), std::exception);
  EXPECT_THROW(load("skeleton::EgoSpeedLimit", "limiter2", "{limit_mps: -1.0}"), std::exception);
}

}  // namespace
