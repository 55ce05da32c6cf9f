// The SUMO-free parts of the environment: the ego model's limits, boxes, polylines, reward.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_core.hpp"

namespace iahrl::sim {
namespace {

TEST(BicycleModel, SteeringFollowsTheCommandAtTheLimitedRate) {
  VehicleLimits lim;
  BicycleModel m(lim);
  EgoKinematics s;
  s.speed = 5;
  s = m.step(s, {0, 0, 1.0}, 0.1);
  EXPECT_NEAR(s.steer, lim.max_steer_rate_radps * 0.1, 1e-12);
  for (int i = 0; i < 100; ++i) s = m.step(s, {0, 0, 1.0}, 0.1);
  EXPECT_NEAR(s.steer, lim.max_steer_rad, 1e-12) << "clamped to the steering limit";
  for (int i = 0; i < 100; ++i) s = m.step(s, {0, 0, -5.0}, 0.1);
  EXPECT_NEAR(s.steer, -lim.max_steer_rad, 1e-12);
}

TEST(BicycleModel, AccelerationBrakingAndSpeedLimits) {
  VehicleLimits lim;
  BicycleModel m(lim);
  EgoKinematics s;
  s = m.step(s, {1, 0, 0}, 0.1);
  EXPECT_NEAR(s.speed, lim.max_accel_mps2 * 0.1, 1e-12);
  EXPECT_NEAR(s.accel, lim.max_accel_mps2, 1e-9);
  s = m.step(s, {5, -3, 0}, 0.1);  // out-of-range inputs are clamped
  EXPECT_NEAR(s.speed, 2 * lim.max_accel_mps2 * 0.1, 1e-12);
  for (int i = 0; i < 1000; ++i) s = m.step(s, {1, 0, 0}, 0.1);
  EXPECT_DOUBLE_EQ(s.speed, lim.max_speed_mps);
  s = m.step(s, {0, 1, 0}, 0.1);
  EXPECT_NEAR(s.speed, lim.max_speed_mps - lim.max_brake_mps2 * 0.1, 1e-12);
  EXPECT_NEAR(s.accel, -lim.max_brake_mps2, 1e-9);
  for (int i = 0; i < 100; ++i) s = m.step(s, {0, 1, 0}, 0.1);
  EXPECT_EQ(s.speed, 0.0) << "no reverse";
  const double x = s.x;
  s = m.step(s, {0, 1, 0}, 0.1);
  EXPECT_EQ(s.x, x);
  s = m.step(s, {std::nan(""), std::nan(""), std::nan("")}, 0.1);
  EXPECT_TRUE(std::isfinite(s.speed) && std::isfinite(s.steer));
}

TEST(BicycleModel, StraightAndCircle) {
  VehicleLimits lim;
  BicycleModel m(lim);
  EgoKinematics s;
  s.speed = 10;
  s.yaw = 0.5;
  for (int i = 0; i < 10; ++i) s = m.step(s, {0, 0, 0}, 0.1);
  EXPECT_NEAR(s.x, 10 * std::cos(0.5), 1e-9);
  EXPECT_NEAR(s.y, 10 * std::sin(0.5), 1e-9);
  // Constant steering: a circle of radius L / tan(delta) around a fixed centre.
  EgoKinematics c;
  c.speed = 5;
  c.steer = 0.2;
  const double radius = lim.wheelbase_m / std::tan(0.2);
  for (int i = 0; i < 400; ++i) {
    c = m.step(c, {0, 0, 0.2}, 0.05);
    EXPECT_NEAR(std::hypot(c.x, c.y - radius), radius, 1e-3);
  }
  EXPECT_NEAR(c.yaw_rate, 5 * std::tan(0.2) / lim.wheelbase_m, 1e-12);
}

TEST(BicycleModel, BadLimitsAreNamed) {
  VehicleLimits lim;
  lim.wheelbase_m = -1;
  EXPECT_NE(lim.validate().find("wheelbase_m"), std::string::npos);
  lim = {};
  lim.max_steer_rad = 2;
  EXPECT_NE(lim.validate().find("max_steer_rad"), std::string::npos);
  EXPECT_TRUE(VehicleLimits{}.validate().empty());
}

TEST(Boxes, OverlapAndGap) {
  Box a{0, 0, 0, 4, 2};
  EXPECT_TRUE(boxes_overlap(a, Box{3.9, 0, 0, 4, 2}));
  EXPECT_FALSE(boxes_overlap(a, Box{4.1, 0, 0, 4, 2}));
  EXPECT_NEAR(box_gap(a, Box{5, 0, 0, 4, 2}), 1.0, 1e-12);
  EXPECT_NEAR(box_gap(a, Box{0, 3, 0, 4, 2}), 1.0, 1e-12);
  EXPECT_EQ(box_gap(a, Box{1, 1, 0.3, 4, 2}), 0.0);
  // Rotated 45 degrees: corner to edge. Axis-aligned bounds would overlap, the boxes do not.
  const Box r{3.6, 2.6, kPi / 4, 4, 2};
  EXPECT_FALSE(boxes_overlap(a, r));
  EXPECT_GT(box_gap(a, r), 0.0);
  EXPECT_TRUE(boxes_overlap(a, Box{3.0, 2.0, kPi / 4, 4, 2}));
}

TEST(Polyline, ProjectionIsSignedAndExtendsBeyondTheEnds) {
  const Polyline p = Polyline::from_points({0, 10, 10}, {0, 0, 10});
  EXPECT_DOUBLE_EQ(p.length(), 20);
  Projection q = project(p, 5, 1);
  EXPECT_NEAR(q.s, 5, 1e-12);
  EXPECT_NEAR(q.lateral, 1, 1e-12);
  q = project(p, 11, 5);
  EXPECT_NEAR(q.s, 15, 1e-12);
  EXPECT_NEAR(q.lateral, -1, 1e-12) << "right of the northbound leg";
  q = project(p, 10, 13);
  EXPECT_NEAR(q.s, 23, 1e-12);
  EXPECT_NEAR(q.distance, 3, 1e-12);
  double x, y, h;
  point_at(p, 15, x, y, h);
  EXPECT_NEAR(x, 10, 1e-12);
  EXPECT_NEAR(y, 5, 1e-12);
  EXPECT_NEAR(h, kPi / 2, 1e-12);
}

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

TEST(Angles, NavigationalDegrees) {
  EXPECT_NEAR(nav_deg_to_yaw(0), kPi / 2, 1e-12);
  EXPECT_NEAR(nav_deg_to_yaw(90), 0, 1e-12);
  EXPECT_NEAR(yaw_to_nav_deg(kPi), 270, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
}

}  // namespace
}  // namespace iahrl::sim
