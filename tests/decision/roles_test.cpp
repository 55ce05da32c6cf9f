// decision::AttentionSac's distributed roles in the harness: the learner learns from
// /decision/transitions (counting the gaps of each actor's sequence, rejecting another layout),
// publishes its policy on /decision/parameters (transient local, every publish_every updates),
// and an actor takes the learner's parameters and rejects, naming the publisher, a message of
// the wrong size, with a bad checksum or of another network. And what an actor learns from: the
// task's reward less sac.extra_collision_penalty at a collision, and the wider tokens of
// clearance: true on the wire.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <thread>

#include "iahrl/testing/harness.hpp"
#include "iahrl_msgs/msg/behaviors.hpp"
#include "iahrl_msgs/msg/decision.hpp"
#include "iahrl_msgs/msg/decision_stats.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/policy_parameters.hpp"
#include "iahrl_msgs/msg/predicted_objects.hpp"
#include "iahrl_msgs/msg/step_result.hpp"
#include "iahrl_msgs/msg/transition.hpp"
#include "rcl_interfaces/msg/log.hpp"

namespace {

using namespace std::chrono_literals;
namespace msg = iahrl_msgs::msg;
namespace fs = std::filesystem;

class DecisionRoles : public iahrl::testing::ComponentHarness {
 protected:
  void SetUp() override {
    ComponentHarness::SetUp();
    dir_ = fs::temp_directory_path() /
           ("iahrl_roles_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    watch_log();
  }
  // Collects /rosout (again after start(), which drops the harness's inboxes).
  void watch_log() {
    iahrl::graph::SubscriptionOptions<rcl_interfaces::msg::Log> opts;
    opts.qos = iahrl::graph::Qos::ros_default().keep_last(1000);
    opts.copy = true;
    log_ = &inbox<rcl_interfaces::msg::Log>("/rosout", opts);
  }
  void TearDown() override {
    ComponentHarness::TearDown();
    fs::remove_all(dir_);
  }

  // A learner (policy iahrl, 2 actions, 5 vehicles of 6 points) that updates after 4
  // transitions and publishes its parameters after every update.
  void load_learner() {
    load("decision::AttentionSac", "learner",
         "{role: learner, policy: iahrl, mode: train, actions: 2, publish_every: 1, "
         "checkpoint: " +
             (dir_ / "l.ckpt").string() + ", sac: {warmup: 4, batch: 4}}");
  }
  void load_actor(const std::string& name, const std::string& policy = "iahrl") {
    load("decision::AttentionSac", name,
         "{role: actor, policy: " + policy + ", mode: train, actions: 2}");
  }

  // A transition of the learner's layout (24 ego, 60 vehicle, 5 mask and 26 flat numbers).
  static msg::Transition transition(uint64_t serial) {
    msg::Transition t{};
    t.serial(serial);
    t.env_steps((serial + 1) * 30);
    t.ego_count(24);
    t.vehicle_count(60);
    t.mask_count(5);
    t.flat_count(26);
    for (std::size_t i = 0; i < 24; ++i)
      t.ego()[i] = t.ego_next()[i] = 0.1 * static_cast<double>(i);
    for (std::size_t i = 0; i < 5; ++i) t.mask()[i] = t.mask_next()[i] = 1.0;
    t.action(serial % 2);
    t.reward(1.0);
    t.steps(30);
    t.done(0);
    return t;
  }

  // Whether a /rosout line of `node` containing every one of `parts` arrives within 5 s.
  bool logged(const std::string& node, std::initializer_list<std::string> parts) {
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < deadline) {
      for (const auto& l : log_->samples()) {
        if (l.name() != node) continue;
        bool all = true;
        for (const auto& p : parts) all = all && l.msg().find(p) != std::string::npos;
        if (all) return true;
      }
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
  std::string lines() {
    std::string out;
    for (const auto& l : log_->samples()) out += "\n  [" + l.name() + "] " + l.msg();
    return out;
  }

  fs::path dir_;
  iahrl::testing::Inbox<rcl_interfaces::msg::Log>* log_ = nullptr;
};

TEST_F(DecisionRoles, TheLearnerLearnsFromTransitionsAndCountsWhatIsLost) {
  auto& params = inbox<msg::PolicyParameters>(
      "/decision/parameters", {iahrl::graph::Qos::latched().keep_last(10), {}, true});
  auto& stats = inbox<msg::DecisionStats>("/decision/stats");
  auto pub = publisher<msg::Transition>("/decision/transitions",
                                        iahrl::graph::Qos::ros_default().keep_last(100));
  load_learner();
  ASSERT_TRUE(params.wait(1)) << "the learner's policy before any update";
  EXPECT_EQ(params.samples()[0].version(), 0u);
  ASSERT_TRUE(wait_matched(pub));
  for (uint64_t s : {0, 1, 2, 5, 6, 7}) {  // 3 and 4 lost
    pub.publish(transition(s));
    std::this_thread::sleep_for(20ms);
  }
  msg::Transition other = transition(8);
  other.ego_count(12);  // another observation layout
  pub.publish(other);
  ASSERT_TRUE(stats.wait(3)) << lines();  // updates after the 4th, 5th and 6th transition
  EXPECT_EQ(stats.samples().back().updates(), 3u);
  for (int i = 0; i < 250 && params.samples().back().version() < 3; ++i)
    std::this_thread::sleep_for(20ms);
  EXPECT_EQ(params.samples().back().version(), 3u);
  EXPECT_EQ(params.samples().back().env_steps(), 8u * 30u) << "the actor's steps, as it counted";
  EXPECT_NE(params.samples()[0].values()[0], params.samples().back().values()[0]);
  EXPECT_TRUE(logged("learner", {"2 transitions lost (3 to 4; 2 in all)"})) << lines();
  EXPECT_TRUE(logged("learner", {"rejected a sample on /decision/transitions from publisher",
                                 "another observation layout (12/60/5/26"}))
      << lines();
}

// A learner killed after writing <checkpoint>.actors and before its checkpoint resumes from the
// checkpoint before, and <checkpoint>.actors still holds that one's record: the actors it knew
// are counted on, not taken afresh as where they stand.
TEST_F(DecisionRoles, ARestartedLearnerFindsTheActorsOfTheCheckpointBefore) {
  const auto learner = [this] {
    load("decision::AttentionSac", "learner",
         "{role: learner, policy: iahrl, mode: train, actions: 2, checkpoint_every: 1, "
         "checkpoint: " +
             (dir_ / "l.ckpt").string() + ", sac: {warmup: 4, batch: 4}}");
  };
  {
    auto pub = publisher<msg::Transition>("/decision/transitions",
                                          iahrl::graph::Qos::ros_default().keep_last(100));
    learner();
    ASSERT_TRUE(wait_matched(pub));
    for (uint64_t s : {0, 1, 2, 3}) pub.publish(transition(s));
    ASSERT_TRUE(logged("learner", {"at 1 updates", "from 1 actors"})) << lines();
    fs::copy_file(dir_ / "l.ckpt", dir_ / "l.ckpt.1");
    pub.publish(transition(4));
    ASSERT_TRUE(logged("learner", {"at 2 updates", "from 1 actors"})) << lines();
  }
  start({});  // the learner "killed": its checkpoint as it was before the last one
  fs::copy_file(dir_ / "l.ckpt.1", dir_ / "l.ckpt", fs::copy_options::overwrite_existing);
  watch_log();
  auto pub = publisher<msg::Transition>("/decision/transitions",
                                        iahrl::graph::Qos::ros_default().keep_last(100));
  learner();
  ASSERT_TRUE(logged("learner", {"loaded", "(1 updates"})) << lines();
  ASSERT_TRUE(wait_matched(pub));
  pub.publish(transition(0));  // a new actor (another writer)
  EXPECT_TRUE(logged("learner", {"at 2 updates", "from 2 actors"}))
      << "the actor of the checkpoint before, and the new one" << lines();
  for (const auto& l : log_->samples())
    EXPECT_EQ(l.msg().find("does not belong to this checkpoint"), std::string::npos) << l.msg();
}

TEST_F(DecisionRoles, AnActorTakesTheLearnersPolicyAndRejectsAWrongSize) {
  auto& params = inbox<msg::PolicyParameters>("/decision/parameters",
                                              {iahrl::graph::Qos::latched(), {}, true});
  load_learner();
  ASSERT_TRUE(params.wait(1));
  load_actor("actor");
  EXPECT_TRUE(logged("actor", {"policy version 0 from "})) << lines();
  auto pub = publisher<msg::PolicyParameters>("/decision/parameters", iahrl::graph::Qos::latched());
  ASSERT_TRUE(wait_matched(pub, 2));  // the actor and the inbox
  msg::PolicyParameters p = params.samples()[0];
  p.count(p.count() + 1);
  pub.publish(p);
  EXPECT_TRUE(logged("actor", {"rejected a sample on /decision/parameters from publisher",
                               "the wrong size: " + std::to_string(p.count()) + " values"}))
      << lines();
}

TEST_F(DecisionRoles, AnActorRejectsABadChecksum) {
  auto& params = inbox<msg::PolicyParameters>("/decision/parameters",
                                              {iahrl::graph::Qos::latched(), {}, true});
  load_learner();
  ASSERT_TRUE(params.wait(1));
  load_actor("actor");
  auto pub = publisher<msg::PolicyParameters>("/decision/parameters", iahrl::graph::Qos::latched());
  ASSERT_TRUE(wait_matched(pub, 2));
  msg::PolicyParameters p = params.samples()[0];
  p.values()[7] += 1.0;
  pub.publish(p);
  EXPECT_TRUE(logged("actor", {"from publisher", "a bad checksum (version 0)"})) << lines();
}

TEST_F(DecisionRoles, AnActorRejectsAnotherNetwork) {
  auto& params = inbox<msg::PolicyParameters>("/decision/parameters",
                                              {iahrl::graph::Qos::latched(), {}, true});
  load_learner();  // iahrl's attention network
  ASSERT_TRUE(params.wait(1));
  load_actor("actor", "hctrl");  // an MLP: the learner's parameters are not its own
  EXPECT_TRUE(logged("actor", {"from publisher", "parameters of another network"})) << lines();
}

class DecisionActorEpisode : public DecisionRoles {
 protected:
  // Loads an actor with `params` and drives it through an episode of three steps that ends in a
  // collision (task rewards 0, 0.5, -2: the task's lambda_c 2 at the collision); the option's
  // transition it publishes. Starts a fresh graph afterwards.
  msg::Transition episode(const std::string& name, const std::string& params) {
    auto& transitions = inbox<msg::Transition>("/decision/transitions");
    auto& decisions = inbox<msg::Decision>("/decision/behavior");
    load("decision::AttentionSac", name, params);
    auto behaviors = publisher<msg::Behaviors>("/imagination/behaviors");
    auto predictions = publisher<msg::PredictedObjects>("/perception/predictions");
    auto steps = publisher<msg::StepResult>("/sim/step");
    auto egos = publisher<msg::EgoState>("/sim/ego");
    msg::Transition t{};
    if (!(wait_matched(behaviors) && wait_matched(predictions) && wait_matched(steps) &&
          wait_matched(egos))) {
      ADD_FAILURE() << "the actor's inputs did not match";
      return t;
    }
    const double rewards[3] = {0.0, 0.5, -2.0};
    for (uint64_t k = 0; k < 3; ++k) {
      msg::StepStamp stamp;
      stamp.step(k);
      stamp.episode(1);
      msg::Behaviors b{};
      b.stamp(stamp);
      b.count(2);
      msg::PredictedObjects p{};
      p.stamp(stamp);
      msg::StepResult r{};
      r.stamp(stamp);
      r.episode_steps(static_cast<uint32_t>(k));
      r.reward(rewards[k]);
      if (k == 2) {
        r.done(true);
        r.collision(true);
        r.reason(msg::StepResult_Constants::REASON_COLLISION);
      }
      msg::EgoState e{};
      e.stamp(stamp);
      e.length_m(4.5);
      behaviors.publish(b);
      predictions.publish(p);
      steps.publish(r);
      egos.publish(e);
      if (!decisions.wait(k + 1)) {
        ADD_FAILURE() << "no decision for step " << k << lines();
        return t;
      }
    }
    if (transitions.wait(1))
      t = transitions.samples()[0];
    else
      ADD_FAILURE() << "no transition" << lines();
    start({});  // a fresh graph and fresh inboxes
    watch_log();
    return t;
  }
};

// The option's transition carries r_1 + gamma (r_2 - penalty), the reward the task gave less the
// extra collision penalty at the collision step, and is terminal. By default (no penalty) it is
// the task's reward as it came.
TEST_F(DecisionActorEpisode, AnActorLearnsTheTaskRewardLessTheCollisionPenalty) {
  for (const double penalty : {8.0, 0.0}) {
    const msg::Transition t = episode(
        penalty > 0 ? "actor" : "actor_paper",
        "{role: actor, policy: iahrl, mode: train, actions: 2, sac: {gamma: 0.5, "
        "intra_option_stride: 0" +
            (penalty > 0 ? ", extra_collision_penalty: " + std::to_string(penalty) : "") + "}}");
    EXPECT_DOUBLE_EQ(t.reward(), 0.5 + 0.5 * (-2.0 - penalty)) << "penalty " << penalty;
    EXPECT_EQ(t.done(), 1u);
    EXPECT_EQ(t.steps(), 2.0);
  }
  EXPECT_THROW(load("decision::AttentionSac", "bad",
                    "{role: actor, policy: iahrl, mode: train, actions: 2, sac: "
                    "{extra_collision_penalty: -1.0}}"),
               std::exception);
}

// decision.clearance: every token two numbers wider on the wire (2 behaviours x (12 + 2), 5
// vehicles x (12 + 2)).
TEST_F(DecisionActorEpisode, ClearanceWidensEveryTokenOnTheWire) {
  const msg::Transition plain =
      episode("actor", "{role: actor, policy: iahrl, mode: train, actions: 2}");
  EXPECT_EQ(plain.ego_count(), 24u);
  EXPECT_EQ(plain.vehicle_count(), 60u);
  const msg::Transition wide = episode(
      "actor_clear", "{role: actor, policy: iahrl, mode: train, actions: 2, clearance: true}");
  EXPECT_EQ(wide.ego_count(), 28u);
  EXPECT_EQ(wide.vehicle_count(), 70u);
  EXPECT_EQ(wide.mask_count(), 5u);
  // behaviours without points (the test's are empty): all zeros, their clearance too
  for (std::size_t i = 0; i < 28; ++i) EXPECT_EQ(wide.ego()[i], 0.0) << i;
}

}  // namespace
