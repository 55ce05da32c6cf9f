// Predictions against the analytic answer on straight and curved lanes, the noise statistics,
// ordering and the padding mask, relevance on a real junction, and the component in the harness.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "iahrl/driving/lane_map.hpp"
#include "iahrl/testing/harness.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/lane_map.hpp"
#include "iahrl_msgs/msg/object_array.hpp"
#include "iahrl_msgs/msg/predicted_objects.hpp"
#include "iahrl_msgs/msg/task_info.hpp"
#include "predictor.hpp"
#include "sumo_env.hpp"

namespace iahrl::perception {
namespace {

using namespace std::chrono_literals;

driving::LaneInfo straight_lane(double y, double x0 = 0, double x1 = 200) {
  driving::LaneInfo l;
  l.width = 3.2;
  l.centre = driving::Polyline::from_points({x0, x1}, {y, y});
  return l;
}

driving::LaneInfo arc_lane(double radius, int n = 200) {
  driving::LaneInfo l;
  l.width = 3.2;
  std::vector<double> x, y;
  for (int i = 0; i <= n; ++i) {
    const double a = -driving::kPi / 2 + driving::kPi * i / n;  // a half circle, counter-clockwise
    x.push_back(radius * std::cos(a));
    y.push_back(radius * std::sin(a));
  }
  l.centre = driving::Polyline::from_points(x, y);
  return l;
}

TEST(Predictor, StraightLaneConstantSpeedAndAcceleration) {
  PredictorConfig c;
  c.points = 6;
  c.dt_s = 0.5;
  Predictor p(c);
  p.set_map({straight_lane(0)});
  p.set_route({0});
  const Vehicle v{7, 0, 10, 0, 0, 8.0, 1.0, 4.5, 1.8};
  const Prediction a = p.predict_one(v);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(a.x[i], 10 + 8.0 * 0.5 * i, 1e-9);
    EXPECT_NEAR(a.y[i], 0, 1e-12);
    EXPECT_NEAR(a.speed[i], 8.0, 1e-12);
  }
  c.model = PredictorConfig::Model::kConstantAccel;
  Predictor q(c);
  q.set_map({straight_lane(0)});
  q.set_route({0});
  const Prediction b = q.predict_one(v);
  for (int i = 0; i < 6; ++i) {
    const double t = 0.5 * i;
    EXPECT_NEAR(b.x[i], 10 + 8.0 * t + 0.5 * t * t, 1e-9);
    EXPECT_NEAR(b.speed[i], 8.0 + t, 1e-12);
  }
  const Prediction stop = q.predict_one({7, 0, 10, 0, 0, 2.0, -2.0, 4.5, 1.8});
  EXPECT_NEAR(stop.x[5], 10 + 1.0, 1e-9) << "braking to a stop, never backwards";
  EXPECT_EQ(stop.speed[5], 0.0);
}

TEST(Predictor, CurvedLaneFollowsTheArc) {
  PredictorConfig c;
  c.points = 8;
  c.dt_s = 0.5;
  Predictor p(c);
  const double r = 20;
  p.set_map({arc_lane(r, 2000)});
  p.set_route({0});
  const Vehicle v{1, 0, 0, -r, 0, 6.0, 0, 4.5, 1.8};  // at the bottom, heading +x
  const Prediction a = p.predict_one(v);
  for (int i = 0; i < 8; ++i) {
    const double ang = -driving::kPi / 2 + 6.0 * 0.5 * i / r;
    EXPECT_NEAR(a.x[i], r * std::cos(ang), 2e-3) << i;
    EXPECT_NEAR(a.y[i], r * std::sin(ang), 2e-3) << i;
    if (i > 0) {
      EXPECT_NEAR(driving::wrap_angle(a.yaw[i] - (ang + driving::kPi / 2)), 0, 2e-3);
    }
  }
}

TEST(Predictor, OrderingMaskAndFewerVehiclesThanM) {
  PredictorConfig c;
  c.max_vehicles = 5;
  Predictor p(c);
  p.set_map({straight_lane(0), straight_lane(3.2)});  // the route lane and an adjacent one
  p.set_route({0});
  EXPECT_TRUE(p.relevant_lane(1));
  const std::vector<Vehicle> vs{{1, 1, 60, 3.2, 0, 5, 0, 4.5, 1.8},
                                {2, 1, 30, 3.2, 0, 5, 0, 4.5, 1.8},
                                {3, 0, 10, 0, 0, 5, 0, 4.5, 1.8},   // behind the ego on its lane
                                {4, 0, 45, 0, 0, 5, 0, 4.5, 1.8}};  // ahead on its lane
  const auto out = p.predict(20, 0, vs, 0);
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(out[0].id, 2u) << "nearest first";
  EXPECT_EQ(out[1].id, 4u);
  EXPECT_EQ(out[2].id, 1u);
  EXPECT_TRUE(out[0].valid && out[1].valid && out[2].valid);
  EXPECT_FALSE(out[3].valid) << "vehicle 3 is behind the ego on its own lane: not relevant";
  EXPECT_FALSE(out[4].valid);
  EXPECT_EQ(out[3].x.size(), 6u) << "padding has the same shape";
  EXPECT_EQ(out[3].x[0], 0.0);
}

TEST(Predictor, NoiseMeanAndStdForAFixedSeed) {
  PredictorConfig c;
  c.noise_sigma_m = 0.5;
  c.noise_seed = 42;
  c.points = 32;
  Predictor p(c);
  p.set_map({straight_lane(0)});
  p.set_route({0});
  PredictorConfig clean_cfg = c;
  clean_cfg.noise_sigma_m = 0;
  Predictor clean(clean_cfg);
  clean.set_map({straight_lane(0)});
  clean.set_route({0});
  const std::vector<Vehicle> vs{{1, 0, 50, 0, 0, 5, 0, 4.5, 1.8}};
  double sum = 0, sum2 = 0;
  int n = 0;
  for (uint64_t step = 0; step < 400; ++step) {
    const auto noisy = p.predict(0, 0, vs, step);
    const auto ref = clean.predict(0, 0, vs, step);
    for (std::size_t j = 0; j < 32; ++j) {
      for (double e : {noisy[0].x[j] - ref[0].x[j], noisy[0].y[j] - ref[0].y[j]}) {
        sum += e;
        sum2 += e * e;
        ++n;
      }
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(sd, 0.5, 0.01);
  EXPECT_EQ(p.predict(0, 0, vs, 7)[0].x, p.predict(0, 0, vs, 7)[0].x)
      << "same step and seed, same noise";
  EXPECT_NE(p.predict(0, 0, vs, 7)[0].x, p.predict(0, 0, vs, 8)[0].x);
}

TEST(Predictor, NoiseSigmaChangesLiveAndRefusesNegatives) {
  PredictorConfig c;
  c.noise_seed = 3;
  Predictor p(c);
  p.set_map({straight_lane(0)});
  p.set_route({0});
  const std::vector<Vehicle> vs{{1, 0, 50, 0, 0, 5, 0, 4.5, 1.8}};
  const auto clean = p.predict(0, 0, vs, 1)[0].x;
  EXPECT_NE(p.set_noise_sigma(-0.1), "");
  EXPECT_EQ(p.config().noise_sigma_m, 0.0);
  EXPECT_EQ(p.set_noise_sigma(0.3), "");
  EXPECT_NE(p.predict(0, 0, vs, 1)[0].x, clean);
  EXPECT_EQ(p.set_noise_sigma(0.0), "");
  EXPECT_EQ(p.predict(0, 0, vs, 1)[0].x, clean);
}

TEST(Predictor, RelevanceOnTheFourWayJunction) {
  sim::EnvConfig cfg;
  cfg.task = sim::find_task("four_way").value();
  cfg.task.spawn_count = 0;
  sim::SumoEnv env(cfg);
  env.reset(1);
  Predictor p(PredictorConfig{});
  p.set_map(env.lanes());
  p.set_route(env.task().route_lanes);
  auto lane = [&](const std::string& id) {
    for (std::size_t i = 0; i < env.lanes().size(); ++i)
      if (env.lanes()[i].id == id) return static_cast<int64_t>(i);
    return int64_t{-1};
  };
  EXPECT_TRUE(p.relevant_lane(lane("E_in_0"))) << "crosses the left turn";
  EXPECT_TRUE(p.relevant_lane(lane("W_in_0"))) << "crosses it too";
  EXPECT_TRUE(p.relevant_lane(lane("N_in_0"))) << "oncoming";
  EXPECT_FALSE(p.relevant_lane(lane("E_out_0"))) << "leaves the junction away from the route";
  EXPECT_FALSE(p.relevant_lane(lane("S_in_0"))) << "a route lane: only vehicles ahead count";
}

// SUMO's drivers signal the turn their route takes at the junction ahead. At every fork a vehicle
// approaches within 20 m of the junction (farther out SUMO may not have set the indicator yet),
// its route's next lane (the simulator's, privileged) is one of those the map's turns give to the
// signalled side, and where that is one lane the signals name it (but for a few late or stale
// indicators at the roundabout's exits: 3 of 935 on this seed). Where it is several (the
// five-way's right and partly right turns both signal right) the indicator cannot tell them apart.
TEST(Predictor, TheSignalsOfSumosDriversNameTheTurnTheirRoutesTake) {
  for (const char* task : {"three_way", "four_way", "five_way", "roundabout"}) {
    sim::EnvConfig cfg;
    cfg.task = sim::find_task(task).value();
    sim::SumoEnv env(cfg);
    env.reset(3);
    PredictorConfig c;
    c.paths = PredictorConfig::Paths::kSignals;
    Predictor p(c);
    p.set_map(env.lanes());
    p.set_route(env.task().route_lanes);
    const sim::Actuation stand{0.0, 1.0, 0.0};
    std::size_t near = 0, allowed = 0, single = 0, single_named = 0, named = 0;
    for (int i = 0; i < 300 && !env.step(stand).done; ++i) {
      for (const sim::ObjectObservation& o : env.objects()) {
        if (o.lane_index < 0 || o.next_lanes[0] < 0) continue;
        const auto& l = env.lanes()[static_cast<std::size_t>(o.lane_index)];
        if (l.internal || l.successors.size() < 2 || l.centre.length() - o.lane_s >= 20) continue;
        ASSERT_EQ(l.turns.size(), l.successors.size()) << task << ": " << l.id;
        std::vector<int64_t> ways;
        for (std::size_t k = 0; k < l.successors.size(); ++k)
          if (driving::signal_allows(o.turn_signal, l.turns[k])) ways.push_back(l.successors[k]);
        Vehicle v;
        v.lane_index = o.lane_index;
        v.turn_signal = o.turn_signal;
        const bool same = p.signalled_lanes(v)[0] == o.next_lanes[0];
        ++near;
        named += same;
        allowed += std::find(ways.begin(), ways.end(), o.next_lanes[0]) != ways.end();
        if (ways.size() == 1) {
          ++single;
          single_named += same;
        }
      }
    }
    std::printf(
        "%s: %zu fork approaches within 20 m; the route's lane is signalled at %zu, the "
        "signal allows one lane at %zu (named at %zu), the lane followed is the route's "
        "at %zu\n",
        task, near, allowed, single, single_named, named);
    EXPECT_GT(near, 20u) << task;
    EXPECT_GE(static_cast<double>(allowed), 0.95 * static_cast<double>(near)) << task;
    EXPECT_GE(static_cast<double>(single_named), 0.99 * static_cast<double>(single)) << task;
  }
}

// A fork: lane 0 runs east to x = 50, then lane 1 goes on east and lane 2 turns north. The ego's
// route is lane 3, crossing lane 2 at y = 60 and far from lane 1.
std::vector<driving::LaneInfo> fork() {
  std::vector<driving::LaneInfo> m{straight_lane(0, 0, 50), straight_lane(0, 50, 200),
                                   straight_lane(0), straight_lane(60, 20, 80)};
  m[2].centre = driving::Polyline::from_points({50, 50}, {0, 100});
  m[0].successors = {1, 2};
  return m;
}

TEST(Predictor, FollowsAVehiclesRouteWhereItNamesOneElseTheStraightestLane) {
  PredictorConfig c;
  c.points = 6;
  c.dt_s = 0.5;
  Vehicle v{7, 0, 40, 0, 0, 8.0, 0, 4.5, 1.8};  // 4 m per point
  v.next_lanes[0] = 2;
  for (const bool routes : {false, true}) {
    c.paths = routes ? PredictorConfig::Paths::kRoutes : PredictorConfig::Paths::kLanes;
    Predictor p(c);
    p.set_map(fork());
    p.set_route({3});
    const Prediction a = p.predict_one(v);
    for (int i = 3; i < 6; ++i) {  // past the fork: 52, 56, 60 m along
      const double past = 4.0 * i - 10;
      EXPECT_NEAR(a.x[i], routes ? 50 : 50 + past, 1e-9) << "routes " << routes << ", point " << i;
      EXPECT_NEAR(a.y[i], routes ? past : 0, 1e-9) << "routes " << routes << ", point " << i;
    }
  }
  c.paths = PredictorConfig::Paths::kRoutes;
  Predictor p(c);
  p.set_map(fork());
  p.set_route({3});
  Vehicle odd = v;
  odd.next_lanes[0] = 3;  // not a successor of lane 0: ignored, the straightest lane instead
  EXPECT_NEAR(p.predict_one(odd).y[5], 0, 1e-9);
  odd.next_lanes[0] = 99;  // no such lane
  EXPECT_NEAR(p.predict_one(odd).y[5], 0, 1e-9);
}

TEST(Predictor, AVehicleWhoseRouteStaysAwayFromTheEgosIsNotRelevant) {
  Vehicle straight_on{7, 0, 40, 0, 0, 8.0, 0, 4.5, 1.8}, turning = straight_on,
                                                         unknown = straight_on;
  straight_on.next_lanes[0] = 1;
  turning.id = 8;
  turning.next_lanes[0] = 2;
  unknown.id = 9;
  for (const bool routes : {false, true}) {
    PredictorConfig c;
    c.paths = routes ? PredictorConfig::Paths::kRoutes : PredictorConfig::Paths::kLanes;
    Predictor p(c);
    p.set_map(fork());
    p.set_route({3});
    std::vector<uint64_t> ids;
    for (const Prediction& x : p.predict(50, 60, {straight_on, turning, unknown}, 0))
      if (x.valid) ids.push_back(x.id);
    // by its lane every vehicle on lane 0 counts (it leads to lane 2, which crosses the route);
    // by its route the one going straight on does not, the one that names none still does
    EXPECT_EQ(ids, routes ? std::vector<uint64_t>({8, 9}) : std::vector<uint64_t>({7, 8, 9}))
        << "routes " << routes;
    // On the ego's own route (lanes 0 and 1) only a vehicle ahead of it counts, routes or not.
    p.set_route({0, 1});
    Vehicle behind{1, 0, 10, 0, 0, 8.0, 0, 4.5, 1.8}, ahead{2, 0, 40, 0, 0, 8.0, 0, 4.5, 1.8};
    behind.next_lanes[0] = ahead.next_lanes[0] = 1;
    ids.clear();
    for (const Prediction& x : p.predict(25, 0, {behind, ahead}, 0))
      if (x.valid) ids.push_back(x.id);
    EXPECT_EQ(ids, std::vector<uint64_t>({2})) << "routes " << routes;
  }
}

// A junction's three ways on: lane 0 runs east to x = 50, then lane 1 goes on east, lane 2 turns
// north and lane 3 south; each is followed by a lane of its own (4, 5, 6), and lane 5 forks again
// (to 7 straight on, 8 to the left). The ego's route, lane 9, crosses lane 2 at y = 60.
std::vector<driving::LaneInfo> junction() {
  std::vector<driving::LaneInfo> m{straight_lane(0, 0, 50)};
  auto line = [&](std::vector<double> x, std::vector<double> y) {
    driving::LaneInfo l = straight_lane(0);
    l.centre = driving::Polyline::from_points(x, y);
    m.push_back(l);
  };
  line({50, 120}, {0, 0});      // 1 east
  line({50, 50}, {0, 30});      // 2 north
  line({50, 50}, {0, -30});     // 3 south
  line({120, 200}, {0, 0});     // 4
  line({50, 50}, {30, 100});    // 5
  line({50, 50}, {-30, -100});  // 6
  line({50, 50}, {100, 200});   // 7 north on
  line({50, 0}, {100, 100});    // 8 west
  line({20, 80}, {60, 60});     // 9 the route
  m[0].successors = {1, 2, 3};
  m[1].successors = {4};
  m[2].successors = {5};
  m[3].successors = {6};
  m[5].successors = {7, 8};
  return m;
}

TEST(Predictor, TheTurnSignalNamesTheTurnAtTheNextJunctionOnly) {
  PredictorConfig c;
  c.paths = PredictorConfig::Paths::kSignals;
  Predictor p(c);
  p.set_map(junction());
  p.set_route({9});
  Vehicle v{7, 0, 40, 0, 0, 8.0, 0, 4.5, 1.8};
  auto path = [&](driving::TurnSignal s) {
    v.turn_signal = s;
    const driving::NextLanes n = p.signalled_lanes(v);
    std::vector<int64_t> out;
    for (int64_t l : n)
      if (l >= 0) out.push_back(l);
    return out;
  };
  // the signal decides the junction ahead; the later fork is taken straight on (7, not 8)
  EXPECT_EQ(path(driving::TurnSignal::kLeft), (std::vector<int64_t>{2, 5, 7}));
  EXPECT_EQ(path(driving::TurnSignal::kRight), (std::vector<int64_t>{3, 6}));
  EXPECT_EQ(path(driving::TurnSignal::kNone), (std::vector<int64_t>{1, 4}));
  EXPECT_EQ(path(driving::TurnSignal::kBoth), (std::vector<int64_t>{1, 4})) << "hazard lights";
  // With the map's turns the names decide, not the geometry; of two turns the signal allows, the
  // one that meets the ego's route (lane 2 leads to lane 5, which crosses it).
  std::vector<driving::LaneInfo> named = junction();
  named[0].turns = {driving::Turn::kRight, driving::Turn::kPartRight, driving::Turn::kStraight};
  p.set_map(named);
  EXPECT_EQ(path(driving::TurnSignal::kRight), (std::vector<int64_t>{2, 5, 7}));
  EXPECT_EQ(path(driving::TurnSignal::kNone), (std::vector<int64_t>{3, 6}));
  EXPECT_EQ(path(driving::TurnSignal::kLeft), (std::vector<int64_t>{2, 5, 7}))
      << "no left turn named: the geometry";
  // inside a junction the signal shows the turn being made: the fork after it goes straight
  std::vector<driving::LaneInfo> inside = junction();
  inside[5].internal = true;
  p.set_map(inside);
  v.lane_index = 5;
  v.x = 50;
  v.y = 40;
  EXPECT_EQ(path(driving::TurnSignal::kLeft), (std::vector<int64_t>{7}));
  v.lane_index = 99;  // not on the map: nothing known
  EXPECT_TRUE(path(driving::TurnSignal::kLeft).empty());
  // the prediction follows the signalled lane: 4 m per point, the fork 10 m ahead
  v = Vehicle{7, 0, 40, 0, 0, 8.0, 0, 4.5, 1.8};
  v.turn_signal = driving::TurnSignal::kLeft;
  p.set_map(junction());
  const Prediction a = p.predict_one(v);
  EXPECT_NEAR(a.x[5], 50, 1e-9);
  EXPECT_NEAR(a.y[5], 4.0 * 5 - 10, 1e-9);
}

TEST(Predictor, LanesAndRoutesIgnoreTheTurnSignal) {
  for (const auto paths : {PredictorConfig::Paths::kLanes, PredictorConfig::Paths::kRoutes}) {
    PredictorConfig c;
    c.paths = paths;
    Predictor p(c);
    p.set_map(junction());
    p.set_route({9});
    Vehicle v{7, 0, 40, 0, 0, 8.0, 0, 4.5, 1.8};
    const auto plain = p.predict(50, 60, {v}, 0);
    for (const auto s :
         {driving::TurnSignal::kLeft, driving::TurnSignal::kRight, driving::TurnSignal::kBoth}) {
      v.turn_signal = s;
      const auto signalled = p.predict(50, 60, {v}, 0);
      ASSERT_EQ(signalled.size(), plain.size());
      for (std::size_t i = 0; i < plain.size(); ++i) {
        EXPECT_EQ(signalled[i].valid, plain[i].valid) << to_string(paths);
        EXPECT_EQ(signalled[i].x, plain[i].x) << to_string(paths);
        EXPECT_EQ(signalled[i].y, plain[i].y) << to_string(paths);
      }
    }
  }
}

TEST(Predictor, WithSignalsAVehicleIsRelevantWhenTheSignalledPathComesNearTheRoute) {
  Vehicle left{7, 0, 40, 0, 0, 8.0, 0, 4.5, 1.8}, right = left, none = left;
  left.turn_signal = driving::TurnSignal::kLeft;
  right.id = 8;
  right.turn_signal = driving::TurnSignal::kRight;
  none.id = 9;
  for (const auto paths : {PredictorConfig::Paths::kLanes, PredictorConfig::Paths::kSignals}) {
    PredictorConfig c;
    c.paths = paths;
    Predictor p(c);
    p.set_map(junction());
    p.set_route({9});
    std::vector<uint64_t> ids;
    for (const Prediction& x : p.predict(50, 60, {left, right, none}, 0))
      if (x.valid) ids.push_back(x.id);
    // by its lane every vehicle on lane 0 counts (it leads to lane 5, which crosses the route);
    // by its signals only the one turning left, towards lane 5
    EXPECT_EQ(ids, paths == PredictorConfig::Paths::kSignals ? std::vector<uint64_t>({7})
                                                             : std::vector<uint64_t>({7, 8, 9}))
        << to_string(paths);
  }
}

TEST(Predictor, PathsByName) {
  for (const auto p : {PredictorConfig::Paths::kLanes, PredictorConfig::Paths::kRoutes,
                       PredictorConfig::Paths::kSignals}) {
    PredictorConfig::Paths q = PredictorConfig::Paths::kLanes;
    ASSERT_TRUE(paths_of(to_string(p), q));
    EXPECT_EQ(q, p);
  }
  PredictorConfig::Paths q = PredictorConfig::Paths::kRoutes;
  EXPECT_FALSE(paths_of("blinkers", q));
  EXPECT_EQ(q, PredictorConfig::Paths::kRoutes) << "unchanged";
}

TEST(Predictor, ModelsByName) {
  for (const auto m :
       {PredictorConfig::Model::kConstantSpeed, PredictorConfig::Model::kConstantAccel,
        PredictorConfig::Model::kCarFollowing}) {
    PredictorConfig::Model q = PredictorConfig::Model::kConstantSpeed;
    ASSERT_TRUE(model_of(to_string(m), q));
    EXPECT_EQ(q, m);
  }
  PredictorConfig::Model q = PredictorConfig::Model::kCarFollowing;
  EXPECT_FALSE(model_of("idm", q));
  EXPECT_EQ(q, PredictorConfig::Model::kCarFollowing) << "unchanged";
  PredictorConfig c;
  c.accel_mps2 = 0;
  c.headway_s = -1;
  EXPECT_NE(c.validate().find("accel_mps2"), std::string::npos);
  EXPECT_NE(c.validate().find("headway_s"), std::string::npos);
  PredictorConfig zero;
  zero.headway_s = 0;  // the safe speed behind a standing leader divides by it
  EXPECT_NE(zero.validate().find("headway_s"), std::string::npos);
  EXPECT_EQ(PredictorConfig{}.validate(), "");
}

// car_following on a straight 200-m lane limited to `limit` (m/s), then a 50-m lane limited to
// `next_limit`.
Predictor car_following(double limit, double next_limit, int points = 11) {
  PredictorConfig c;
  c.model = PredictorConfig::Model::kCarFollowing;
  c.points = points;
  c.dt_s = 0.5;
  Predictor p(c);
  driving::LaneInfo a = straight_lane(0), b = straight_lane(0, 200, 250);
  a.speed_limit = limit;
  b.speed_limit = next_limit;
  a.successors = {1};
  p.set_map({a, b});
  p.set_route({0, 1});
  return p;
}

TEST(Predictor, CarFollowingSpeedsUpToTheLimitOrCruises) {
  const Predictor p = car_following(12, 12);
  // speeding up (accel above the cruising threshold): at accel_mps2 = 2 until the limit
  const Prediction up = p.predict_one({1, 0, 10, 0, 0, 6.0, 1.5, 4.5, 1.8});
  for (int i = 0; i < 11; ++i)
    EXPECT_NEAR(up.speed[i], std::min(12.0, 6.0 + 2.0 * 0.5 * i), 1e-9) << i;
  EXPECT_NEAR(up.x[2], 10 + 6.0 * 1.0 + 0.5 * 2.0 * 1.0, 1e-6);
  // cruising below the limit: the speed it wants, kept
  const Prediction cruise = p.predict_one({1, 0, 10, 0, 0, 6.0, 0.2, 4.5, 1.8});
  for (int i = 0; i < 11; ++i) {
    EXPECT_NEAR(cruise.speed[i], 6.0, 1e-9);
    EXPECT_NEAR(cruise.x[i], 10 + 6.0 * 0.5 * i, 1e-6);
  }
}

TEST(Predictor, CarFollowingWithoutSpeedLimitsKeepsTheSpeed) {
  const Predictor p = car_following(0, 0);  // a map without limits
  const Prediction v = p.predict_one({1, 0, 10, 0, 0, 7.0, 1.5, 4.5, 1.8});
  for (int i = 0; i < 11; ++i) EXPECT_NEAR(v.speed[i], 7.0, 1e-9) << i;
}

TEST(Predictor, CarFollowingEntersASlowerLaneAtItsLimit) {
  const Predictor p = car_following(14, 5);
  // 170 m along at the limit, 30 m before the slow lane: brakes at decel_mps2 = 3 to meet it
  const Prediction v = p.predict_one({1, 0, 170, 0, 0, 14.0, 0.0, 4.5, 1.8});
  bool braked = false;
  for (int i = 1; i < 11; ++i) {
    EXPECT_LE(v.speed[i], v.speed[i - 1] + 1e-9) << i;
    braked = braked || v.speed[i] < 13.9;
    if (v.x[i] >= 200) {
      EXPECT_LE(v.speed[i], 5.0 + 0.6) << "in the slow lane at " << v.x[i];
    }
    const double room = 200 - v.x[i];
    if (room > 0) {
      EXPECT_LE(v.speed[i], std::sqrt(25 + 2 * 3.0 * room) + 0.6) << "within braking reach";
    }
  }
  EXPECT_TRUE(braked);
}

TEST(Predictor, CarFollowingKeepsBehindASlowerVehicleWithTheFollowerFirst) {
  const Predictor p = car_following(14, 14, 13);
  const std::vector<Vehicle> vehicles = {
      {1, 0, 60, 0, 0, 12.0, 0.0, 4.5, 1.8},  // following, 30 m behind
      {2, 0, 90, 0, 0, 3.0, 0.0, 4.5, 1.8},   // cruising at 3 m/s ahead
  };
  // the ego far behind on the route: both are ahead of it, the nearer (the follower) first
  const auto out = p.predict(0, 0, vehicles, 0);
  ASSERT_TRUE(out[0].valid && out[1].valid);
  ASSERT_EQ(out[0].id, 1u);
  ASSERT_EQ(out[1].id, 2u);
  const double min_gap = PredictorConfig{}.min_gap_m;
  for (std::size_t i = 0; i < out[0].x.size(); ++i) {
    EXPECT_NEAR(out[1].x[i], 90 + 3.0 * 0.5 * static_cast<double>(i), 1e-6) << "the leader cruises";
    EXPECT_GE(out[0].speed[i], 0.0);
    if (i > 0) {
      EXPECT_GE(out[0].x[i], out[0].x[i - 1] - 1e-9) << "never backwards";
    }
    EXPECT_LE(out[0].x[i], out[1].x[i] - 4.5 - min_gap + 0.5) << "keeps behind it, at " << i;
  }
  EXPECT_NEAR(out[0].speed.back(), 3.0, 1.0) << "at the leader's speed by 6 s";
  // alone, the same vehicle drives through where the slower one is
  const auto alone = p.predict(0, 0, {vehicles[0]}, 0);
  EXPECT_GT(alone[0].x.back(), out[1].x.back());
  // a vehicle at a standstill heads for the limit (what holds it is a vehicle ahead)
  const Prediction start = p.predict_one({3, 0, 10, 0, 0, 0.0, 0.0, 4.5, 1.8});
  EXPECT_NEAR(start.speed[4], 4.0, 1e-9);
}

TEST(Predictor, CarFollowingIgnoresAVehicleCrossingThePath) {
  const Predictor p = car_following(14, 14);
  // a stopped vehicle 20 m ahead across the lane (heading +90 degrees): not a leader
  const std::vector<Vehicle> vehicles = {{1, 0, 60, 0, 0, 10.0, 0.0, 4.5, 1.8},
                                         {2, 0, 80, 0, driving::kPi / 2, 0.0, 0.0, 4.5, 1.8}};
  const auto out = p.predict(0, 0, vehicles, 0);
  ASSERT_EQ(out[0].id, 1u);
  EXPECT_NEAR(out[0].x.back(), 60 + 10.0 * 5.0, 1e-6) << "cruising on at 10 m/s";
}

TEST(Predictor, ANewMapKeepsTheRouteAndTheTargetLane) {
  Predictor p(PredictorConfig{});
  p.set_map(junction());
  p.set_route({9}, 1);
  const bool target_near = p.relevant_lane(0);
  p.set_map(junction());
  EXPECT_TRUE(p.ready());
  EXPECT_EQ(p.relevant_lane(0), target_near);
  EXPECT_TRUE(p.relevant_lane(0)) << "lane 0 leads to lane 5, which crosses the route";
  EXPECT_FALSE(p.relevant_lane(9)) << "the route itself";
  // the target lane counts after the new map as before it: lane 1 meets the target lane 4 and
  // nothing of the route (lane 6)
  Predictor q(PredictorConfig{});
  q.set_map(junction());
  q.set_route({6}, 4);
  const bool before = q.relevant_lane(1);
  q.set_map(junction());
  EXPECT_EQ(q.relevant_lane(1), before);
  EXPECT_TRUE(before) << "lane 1 leads to the target lane 4";
  Predictor untargeted(PredictorConfig{});
  untargeted.set_map(junction());
  untargeted.set_route({6});
  EXPECT_FALSE(untargeted.relevant_lane(1)) << "relevant through the target lane only";
}

// The component: LaneMap + TaskInfo (latched), then ego and objects of one step.
class PredictorComponent : public testing::ComponentHarness {};

TEST_F(PredictorComponent, PublishesTheNearestRelevantWithAMask) {
  auto& preds = inbox<iahrl_msgs::msg::PredictedObjects>("/perception/predictions");
  auto map_pub = publisher<iahrl_msgs::msg::LaneMap>("/sim/map", graph::Qos::latched());
  auto task_pub = publisher<iahrl_msgs::msg::TaskInfo>("/sim/task", graph::Qos::latched());
  auto ego_pub = publisher<iahrl_msgs::msg::EgoState>("/sim/ego");
  auto obj_pub = publisher<iahrl_msgs::msg::ObjectArray>("/sim/objects");
  load("perception::Predictor", "predictor", "{max_vehicles: 3, points: 4, dt_s: 1.0}");
  ASSERT_TRUE(wait_matched(ego_pub));
  ASSERT_TRUE(wait_matched(obj_pub));
  ASSERT_TRUE(wait_matched(map_pub));
  iahrl_msgs::msg::LaneMap map;
  for (double y : {0.0, 3.2}) {
    iahrl_msgs::msg::Lane l;
    l.width_m(3.2);
    for (double x : {0.0, 200.0}) {
      geometry_msgs::msg::Point pt;
      pt.x(x);
      pt.y(y);
      l.centerline().push_back(pt);
    }
    map.lanes().push_back(l);
  }
  map_pub.publish(map);
  iahrl_msgs::msg::TaskInfo task;
  task.route_lanes({0});
  task.target_lane(1);
  task_pub.publish(task);
  std::this_thread::sleep_for(200ms);
  iahrl_msgs::msg::ObjectArray objs;
  objs.count(2);
  objs.objects()[0].id(5);
  objs.objects()[0].lane_index(1);
  objs.objects()[0].x_m(40);
  objs.objects()[0].y_m(3.2);
  objs.objects()[0].speed_mps(4);
  objs.objects()[1].id(6);
  objs.objects()[1].lane_index(1);
  objs.objects()[1].x_m(90);
  objs.objects()[1].y_m(3.2);
  obj_pub.publish(objs);
  iahrl_msgs::msg::EgoState ego;
  ego.x_m(20);
  ego.length_m(4.5);
  ego.wheelbase_m(2.7);
  ego_pub.publish(ego);
  ASSERT_TRUE(preds.wait(1));
  const auto s = preds.samples()[0];
  EXPECT_EQ(s.count(), 3u);
  EXPECT_EQ(s.objects()[0].object_id(), 5u);
  EXPECT_EQ(s.objects()[0].valid(), 1u);
  EXPECT_EQ(s.objects()[0].point_count(), 4u);
  EXPECT_NEAR(s.objects()[0].x_m()[3], 40 + 4 * 3.0, 1e-9);
  EXPECT_EQ(s.objects()[1].object_id(), 6u);
  EXPECT_EQ(s.objects()[2].valid(), 0u) << "padding";
}

TEST_F(PredictorComponent, FollowsTheTurnSignalsWithPathsSignals) {
  auto& preds = inbox<iahrl_msgs::msg::PredictedObjects>("/perception/predictions");
  auto map_pub = publisher<iahrl_msgs::msg::LaneMap>("/sim/map", graph::Qos::latched());
  auto task_pub = publisher<iahrl_msgs::msg::TaskInfo>("/sim/task", graph::Qos::latched());
  auto ego_pub = publisher<iahrl_msgs::msg::EgoState>("/sim/ego");
  auto obj_pub = publisher<iahrl_msgs::msg::ObjectArray>("/sim/objects");
  load("perception::Predictor", "predictor", "{max_vehicles: 3, paths: signals}");
  ASSERT_TRUE(wait_matched(ego_pub));
  ASSERT_TRUE(wait_matched(obj_pub));
  ASSERT_TRUE(wait_matched(map_pub));
  map_pub.publish(driving::lanes_to_msg(junction()));
  iahrl_msgs::msg::TaskInfo task;
  task.route_lanes({9});
  task.target_lane(-1);
  task_pub.publish(task);
  std::this_thread::sleep_for(200ms);
  iahrl_msgs::msg::ObjectArray objs;
  objs.count(3);
  const uint64_t signals[] = {iahrl_msgs::msg::ObjectState_Constants::TURN_SIGNAL_NONE,
                              iahrl_msgs::msg::ObjectState_Constants::TURN_SIGNAL_LEFT,
                              iahrl_msgs::msg::ObjectState_Constants::TURN_SIGNAL_RIGHT};
  for (uint64_t i = 0; i < 3; ++i) {
    auto& o = objs.objects()[i];
    o.id(7 + i);
    o.lane_index(0);
    o.x_m(40 - static_cast<double>(i));
    o.speed_mps(8);
    o.length_m(4.5);
    o.width_m(1.8);
    o.turn_signal(signals[i]);
  }
  obj_pub.publish(objs);
  iahrl_msgs::msg::EgoState ego;
  ego.x_m(50);
  ego.y_m(60);
  ego_pub.publish(ego);
  ASSERT_TRUE(preds.wait(1));
  const auto s = preds.samples()[0];
  ASSERT_EQ(s.count(), 3u);
  EXPECT_EQ(s.objects()[0].object_id(), 8u) << "the one signalling left, towards the route";
  EXPECT_EQ(s.objects()[0].valid(), 1u);
  const uint64_t last = s.objects()[0].point_count() - 1;
  EXPECT_NEAR(s.objects()[0].x_m()[last], 50, 1e-6) << "past the junction, on the lane north";
  EXPECT_GT(s.objects()[0].y_m()[last], 0);
  EXPECT_EQ(s.objects()[1].valid(), 0u) << "straight on and to the right: not relevant";
}

TEST_F(PredictorComponent, RefusesPathsItDoesNotKnow) {
  EXPECT_THROW(load("perception::Predictor", "predictor", "{paths: blinkers}"), std::exception);
}

TEST_F(PredictorComponent, RefusesAModelItDoesNotKnowOrABadDriver) {
  EXPECT_THROW(load("perception::Predictor", "predictor", "{model: idm}"), std::exception);
  EXPECT_THROW(load("perception::Predictor", "predictor", "{model: car_following, decel_mps2: 0}"),
               std::exception);
}

}  // namespace
}  // namespace iahrl::perception
