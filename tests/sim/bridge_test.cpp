// sim::SumoBridge in the harness: lockstep on /control/command, transient-local task and map.
#include <gtest/gtest.h>

#include <thread>

#include "iahrl/testing/harness.hpp"
#include "iahrl_msgs/msg/control_command.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/lane_map.hpp"
#include "iahrl_msgs/msg/object_array.hpp"
#include "iahrl_msgs/msg/step_result.hpp"
#include "iahrl_msgs/msg/task_info.hpp"

namespace {

using namespace std::chrono_literals;
namespace msg = iahrl_msgs::msg;

class SumoBridgeComponent : public iahrl::testing::ComponentHarness {};

TEST_F(SumoBridgeComponent, StepsOnlyOnTheCommandOfTheCurrentStep) {
  auto& ego = inbox<msg::EgoState>("/sim/ego");
  auto& steps = inbox<msg::StepResult>("/sim/step");
  auto& objects = inbox<msg::ObjectArray>("/sim/objects");
  auto cmd = publisher<msg::ControlCommand>("/control/command");
  load("sim::SumoBridge", "sim", "{task: four_way, seed: 3}");
  ASSERT_TRUE(ego.wait(1)) << "the first observation";
  ASSERT_TRUE(wait_matched(cmd));
  EXPECT_EQ(ego.samples()[0].stamp().step(), 0u);
  ASSERT_TRUE(objects.wait(1));
  EXPECT_EQ(objects.samples()[0].count(), 7u) << "the task's seven vehicles";

  msg::ControlCommand c;
  c.stamp().step(5);  // not the current step: ignored
  c.throttle(1.0);
  cmd.publish(c);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(ego.size(), 1u);

  for (uint64_t k = 0; k < 20; ++k) {
    ASSERT_TRUE(ego.wait(k + 1)) << "step " << k;
    c.stamp().step(k);
    cmd.publish(c);
  }
  ASSERT_TRUE(ego.wait(21));
  const auto e = ego.samples();
  for (uint64_t k = 0; k < 21; ++k) EXPECT_EQ(e[k].stamp().step(), k);
  EXPECT_NEAR(e[20].speed_mps(), 20 * 0.1 * 3.0, 1e-9) << "full throttle: 3 m/s^2";
  EXPECT_EQ(e[20].stamp().sim_time().nanosec(), 0u);
  EXPECT_EQ(e[20].stamp().sim_time().sec(), 2);
  ASSERT_TRUE(steps.wait(21));
  const auto s = steps.samples();
  EXPECT_EQ(s[0].episode_steps(), 0u);
  EXPECT_EQ(s[20].episode_steps(), 20u);
  EXPECT_NEAR(s[20].reward(), e[20].speed_mps() / 13.89, 1e-9);
  // The vehicles' turn signals reach the wire: in two seconds some vehicle bound to turn signals.
  ASSERT_TRUE(objects.wait(21));
  std::size_t signalling = 0;
  for (const auto& a : objects.samples()) {
    for (uint64_t i = 0; i < a.count(); ++i) {
      EXPECT_LE(a.objects()[i].turn_signal(), msg::ObjectState_Constants::TURN_SIGNAL_BOTH);
      signalling += a.objects()[i].turn_signal() != msg::ObjectState_Constants::TURN_SIGNAL_NONE;
    }
  }
  EXPECT_GT(signalling, 0u);

  // A late joiner gets the task and the map (transient local).
  auto& task = inbox<msg::TaskInfo>("/sim/task", {iahrl::graph::Qos::latched(), {}, false});
  auto& map = inbox<msg::LaneMap>("/sim/map", {iahrl::graph::Qos::latched(), {}, false});
  ASSERT_TRUE(task.wait(1));
  ASSERT_TRUE(map.wait(1));
  const msg::TaskInfo t = task.samples()[0];
  EXPECT_EQ(t.task(), "four_way");
  EXPECT_EQ(t.seed(), 3u);
  EXPECT_EQ(t.action_count(), 2u);
  EXPECT_EQ(t.route_edges().front(), "S_in");
  EXPECT_EQ(t.route_edges().back(), "W_out");
  EXPECT_EQ(t.target_lane(), -1);
  const msg::LaneMap m = map.samples()[0];
  ASSERT_FALSE(m.lanes().empty());
  for (int64_t li : t.route_lanes()) {
    ASSERT_GE(li, 0);
    ASSERT_LT(static_cast<std::size_t>(li), m.lanes().size());
    EXPECT_GE(m.lanes()[static_cast<std::size_t>(li)].centerline().size(), 2u);
  }
  EXPECT_EQ(m.lanes()[static_cast<std::size_t>(t.route_lanes()[1])].internal(), true)
      << "the route crosses the junction on an internal lane";
  // Each vehicle's next lanes: known on its way to the junction, each a lane of the map.
  const msg::ObjectArray o = objects.samples()[0];
  std::size_t named = 0;
  for (uint64_t i = 0; i < o.count(); ++i) {
    const auto& v = o.objects()[i];
    ASSERT_LE(v.next_lane_count(), msg::ObjectState_Constants::MAX_NEXT_LANES);
    named += v.next_lane_count() > 0;
    for (uint64_t k = 0; k < v.next_lane_count(); ++k) {
      EXPECT_GE(v.next_lanes()[k], 0);
      EXPECT_LT(static_cast<std::size_t>(v.next_lanes()[k]), m.lanes().size());
    }
  }
  EXPECT_EQ(named, o.count()) << "every vehicle starts before the junction";
}

TEST_F(SumoBridgeComponent, ResetsWithTheNextSeedAfterAnEpisodeEnds) {
  auto& steps = inbox<msg::StepResult>("/sim/step");
  auto& ego = inbox<msg::EgoState>("/sim/ego");
  auto cmd = publisher<msg::ControlCommand>("/control/command");
  load("sim::SumoBridge", "sim", "{task: four_way, seed: 40, spawn_count: 0, max_steps: 5}");
  ASSERT_TRUE(wait_matched(cmd));
  msg::ControlCommand c;
  c.brake(1.0);
  for (uint64_t n = 0; n < 12; ++n) {
    ASSERT_TRUE(ego.wait(n + 1));
    ASSERT_TRUE(steps.wait(n + 1)) << "the step result of step " << n;
    c.stamp(ego.samples()[n].stamp());
    if (steps.samples()[n].done() && n < 6) {
      // the reset waits for the last step's command (lockstep)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      EXPECT_EQ(steps.samples().size(), n + 1)
          << "episode 1 began before step " << n << "'s command";
    }
    cmd.publish(c);
  }
  const auto s = steps.samples();
  ASSERT_GE(s.size(), 12u);
  EXPECT_TRUE(s[5].done());
  EXPECT_EQ(s[5].reason(), msg::StepResult_Constants::REASON_TIMEOUT);
  EXPECT_EQ(s[5].stamp().episode(), 0u);
  EXPECT_EQ(s[6].stamp().episode(), 1u) << "the next episode follows the last step's command";
  EXPECT_EQ(s[6].episode_steps(), 0u);
  EXPECT_EQ(s[6].stamp().step(), 6u) << "step indices run on";
}

// abort mode: a last step left unanswered for command_timeout_s starts the next episode.
TEST_F(SumoBridgeComponent, AnUnansweredLastStepStartsTheNextEpisodeAfterTheTimeoutInAbortMode) {
  auto& steps = inbox<msg::StepResult>("/sim/step");
  auto& ego = inbox<msg::EgoState>("/sim/ego");
  auto cmd = publisher<msg::ControlCommand>("/control/command");
  load("sim::SumoBridge", "sim",
       "{task: four_way, seed: 40, spawn_count: 0, max_steps: 3, on_command_timeout: abort, "
       "command_timeout_s: 0.5}");
  ASSERT_TRUE(wait_matched(cmd));
  msg::ControlCommand c;
  c.brake(1.0);
  for (uint64_t n = 0; n < 3; ++n) {
    ASSERT_TRUE(ego.wait(n + 1));
    c.stamp(ego.samples()[n].stamp());
    cmd.publish(c);
  }
  ASSERT_TRUE(steps.wait(4));
  EXPECT_TRUE(steps.samples()[3].done()) << "the episode's last step, left unanswered";
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(steps.size(), 4u) << "the next episode waits for the last step's command";
  ASSERT_TRUE(steps.wait(5, 5s)) << "and starts once command_timeout_s has passed";
  const auto s = steps.samples();
  EXPECT_EQ(s[4].stamp().episode(), 1u);
  EXPECT_EQ(s[4].episode_steps(), 0u);
  EXPECT_FALSE(s[4].done());
}

}  // namespace
