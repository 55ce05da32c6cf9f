// The driving core: the ego model's limits, boxes, polylines, angles, the road map's message.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "iahrl/driving/checks.hpp"
#include "iahrl/driving/core.hpp"
#include "iahrl/driving/lane_map.hpp"

namespace iahrl::driving {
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

TEST(Angles, NavigationalDegrees) {
  EXPECT_NEAR(nav_deg_to_yaw(0), kPi / 2, 1e-12);
  EXPECT_NEAR(nav_deg_to_yaw(90), 0, 1e-12);
  EXPECT_NEAR(yaw_to_nav_deg(kPi), 270, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
}

TEST(EndReasons, WireValuesMapToTheEnumAndItsNames) {
  EXPECT_EQ(end_reason_of(0), EndReason::kNone);
  EXPECT_EQ(end_reason_of(1), EndReason::kSuccess);
  EXPECT_EQ(end_reason_of(5), EndReason::kAborted);
  EXPECT_STREQ(to_string(end_reason_of(4)), "off_route");
  EXPECT_THROW(end_reason_of(6), std::invalid_argument);
  EXPECT_THROW(end_reason_of(255), std::invalid_argument);
}

TEST(TurnSignals, EachIndicatorAllowsItsSideTheHazardLightsStraightOn) {
  using T = Turn;
  const std::vector<T> all{T::kUnknown, T::kStraight,  T::kLeft,      T::kPartLeft,
                           T::kRight,   T::kPartRight, T::kTurnaround};
  auto allowed = [&](TurnSignal s) {
    std::vector<T> out;
    for (T t : all)
      if (signal_allows(s, t)) out.push_back(t);
    return out;
  };
  EXPECT_EQ(allowed(TurnSignal::kLeft), (std::vector<T>{T::kLeft, T::kPartLeft, T::kTurnaround}));
  EXPECT_EQ(allowed(TurnSignal::kRight), (std::vector<T>{T::kRight, T::kPartRight}));
  EXPECT_EQ(allowed(TurnSignal::kNone), (std::vector<T>{T::kStraight}));
  EXPECT_EQ(allowed(TurnSignal::kBoth), (std::vector<T>{T::kStraight})) << "hazard lights";
}

TEST(LaneMap, RoundTripsEveryField) {
  LaneInfo a;
  a.id = "e1_0";
  a.edge = "e1";
  a.internal = true;
  a.width = 3.2;
  a.speed_limit = 13.89;
  a.centre = Polyline::from_points({0, 3, 3}, {0, 0, 4});
  a.successors = {1, 2};
  a.turns = {Turn::kPartLeft, Turn::kTurnaround};
  LaneInfo b;
  b.id = "e2_0";
  b.centre = Polyline::from_points({5, 6}, {1, 1});
  const auto msg = lanes_to_msg({a, b});
  ASSERT_EQ(msg.lanes().size(), 2u);
  EXPECT_EQ(msg.lanes()[0].centerline().size(), 3u);
  const auto back = lanes_from_msg(msg);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].id, "e1_0");
  EXPECT_EQ(back[0].edge, "e1");
  EXPECT_TRUE(back[0].internal);
  EXPECT_DOUBLE_EQ(back[0].width, 3.2);
  EXPECT_DOUBLE_EQ(back[0].speed_limit, 13.89);
  EXPECT_EQ(back[0].successors, (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(back[0].turns, (std::vector<Turn>{Turn::kPartLeft, Turn::kTurnaround}));
  EXPECT_TRUE(back[1].turns.empty()) << "no turns named: none made up";
  EXPECT_EQ(back[0].centre.x, a.centre.x);
  EXPECT_EQ(back[0].centre.y, a.centre.y);
  EXPECT_DOUBLE_EQ(back[0].centre.length(), 7.0) << "arc length rebuilt from the points";
  EXPECT_FALSE(back[1].internal);
  EXPECT_TRUE(lanes_from_msg(lanes_to_msg({})).empty());
}

// What a malformed or hostile peer may send: NaN and infinities, counts over capacity, indices
// past an array. Each is named; a well-formed message passes.
TEST(Checks, EveryDrivingMessageIsCheckedForCountsAndFiniteNumbers) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  iahrl_msgs::msg::EgoState ego{};
  ego.length_m(4.5);
  EXPECT_EQ(check(ego), std::nullopt);
  ego.speed_mps(nan);
  EXPECT_EQ(check(ego), "speed_mps is not finite");
  ego.speed_mps(1.0);
  ego.width_m(-1.0);
  EXPECT_EQ(check(ego), "a negative dimension");

  iahrl_msgs::msg::ObjectArray objects{};
  objects.count(65);
  EXPECT_EQ(check(objects), "count 65 over capacity");
  objects.count(2);
  objects.objects()[1].y_m(-inf);
  EXPECT_EQ(check(objects), "objects[1]: y_m is not finite");
  objects.count(1);
  EXPECT_EQ(check(objects), std::nullopt) << "only the first count objects are read";
  objects.objects()[0].turn_signal(iahrl_msgs::msg::ObjectState_Constants::TURN_SIGNAL_BOTH);
  EXPECT_EQ(check(objects), std::nullopt);
  objects.objects()[0].turn_signal(4);
  EXPECT_EQ(check(objects), "objects[0]: turn_signal 4 is none of TURN_SIGNAL_*");
  objects.objects()[0].turn_signal(0);

  iahrl_msgs::msg::PredictedObjects pred{};
  pred.count(1);
  pred.objects()[0].point_count(33);
  EXPECT_EQ(check(pred), "objects[0]: point_count over capacity");
  pred.objects()[0].point_count(3);
  pred.objects()[0].x_m()[2] = nan;
  EXPECT_EQ(check(pred), "objects[0]: x_m[2] is not finite");
  pred.objects()[0].x_m()[2] = 0.0;
  pred.objects()[0].x_m()[3] = nan;
  EXPECT_EQ(check(pred), std::nullopt) << "points past point_count are not read";

  iahrl_msgs::msg::Behaviors behaviors{};
  behaviors.count(2);
  behaviors.items()[1].point_count(81);
  EXPECT_EQ(check(behaviors), "items[1]: point_count over capacity");
  behaviors.items()[1].point_count(1);
  behaviors.items()[1].curvature_1pm()[0] = inf;
  EXPECT_EQ(check(behaviors), "items[1]: curvature_1pm[0] is not finite");
  behaviors.count(5);
  EXPECT_EQ(check(behaviors), "count 5 over capacity");

  iahrl_msgs::msg::StepResult step{};
  EXPECT_EQ(check(step), std::nullopt);
  step.reason(9);
  EXPECT_EQ(check(step), "an unknown reason");
  step.reason(0);
  step.reward(nan);
  EXPECT_EQ(check(step), "reward is not finite");

  iahrl_msgs::msg::ControlCommand command{};
  EXPECT_EQ(check(command), std::nullopt);
  command.steering_rad(inf);
  EXPECT_EQ(check(command), "steering_rad is not finite");
  step.reward(0);
  step.reason(iahrl_msgs::msg::StepResult_Constants::REASON_ABORTED);
  EXPECT_EQ(check(step), std::nullopt) << "aborted is a reason of its own";
}

TEST(Checks, DecisionsReferencesMapsAndTasks) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  iahrl_msgs::msg::Decision decision{};
  EXPECT_EQ(check(decision), std::nullopt);
  decision.behavior().point_count(1000);
  EXPECT_EQ(check(decision), "behavior: point_count over capacity");

