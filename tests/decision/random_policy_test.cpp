// decision::RandomPolicy in the harness: H-RANDOM draws a behaviour every horizon_steps from the
// episode's start, and a start offered again (sim::SumoBridge after an unanswered start: the same
// episode and seed, a new step, its /sim/task published again first) starts the draws again, so a
// policy that handled the first offer drives the episode as a fresh one does.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "iahrl/graph/qos.hpp"
#include "iahrl/testing/harness.hpp"
#include "iahrl_msgs/msg/behaviors.hpp"
#include "iahrl_msgs/msg/decision.hpp"
#include "iahrl_msgs/msg/task_info.hpp"

namespace {

using namespace std::chrono_literals;
namespace msg = iahrl_msgs::msg;

class RandomPolicyComponent : public iahrl::testing::ComponentHarness {};

struct Chosen {
  uint64_t step, chosen, high_level_step;
  bool operator==(const Chosen&) const = default;
};

// One H-RANDOM policy in namespace `ns` and its inputs.
struct Policy {
  iahrl::graph::Publisher<msg::TaskInfo> task;
  iahrl::graph::Publisher<msg::Behaviors> behaviors;
  iahrl::testing::Inbox<msg::Decision>* decisions;
};

TEST_F(RandomPolicyComponent, AStartOfferedAgainDrawsAsAFreshStartDoes) {
  const std::string params = "{mode: h_random, horizon_steps: 3, seed: 5}";
  auto make = [&](const std::string& ns) {
    load("decision::RandomPolicy", "decision", params, ns);
    Policy p{publisher<msg::TaskInfo>(ns + "/sim/task", iahrl::graph::Qos::latched()),
             publisher<msg::Behaviors>(ns + "/imagination/behaviors"),
             &inbox<msg::Decision>(ns + "/decision/behavior")};
    EXPECT_TRUE(wait_matched(p.task));
    EXPECT_TRUE(wait_matched(p.behaviors));
    return p;
  };
  Policy fresh = make("/fresh"), again = make("/again");
  auto offer = [](Policy& p, uint64_t step) {  // the task of episode 0, starting at `step`
    msg::TaskInfo t;
    t.stamp().episode(0);
    t.stamp().step(step);
    t.action_count(4);
    t.target_lane(-1);
    p.task.publish(t);
    std::this_thread::sleep_for(200ms);  // the bridge publishes the task before the step
  };
  auto behaviours = std::make_unique<msg::Behaviors>();
  behaviours->count(4);
  auto step = [&](Policy& p, uint64_t k, std::size_t expect) {
    behaviours->stamp().episode(0);
    behaviours->stamp().step(k);
    p.behaviors.publish(*behaviours);
    ASSERT_TRUE(p.decisions->wait(expect)) << "no decision for step " << k;
  };
  // The start offered once at step 10 (handled, then left unanswered downstream) and again at 11.
  offer(again, 10);
  step(again, 10, 1);
  offer(again, 11);
  for (uint64_t k = 11; k < 18; ++k) step(again, k, k - 9);
  // A fresh policy sees only the second offer.
  offer(fresh, 11);
  for (uint64_t k = 11; k < 18; ++k) step(fresh, k, k - 10);

  auto seq = [](const Policy& p, std::size_t skip) {
    std::vector<Chosen> out;
    const auto d = p.decisions->samples();
    for (std::size_t i = skip; i < d.size(); ++i)
      out.push_back({d[i].stamp().step(), d[i].chosen(), d[i].high_level_step()});
    return out;
  };
  const std::vector<Chosen> f = seq(fresh, 0), a = seq(again, 1);
  ASSERT_EQ(f.size(), 7u);
  ASSERT_EQ(a.size(), 7u);
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_EQ(a[i].step, f[i].step);
    EXPECT_EQ(a[i].chosen, f[i].chosen) << "step " << f[i].step;
    EXPECT_EQ(a[i].high_level_step, f[i].high_level_step) << "step " << f[i].step;
  }
  // The draws fall every 3 steps from the start at 11: high-level steps 0, 0, 0, 1, 1, 1, 2.
  EXPECT_EQ(f[3].high_level_step, 1u);
  EXPECT_EQ(f[6].high_level_step, 2u);
  EXPECT_EQ(f[2].high_level_step, 0u);
}

}  // namespace
