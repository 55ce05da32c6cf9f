// The SUMO environment on libsumo: spawning, determinism, collisions, rewards, episode ends,
// bad configurations, and libtraci giving the same episode as libsumo.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "sumo_env.hpp"

namespace iahrl::sim {
namespace {

EnvConfig config_for(const std::string& task) {
  EnvConfig c;
  c.task = find_task(task).value();
  c.reward = reward_for(c.task);
  return c;
}

struct Trace {
  std::vector<double> rewards, ego_x, obj_x;
  std::vector<int> reasons;
  bool operator==(const Trace&) const = default;
};

// A scripted driver: throttle until `cruise` m/s, then hold; fixed steering.
Trace run(SumoEnv& env, uint64_t seed, int max_steps, double cruise, double steer = 0) {
  Trace t;
  env.reset(seed);
  for (int i = 0; i < max_steps; ++i) {
    const double v = env.ego().kin.speed;
    const StepOutcome out = env.step({v < cruise ? 0.6 : 0.0, v > cruise + 0.5 ? 0.3 : 0.0, steer});
    t.rewards.push_back(out.reward);
    t.ego_x.push_back(env.ego().kin.x);
    double sum = 0;
    for (const auto& o : env.objects()) sum += o.box.cx * 1.000001 + o.box.cy;
    t.obj_x.push_back(sum);
    t.reasons.push_back(static_cast<int>(out.reason));
    if (out.done) break;
  }
  return t;
}

class EachTask : public ::testing::TestWithParam<std::string> {};

TEST_P(EachTask, SpawnsWhatItShould) {
  SumoEnv env(config_for(GetParam()));
  const TaskSpec& spec = env.config().task;
  for (uint64_t seed : {1u, 2u, 3u}) {
    env.reset(seed);
    ASSERT_EQ(static_cast<int>(env.objects().size()), spec.spawn_count) << "seed " << seed;
    const double cx = spec.lane_change ? env.ego().box.cx : spec.centre_x;
    const double cy = spec.lane_change ? env.ego().box.cy : spec.centre_y;
    for (const auto& o : env.objects()) {
      // within the radius (front bumper placed within it; one step of motion allowed)
      EXPECT_LE(std::hypot(o.box.cx - cx, o.box.cy - cy), spec.spawn_radius_m + 3.5) << o.sumo_id;
      EXPECT_GE(o.lane_index, 0) << o.sumo_id << " is on a lane";
      if (spec.lane_change) {
        EXPECT_GE(o.speed, 10 / 3.6 - 0.5) << o.sumo_id;
        EXPECT_LE(o.speed, 30 / 3.6 + 0.5) << o.sumo_id;
      } else {
        EXPECT_LE(o.speed, 0.5) << o.sumo_id << " starts at rest";
      }
    }
    EXPECT_FALSE(env.task().route_edges.empty());
    EXPECT_GE(env.task().route_lanes.size(), spec.lane_change ? 1u : 3u) << "in, junction, out";
    EXPECT_EQ(env.ego().lane_index, env.task().route_lanes.front());
    if (!spec.lane_change) {
      EXPECT_LE(env.ego().kin.speed, 0.01);
    }
  }
}

TEST_P(EachTask, SumoDriverReachesTheGoalOnAnEmptyRoad) {
  EnvConfig c = config_for(GetParam());
  c.task.spawn_count = 0;
  c.ego_driver = EgoDriver::kSumo;
  SumoEnv env(c);
  env.reset(7);
  StepOutcome out;
  while (!out.done) out = env.step({});
  EXPECT_EQ(out.reason, EndReason::kSuccess) << to_string(out.reason);
  EXPECT_LT(env.episode_steps(), 600u);
}

INSTANTIATE_TEST_SUITE_P(Tasks, EachTask,
                         ::testing::Values("three_way", "four_way", "five_way", "roundabout",
                                           "lane_change"));

TEST(SumoEnv, SameSeedSameEpisodeBitForBit) {
  SumoEnv env(config_for("four_way"));
  const Trace a = run(env, 11, 300, 6.0);
  const Trace b = run(env, 12, 300, 6.0);
  const Trace c = run(env, 11, 300, 6.0);
  EXPECT_TRUE(a == c) << "same seed, same episode";
  EXPECT_FALSE(a == b) << "another seed, another episode";
  SumoEnv other(config_for("four_way"));
  EXPECT_TRUE(run(other, 11, 300, 6.0) == a) << "a fresh environment too";
}

// freeze_traffic() (the oracle's --future frozen): the inflow inserts vehicles into an episode,
// and after a freeze nobody enters any more until the next reset.
TEST(SumoEnv, FrozenTrafficAdmitsNobodyUntilTheNextReset) {
  SumoEnv env(config_for("roundabout"));
  ASSERT_GT(env.config().task.inflow_vph, 0);
  EXPECT_THROW(env.freeze_traffic(), std::logic_error) << "no episode yet";
  const Actuation stand{0.0, 1.0, 0.0};
  // Vehicles seen within 300 steps of step 10 that were not there at step 10.
  auto entered = [&](bool freeze) {
    env.reset(5);
    for (int i = 0; i < 10; ++i) env.step(stand);
    if (freeze) env.freeze_traffic();
    EXPECT_EQ(env.traffic_frozen(), freeze);
    std::set<std::string> before, after;
    for (const auto& o : env.objects()) before.insert(o.sumo_id);
    for (int i = 0; i < 300 && !env.step(stand).done; ++i)
      for (const auto& o : env.objects())
        if (!before.contains(o.sumo_id)) after.insert(o.sumo_id);
    return after.size();
  };
  EXPECT_GT(entered(false), 0u) << "the inflow inserts vehicles";
  EXPECT_EQ(entered(true), 0u) << "a newcomer was observed after the freeze";
  env.reset(5);
  EXPECT_FALSE(env.traffic_frozen()) << "reset ends the freeze";
}

// Every vehicle's next lanes are the ones it then drives: the lanes of one step's names, each a
// successor of the one before, and the roads it is seen on later come in the order they name.
TEST(SumoEnv, NextLanesAreTheLanesAVehicleThenDrives) {
  for (const char* task : {"roundabout", "four_way"}) {
    SumoEnv env(config_for(task));
    env.reset(3);
    const Actuation stand{0.0, 1.0, 0.0};
    for (int i = 0; i < 5; ++i) env.step(stand);
    const auto& lanes = env.lanes();
    // the roads (non-internal edges) each vehicle is expected on, from its lane at step 5
    std::map<std::string, std::vector<std::string>> expected;
    std::size_t named = 0;
    for (const auto& o : env.objects()) {
      ASSERT_GE(o.lane_index, 0) << task << ": " << o.sumo_id;
      std::vector<std::string> roads;
      int64_t previous = o.lane_index;
      bool ended = false;
      for (int64_t l : o.next_lanes) {
        if (l < 0) {
          ended = true;
          continue;
        }
        EXPECT_FALSE(ended) << task << ": " << o.sumo_id << ": a known lane after an unknown one";
        const auto& succ = lanes[static_cast<std::size_t>(previous)].successors;
        EXPECT_NE(std::find(succ.begin(), succ.end(), l), succ.end())
            << task << ": " << o.sumo_id << ": lane " << lanes[static_cast<std::size_t>(l)].id
            << " does not follow " << lanes[static_cast<std::size_t>(previous)].id;
        if (!lanes[static_cast<std::size_t>(l)].internal)
          roads.push_back(lanes[static_cast<std::size_t>(l)].edge);
        previous = l;
      }
      named += o.next_lanes[0] >= 0;
      expected[o.sumo_id] = roads;
    }
    EXPECT_GT(named, 2u) << task << ": hardly any vehicle names its next lanes";
    // drive on and read the roads each vehicle is seen on after its step-5 road
    std::map<std::string, std::vector<std::string>> seen;
    std::map<std::string, std::string> last;
    for (const auto& o : env.objects())
      last[o.sumo_id] = lanes[static_cast<std::size_t>(o.lane_index)].edge;
    for (int i = 0; i < 200 && !env.step(stand).done; ++i) {
      for (const auto& o : env.objects()) {
        if (!expected.contains(o.sumo_id) || o.lane_index < 0) continue;
        const auto& l = lanes[static_cast<std::size_t>(o.lane_index)];
        if (l.internal || l.edge == last[o.sumo_id]) continue;
        last[o.sumo_id] = l.edge;
        seen[o.sumo_id].push_back(l.edge);
      }
    }
    std::size_t compared = 0;
    for (const auto& [id, roads] : seen) {
      const auto& want = expected[id];
      const std::size_t n = std::min(roads.size(), want.size());
      compared += n;
      for (std::size_t k = 0; k < n; ++k)
        EXPECT_EQ(roads[k], want[k]) << task << ": " << id << ", road " << k << " after step 5";
    }
    EXPECT_GT(compared, 4u) << task << ": too few roads driven to compare";
  }
}

TEST(SumoEnv, RewardsOnScriptedRuns) {
  EnvConfig c = config_for("four_way");
  c.task.spawn_count = 0;
  c.max_steps = 40;
  SumoEnv env(c);
  env.reset(1);
  for (int i = 0; i < 40; ++i) {
    const StepOutcome out = env.step({0, 1, 0});  // standing still
    if (i < 39) {
      EXPECT_DOUBLE_EQ(out.reward, 0.0) << "step " << i;
      EXPECT_FALSE(out.done);
    } else {
      EXPECT_TRUE(out.done);
      EXPECT_EQ(out.reason, EndReason::kTimeout);
      EXPECT_DOUBLE_EQ(out.reward, -c.reward.lambda_s) << "the failed end is charged";
    }
  }
  EXPECT_DOUBLE_EQ(env.episode_return(), -1.0);
  env.reset(1);
  double sum = 0;
  for (int i = 0; i < 20; ++i) {
    const StepOutcome out = env.step({1, 0, 0});
    EXPECT_NEAR(out.reward, env.ego().kin.speed / c.reward.v_max_mps, 1e-12);
    EXPECT_NEAR(env.ego().kin.speed, std::min(3.0 * 0.1 * (i + 1), c.vehicle.max_speed_mps), 1e-9);
    sum += out.reward;
  }
  EXPECT_NEAR(env.episode_return(), sum, 1e-9);
}

TEST(SumoEnv, AScriptedCrashIsDetected) {
  // Lane change task, full throttle in the start lane: the ego runs into the traffic ahead.
  EnvConfig c = config_for("lane_change");
  c.safe_distance_m = 0;  // overlap only
  SumoEnv env(c);
  int crashes = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    env.reset(seed);
    StepOutcome out;
    while (!out.done) out = env.step({1, 0, 0});
    if (out.reason == EndReason::kCollision) {
      ++crashes;
      EXPECT_TRUE(out.overlap);
      EXPECT_EQ(out.min_gap_m, 0.0);
      const RewardConfig& r = c.reward;
      EXPECT_NEAR(out.reward,
                  r.lambda_v * (env.ego().kin.speed - r.v_des_mps) / r.v_max_mps - r.lambda_c,
                  1e-12);
    }
  }
  EXPECT_GE(crashes, 4) << "of 5 seeds";
}

TEST(SumoEnv, SafeDistanceCountsAsACollision) {
  EnvConfig c = config_for("lane_change");
  c.safe_distance_m = 3.0;
  SumoEnv env(c);
  env.reset(1);
  StepOutcome out;
  while (!out.done) out = env.step({1, 0, 0});
  EXPECT_EQ(out.reason, EndReason::kCollision);
  EXPECT_TRUE(out.collision);
  EXPECT_TRUE(out.safe_distance_violation || out.overlap);
}

TEST(SumoEnv, SteeringOffTheRoadEndsTheEpisode) {
  EnvConfig c = config_for("four_way");
  c.task.spawn_count = 0;
  SumoEnv env(c);
  env.reset(3);
  StepOutcome out;
  while (!out.done) out = env.step({0.5, 0, 0.5});
  EXPECT_EQ(out.reason, EndReason::kOffRoute) << to_string(out.reason);
  EXPECT_DOUBLE_EQ(out.reward, env.ego().kin.speed / c.reward.v_max_mps - 1.0);
}

TEST(SumoEnv, BadConfigurationsAreNamedAndNothingStarts) {
  auto message = [](const EnvConfig& c) {
    try {
      SumoEnv env(c);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EnvConfig c = config_for("four_way");
  c.task.name = "six_way";
  EXPECT_NE(message(c).find("unknown task 'six_way'"), std::string::npos) << message(c);
  c = config_for("four_way");
  c.task.spawn_count = -3;
  EXPECT_NE(message(c).find("spawn_count must be >= 0"), std::string::npos) << message(c);
  c = config_for("four_way");
  c.network_file = "/nonexistent/four_way.net.xml";
  EXPECT_NE(message(c).find("network file /nonexistent/four_way.net.xml does not exist"),
            std::string::npos)
      << message(c);
  c = config_for("four_way");
  c.connection.backend = "carla";
  EXPECT_NE(message(c).find("backend must be libsumo or libtraci"), std::string::npos);
  c = config_for("four_way");
  c.vehicle.max_brake_mps2 = 0;
  EXPECT_NE(message(c).find("max_brake_mps2"), std::string::npos);
}

TEST(SumoEnv, TooManyVehiclesForTheRadiusIsAClearError) {
  EnvConfig c = config_for("four_way");
  c.task.spawn_count = 40;
  c.task.spawn_radius_m = 20;
  SumoEnv env(c);
  try {
    env.reset(1);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot place 40 vehicles"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace iahrl::sim

namespace iahrl::sim {
namespace {

// libtraci drives a `sumo` process over a local socket: an episode there is deterministic for
// its seed too, and runs the same task (libsumo and a sumo process agree on the first steps and
// then drift apart; see components/sim/README.md).
TEST(SumoEnv, LibtraciToASumoProcessRunsTheTaskDeterministically) {
  EnvConfig c = config_for("four_way");
  SumoEnv in_process(c);
  const Trace a = run(in_process, 21, 200, 6.0);
  c.connection.backend = "libtraci";
  SumoEnv remote(c);
  const Trace b = run(remote, 21, 200, 6.0);
  const Trace b2 = run(remote, 21, 200, 6.0);
  EXPECT_TRUE(b == b2) << "same seed, same episode over TraCI";
  ASSERT_GE(a.rewards.size(), 40u);
  ASSERT_GE(b.rewards.size(), 40u);
  for (std::size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(a.ego_x[i], b.ego_x[i]) << "step " << i;
    EXPECT_EQ(a.obj_x[i], b.obj_x[i]) << "step " << i;
  }
}

}  // namespace
}  // namespace iahrl::sim