  iahrl_msgs::msg::ReferencePath ref{};
  ref.point_count(3);
  EXPECT_EQ(check(ref), std::nullopt);
  ref.y_m()[2] = nan;
  EXPECT_EQ(check(ref), "y_m[2] is not finite");
  ref.point_count(2);
  EXPECT_EQ(check(ref), std::nullopt) << "points past point_count are not read";
  ref.point_count(513);
  EXPECT_EQ(check(ref), "point_count over capacity");

  iahrl_msgs::msg::LaneMap map;
  map.lanes().resize(2);
  map.lanes()[0].successors({1});
  map.lanes()[1].centerline().resize(2);
  EXPECT_EQ(check(map), std::nullopt);
  map.lanes()[1].successors({2});
  EXPECT_EQ(check(map), "lanes[1]: successors[0] = 2 is no lane");
  map.lanes()[1].successors({-1});
  EXPECT_EQ(check(map), "lanes[1]: successors[0] = -1 is no lane");
  map.lanes()[1].successors({});
  map.lanes()[0].successor_turns({iahrl_msgs::msg::Lane_Constants::TURN_LEFT});
  EXPECT_EQ(check(map), std::nullopt);
  map.lanes()[0].successor_turns({7});
  EXPECT_EQ(check(map), "lanes[0]: successor_turns[0] = 7 is none of TURN_*");
  map.lanes()[0].successor_turns({1, 1});
  EXPECT_EQ(check(map), "lanes[0]: successor_turns: 2 for 1 successors");
  map.lanes()[0].successor_turns({});
  map.lanes()[1].centerline()[1].x(nan);
  EXPECT_EQ(check(map), "lanes[1]: centerline[1] is not finite");

  iahrl_msgs::msg::TaskInfo task;
  task.action_count(2);
  task.route_lanes({0, 3});
  task.target_lane(-1);
  EXPECT_EQ(check(task), std::nullopt);
  task.action_count(5);
  EXPECT_EQ(check(task), "action_count 5 over capacity");
  task.action_count(2);
  task.route_lanes({0, -3});
  EXPECT_EQ(check(task), "route_lanes[1] is negative");
  task.route_lanes({});
  task.target_lane(-2);
  EXPECT_EQ(check(task), "target_lane below -1");
  task.target_lane(0);
  task.goal().position().y(nan);
  EXPECT_EQ(check(task), "goal.y is not finite");
}

}  // namespace
}  // namespace iahrl::driving
