// Reference paths on the five task networks: inside the route's lanes, curvature below the
// vehicle's limit, lateral deviation reported, deterministic; bad requests get a clear status.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "route_planner.hpp"
#include "iahrl/driving/lane_map.hpp"
#include "sumo_env.hpp"

namespace iahrl::route {
namespace {

struct TaskMap {
  std::vector<driving::LaneInfo> lanes;
  RouteRequest request;
};

TaskMap setup_for(const std::string& task, uint64_t seed = 1) {
  sim::EnvConfig c;
  c.task = sim::find_task(task).value();
  c.task.spawn_count = 0;
  sim::SumoEnv env(c);
  env.reset(seed);
  TaskMap s;
  s.lanes = env.lanes();
  const auto& t = env.task();
  s.request.corridor =
      c.task.lane_change ? std::vector<int64_t>{t.route_lanes.front()} : t.route_lanes;
  s.request.start = t.start;
  s.request.goal = t.goal;
  if (c.task.lane_change) {  // keep-lane reference: the goal's station on the start lane
    const auto& lane = s.lanes[static_cast<std::size_t>(t.route_lanes.front())].centre;
    const driving::Projection p = driving::project(lane, t.goal.x, t.goal.y);
    driving::point_at(lane, p.s, s.request.goal.x, s.request.goal.y, s.request.goal.yaw);
  }
  s.request.seed = seed;
  return s;
}

class EachTask : public ::testing::TestWithParam<std::string> {};

TEST_P(EachTask, PlansAValidSmoothReference) {
  TaskMap s = setup_for(GetParam());
  s.request.lanes = &s.lanes;
  RoutePlannerConfig cfg;
  const RouteResult r = plan_route(s.request, cfg);
  ASSERT_EQ(r.status, RouteStatus::kOk) << to_string(r.status) << ": " << r.message;
  ASSERT_GE(r.line.s.size(), 20u);
  EXPECT_LT(r.line.max_abs_curvature, cfg.max_curvature_1pm);
  for (std::size_t i = 0; i < r.line.s.size(); ++i) {
    ASSERT_TRUE(footprint_inside(s.lanes, s.request.corridor, cfg.vehicle, cfg.lane_margin_m,
                                 {r.line.x[i], r.line.y[i], r.line.yaw[i]}))
        << "point " << i;
    if (i > 0 && i + 1 < r.line.s.size()) {
      EXPECT_NEAR(r.line.s[i] - r.line.s[i - 1], cfg.spacing_m, 0.01) << "arc-length spacing";
    }
  }
  EXPECT_NEAR(r.line.x.front(), s.request.start.x, 1e-6);
  EXPECT_NEAR(r.line.y.back(), s.request.goal.y, 0.6);
  EXPECT_LT(r.max_lateral_deviation_m, 1.6) << "within the lane: " << r.message;
  EXPECT_LT(r.mean_lateral_deviation_m, 0.25) << r.message;
  std::printf("%s: %s, %lld samples, %.3f s\n", GetParam().c_str(), r.message.c_str(),
              static_cast<long long>(r.iterations), r.plan_seconds);
  const RouteResult again = plan_route(s.request, cfg);
  EXPECT_EQ(again.line.x, r.line.x) << "same request and seed, same path";
  EXPECT_EQ(again.line.y, r.line.y);
}

INSTANTIATE_TEST_SUITE_P(Tasks, EachTask,
                         ::testing::Values("three_way", "four_way", "five_way", "roundabout",
                                           "lane_change"));

TEST(RoutePlanner, BadRequestsGetAStatus) {
  TaskMap s = setup_for("four_way");
  s.request.lanes = &s.lanes;
  RoutePlannerConfig cfg;
  RouteRequest off_road = s.request;
  off_road.goal.y += 30;  // beside the road
  EXPECT_EQ(plan_route(off_road, cfg).status, RouteStatus::kInvalidGoal);
  RouteRequest bad_start = s.request;
  bad_start.start.yaw += 1.2;  // across the lane: the footprint sticks out
  EXPECT_EQ(plan_route(bad_start, cfg).status, RouteStatus::kInvalidStart);
  std::vector<driving::LaneInfo> none;
  RouteRequest empty = s.request;
  empty.lanes = &none;
  const RouteResult e = plan_route(empty, cfg);
  EXPECT_EQ(e.status, RouteStatus::kEmptyMap);
  EXPECT_NE(e.message.find("empty"), std::string::npos);
  RouteRequest tight = s.request;
  cfg.max_iterations = 3;
  cfg.attempts = 1;
  const RouteResult t = plan_route(tight, cfg);
  EXPECT_EQ(t.status, RouteStatus::kNoSolution);
  EXPECT_NE(t.message.find("no path within 3 samples"), std::string::npos) << t.message;
  EXPECT_TRUE(t.line.s.empty()) << "never a silent straight line";
}

// Planning ahead changes when a route is planned, never which: a prefetched request gets the
// route plan_route gives it, anything else is planned then, and a prefetch can be abandoned.
TEST(RoutePlanner, APrefetchHandsOverExactlyThePlanOfItsRequest) {
  TaskMap s = setup_for("three_way");
  s.request.lanes = &s.lanes;
  RoutePlannerConfig cfg;
  RouteRequest next = s.request;
  next.seed = 2;
  const RouteResult direct = plan_route(next, cfg);
  ASSERT_EQ(direct.status, RouteStatus::kOk) << direct.message;

  RoutePlanner planner(cfg);
  planner.prefetch(next);
  const RouteResult ahead = planner.plan(next);
  EXPECT_TRUE(ahead.planned_ahead);
  EXPECT_EQ(ahead.status, RouteStatus::kOk);
  EXPECT_EQ(ahead.line.x, direct.line.x) << "the same route the seed gets without a prefetch";
  EXPECT_EQ(ahead.line.y, direct.line.y);
  EXPECT_EQ(ahead.attempts_used, direct.attempts_used);
  EXPECT_EQ(planner.stats().hits, 1);

  // Another seed, another map: planned then, and still the route of that request.
  planner.prefetch(next);
  RouteRequest other = next;
  other.seed = 3;
  const RouteResult missed = planner.plan(other);
  EXPECT_FALSE(missed.planned_ahead);
  EXPECT_EQ(missed.line.x, plan_route(other, cfg).line.x);
  std::vector<driving::LaneInfo> moved = s.lanes;
  moved[static_cast<std::size_t>(next.corridor.front())].width += 0.5;
  planner.prefetch(next);
  RouteRequest on_moved = next;
  on_moved.lanes = &moved;
  EXPECT_FALSE(planner.plan(on_moved).planned_ahead) << "a changed map is not the prefetched one";
  EXPECT_EQ(planner.stats().misses, 2);
  EXPECT_EQ(planner.stats().prefetches, 3);
  EXPECT_FALSE(planner.plan(next).planned_ahead) << "a prefetch is handed over once";

  // A prefetch cut short by the wall-time guard depends on timing: it is planned again.
  RoutePlannerConfig hasty = cfg;
  hasty.time_limit_s = 1e-9;
  hasty.attempts = 1;
  EXPECT_TRUE(plan_route(next, hasty).guard_fired);
  RoutePlanner rushed(hasty);
  rushed.prefetch(next);
  const RouteResult again = rushed.plan(next);
  EXPECT_FALSE(again.planned_ahead);
  EXPECT_TRUE(again.guard_fired);
  EXPECT_EQ(rushed.stats().hits, 0);
  EXPECT_EQ(rushed.stats().misses, 1);
  EXPECT_FALSE(direct.guard_fired);
}

TEST(RoutePlanner, APlanInProgressCanBeCancelled) {
  TaskMap s = setup_for("roundabout");
  s.request.lanes = &s.lanes;
  RoutePlannerConfig cfg;
  const std::atomic<bool> cancelled{true};
  const RouteResult r = plan_route(s.request, cfg, &cancelled);
  EXPECT_EQ(r.status, RouteStatus::kNoSolution);
  EXPECT_EQ(r.message, "cancelled");
  EXPECT_TRUE(r.line.s.empty());
  // An unsolvable request with a huge budget: destroying the planner stops it (the test would
  // otherwise run into ctest's timeout, 8 x 10^8 samples later).
  cfg.max_iterations = 200000000;
  cfg.time_limit_s = 1e6;
  RouteRequest unreachable = s.request;  // the first and last lanes without those between
  ASSERT_GE(unreachable.corridor.size(), 3u);
  unreachable.corridor = {unreachable.corridor.front(), unreachable.corridor.back()};
  RoutePlannerConfig small = cfg;
  small.max_iterations = 300;
  small.attempts = 1;
  const RouteResult searched = plan_route(unreachable, small);
  ASSERT_EQ(searched.status, RouteStatus::kNoSolution) << searched.message;
  ASSERT_NE(searched.message.find("no path within 300 samples"), std::string::npos)
      << "a search that runs out of samples, not a rejected request: " << searched.message;
  {
    RoutePlanner planner(cfg);
    planner.prefetch(unreachable);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  SUCCEED();
}

TEST(Spline, ReproducesACircleAndItsCurvature) {
  std::vector<double> x, y;
  for (int i = 0; i <= 60; ++i) {
    x.push_back(20 * std::cos(i * driving::kPi / 60));
    y.push_back(20 * std::sin(i * driving::kPi / 60));
  }
  const ReferenceLine l = spline_resample(x, y, 0.5);
  for (std::size_t i = 10; i + 10 < l.s.size(); ++i) {
    EXPECT_NEAR(std::hypot(l.x[i], l.y[i]), 20, 1e-3);
    EXPECT_NEAR(l.curvature[i], 1.0 / 20, 1e-3);
  }
  EXPECT_NEAR(l.s.back(), 20 * driving::kPi, 0.5);
}

}  // namespace
}  // namespace iahrl::route

// The component in the harness: the task and map of a real episode in, the reference out.
#include "iahrl/testing/harness.hpp"
#include "iahrl_msgs/msg/lane_map.hpp"
#include "iahrl_msgs/msg/reference_path.hpp"
#include "iahrl_msgs/msg/task_info.hpp"
#include "nav_msgs/msg/path.hpp"

namespace iahrl::route {
namespace {

using namespace std::chrono_literals;
namespace msg = iahrl_msgs::msg;

void to_msgs(const std::string& task, msg::LaneMap& map, msg::TaskInfo& info) {
  sim::EnvConfig c;
  c.task = sim::find_task(task).value();
  c.task.spawn_count = 0;
  sim::SumoEnv env(c);
  env.reset(9);
  map = iahrl::driving::lanes_to_msg(env.lanes());
  const auto& t = env.task();
  info.task(task);
  info.seed(9);
  info.route_lanes(t.route_lanes);
  info.target_lane(t.target_lane);
  auto pose = [](geometry_msgs::msg::Pose& p, const driving::Pose2& q) {
    p.position().x(q.x);
    p.position().y(q.y);
    p.orientation().z(std::sin(q.yaw / 2));
    p.orientation().w(std::cos(q.yaw / 2));
  };
  pose(info.start(), t.start);
  pose(info.goal(), t.goal);
}

class RoutePlannerComponent : public testing::ComponentHarness {};

TEST_F(RoutePlannerComponent, PublishesTheReferenceAndAPathForRosTools) {
  auto& refs = inbox<msg::ReferencePath>("/route/reference", {graph::Qos::latched(), {}, true});
  auto& paths = inbox<nav_msgs::msg::Path>("/route/path", {graph::Qos::latched(), {}, false});
  auto& targets =
      inbox<msg::ReferencePath>("/route/target_lane", {graph::Qos::latched(), {}, true});
  auto map_pub = publisher<msg::LaneMap>("/sim/map", graph::Qos::latched());
  auto task_pub = publisher<msg::TaskInfo>("/sim/task", graph::Qos::latched());
  msg::LaneMap map;
  msg::TaskInfo info;
  to_msgs("lane_change", map, info);
  map_pub.publish(map);
  task_pub.publish(info);
  load("route::OmplRoutePlanner", "route");
  ASSERT_TRUE(refs.wait(1));
  ASSERT_TRUE(paths.wait(1));
  ASSERT_TRUE(targets.wait(1)) << "the lane change also gets its target lane";
  const msg::ReferencePath r = refs.samples()[0];
  EXPECT_EQ(r.status(), msg::ReferencePath_Constants::STATUS_OK);
  EXPECT_GT(r.point_count(), 100u);
  EXPECT_EQ(paths.samples()[0].poses().size(), r.point_count());
  EXPECT_EQ(paths.samples()[0].header().frame_id(), "map");
  const msg::ReferencePath t = targets.samples()[0];
  EXPECT_EQ(t.status(), msg::ReferencePath_Constants::STATUS_OK);
  EXPECT_NEAR(t.y_m()[10] - r.y_m()[10], 3.2, 0.05)
      << "the target lane is the next one to the left";
}

TEST_F(RoutePlannerComponent, TheNextEpisodeGetsItsSeedsRouteWhetherPlannedAheadOrNot) {
  auto& refs = inbox<msg::ReferencePath>("/route/reference", {graph::Qos::latched(), {}, true});
  auto map_pub = publisher<msg::LaneMap>("/sim/map", graph::Qos::latched());
  auto task_pub = publisher<msg::TaskInfo>("/sim/task", graph::Qos::latched());
  msg::LaneMap map;
  msg::TaskInfo info;
  to_msgs("four_way", map, info);
  map_pub.publish(map);
  task_pub.publish(info);
  load("route::OmplRoutePlanner", "route");
  ASSERT_TRUE(refs.wait(1));
  // Episode 1 with the next seed (planned ahead), episode 2 with a seed out of sequence.
  const std::vector<driving::LaneInfo> lanes = driving::lanes_from_msg(map);
  auto yaw = [](const geometry_msgs::msg::Quaternion& q) {  // as the component reads it
    return std::atan2(2 * (q.w() * q.z() + q.x() * q.y()), 1 - 2 * (q.y() * q.y() + q.z() * q.z()));
  };
  for (const auto& [episode, seed] : {std::pair<uint64_t, uint64_t>{1, 10}, {2, 40}}) {
    map.stamp().episode(episode);
    info.stamp().episode(episode);
    info.seed(seed);
    map_pub.publish(map);
    task_pub.publish(info);
    ASSERT_TRUE(refs.wait(episode + 1)) << "episode " << episode;
    const RouteRequest req = task_request(
        lanes, info.route_lanes(), info.target_lane(),
        {info.start().position().x(), info.start().position().y(), yaw(info.start().orientation())},
        {info.goal().position().x(), info.goal().position().y(), yaw(info.goal().orientation())},
        seed);
    const RouteResult direct = plan_route(req, RoutePlannerConfig{});
    const msg::ReferencePath r = refs.samples()[episode];
    ASSERT_EQ(r.stamp().episode(), episode);
    ASSERT_EQ(r.point_count(), direct.line.s.size()) << "seed " << seed;
    for (std::size_t i = 0; i < direct.line.s.size(); ++i) {
      ASSERT_EQ(r.x_m()[i], direct.line.x[i]) << "seed " << seed << ", point " << i;
      ASSERT_EQ(r.y_m()[i], direct.line.y[i]) << "seed " << seed << ", point " << i;
    }
  }
}

TEST_F(RoutePlannerComponent, AGoalOffTheRoadIsAnExplicitStatus) {
  auto& refs = inbox<msg::ReferencePath>("/route/reference", {graph::Qos::latched(), {}, true});
  auto map_pub = publisher<msg::LaneMap>("/sim/map", graph::Qos::latched());
  auto task_pub = publisher<msg::TaskInfo>("/sim/task", graph::Qos::latched());
  msg::LaneMap map;
  msg::TaskInfo info;
  to_msgs("four_way", map, info);
  info.goal().position().y(info.goal().position().y() + 25);
  map_pub.publish(map);
  task_pub.publish(info);
  load("route::OmplRoutePlanner", "route");
  ASSERT_TRUE(refs.wait(1));
  EXPECT_EQ(refs.samples()[0].status(), msg::ReferencePath_Constants::STATUS_INVALID_GOAL);
  EXPECT_EQ(refs.samples()[0].point_count(), 0u) << "no silent straight line";
}

}  // namespace
}  // namespace iahrl::route
