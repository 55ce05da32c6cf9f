// iahrl::graph::StepSync in a live container: one call per step whatever the order within it,
// steps that never complete, episode changes, stale samples, retry, and the queue bound.
#include "iahrl/graph/step_sync.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "iahrl/testing/harness.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/ping.hpp"

namespace {

using namespace std::chrono_literals;
using iahrl::graph::StepKey;
using iahrl::graph::StepSync;
using iahrl::graph::StepSyncOptions;
using iahrl_msgs::msg::EgoState;
using iahrl_msgs::msg::Ping;

struct Call {
  StepKey key;
  uint64_t seq;  // from the Ping
  double x;      // from the EgoState
  uint64_t dropped;
};

class StepSyncTest : public iahrl::testing::ComponentHarness {
 protected:
  // A sync of /a (Ping) and /b (EgoState); /poke (Ping) calls retry(). `use` decides what the
  // handler answers.
  void make(StepSyncOptions options = {}) {
    sync_.emplace(
        context(), std::array<std::string, 2>{"/a", "/b"},
        [this](const Ping& p, const EgoState& e) {
          std::lock_guard lock(mutex_);
          if (!use_) {
            ++refused_;
            cv_.notify_all();
            return false;
          }
          calls_.push_back({iahrl::graph::step_key(p), p.seq(), e.x_m(), sync_->dropped_steps()});
          cv_.notify_all();
          return true;
        },
        std::tuple<iahrl::graph::SubscriptionOptions<Ping>,
                   iahrl::graph::SubscriptionOptions<EgoState>>{},
        options);
    sync_->on_episode([this](uint64_t e) {
      std::lock_guard lock(mutex_);
      episodes_.push_back(e);
    });
    context().subscribe<Ping>("/poke", [this](const Ping&) { sync_->retry(); });
    a_.emplace(publisher<Ping>("/a"));
    b_.emplace(publisher<EgoState>("/b"));
    poke_.emplace(publisher<Ping>("/poke"));
    ASSERT_TRUE(wait_matched(*a_));
    ASSERT_TRUE(wait_matched(*b_));
    ASSERT_TRUE(wait_matched(*poke_));
  }

  void a(uint64_t episode, uint64_t step) {
    Ping p;
    p.stamp().episode(episode);
    p.stamp().step(step);
    p.seq(step * 10);
    a_->publish(p);
  }
  void b(uint64_t episode, uint64_t step) {
    EgoState e;
    e.stamp().episode(episode);
    e.stamp().step(step);
    e.x_m(static_cast<double>(step));
    b_->publish(e);
  }
  void poke() { poke_->publish(Ping{}); }

  // Waits for `n` calls in all; false on timeout.
  bool wait_calls(std::size_t n, std::chrono::milliseconds timeout = 5s) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return calls_.size() >= n; });
  }
  bool wait_refused(int n) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, 5s, [&] { return refused_ >= n; });
  }
  std::vector<Call> calls() {
    std::lock_guard lock(mutex_);
    return calls_;
  }
  // Lets the executor drain what was published (samples go through DDS even in-process).
  static void settle() { std::this_thread::sleep_for(200ms); }

  std::optional<StepSync<Ping, EgoState>> sync_;
  std::optional<iahrl::graph::Publisher<Ping>> a_, poke_;
  std::optional<iahrl::graph::Publisher<EgoState>> b_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Call> calls_;
  std::vector<uint64_t> episodes_;
  bool use_ = true;
  int refused_ = 0;

  void TearDown() override {
    a_.reset();
    b_.reset();
    poke_.reset();
    ComponentHarness::TearDown();  // the container (and its callbacks) go before the sync
    sync_.reset();
  }
};

TEST_F(StepSyncTest, OneCallPerStepWhateverTheOrderWithinIt) {
  make();
  for (uint64_t k = 0; k < 6; ++k) {
    if (k % 2 == 0) {
      a(0, k);
      b(0, k);
    } else {
      b(0, k);
      a(0, k);
    }
    ASSERT_TRUE(wait_calls(k + 1)) << "step " << k;
  }
  settle();
  const auto got = calls();
  ASSERT_EQ(got.size(), 6u);
  for (uint64_t k = 0; k < 6; ++k) {
    EXPECT_EQ(got[k].key.step, k);
    EXPECT_EQ(got[k].seq, k * 10) << "the Ping of the same step";
    EXPECT_DOUBLE_EQ(got[k].x, static_cast<double>(k)) << "the EgoState of the same step";
    EXPECT_EQ(got[k].dropped, 0u);
  }
}

TEST_F(StepSyncTest, AStepThatNeverCompletesIsDroppedAndDoesNotHoldUpTheNext) {
  make();
  a(0, 3);  // /b never sends step 3
  settle();
  EXPECT_TRUE(calls().empty());
  b(0, 4);
  a(0, 4);
  ASSERT_TRUE(wait_calls(1));
  EXPECT_EQ(calls()[0].key.step, 4u);
  EXPECT_EQ(calls()[0].dropped, 1u) << "step 3 dropped (with a warning) once step 4 completed";
}

TEST_F(StepSyncTest, ANewEpisodeDropsTheOldOneAndIsAnnouncedOnce) {
  make();
  a(0, 0);
  b(0, 0);
  ASSERT_TRUE(wait_calls(1));
  a(0, 1);  // left incomplete when episode 1 begins
  settle();
  b(1, 0);
  a(1, 0);
  ASSERT_TRUE(wait_calls(2));
  b(1, 1);
  a(1, 1);
  ASSERT_TRUE(wait_calls(3));
  const auto got = calls();
  EXPECT_EQ(got[1].key.episode, 1u);
  EXPECT_EQ(got[1].key.step, 0u);
  EXPECT_EQ(got[1].dropped, 1u);
  std::lock_guard lock(mutex_);
  EXPECT_EQ(episodes_, (std::vector<uint64_t>{0, 1}));
}

// An episode's last step and the next one's start published back to back: a reader drains its
// topic before the next reader runs, so /a's start of episode 1 arrives before /b's last step
// of episode 0, which still completes and is delivered before the new episode.
TEST_F(StepSyncTest, AnEpisodesLastStepOvertakenByTheNextStartStillCompletes) {
  make();
  a(0, 7);
  a(1, 8);
  settle();  // both of /a taken before /b's
  b(0, 7);
  b(1, 8);
  ASSERT_TRUE(wait_calls(2));
  const auto got = calls();
  EXPECT_EQ(got[0].key.episode, 0u);
  EXPECT_EQ(got[0].key.step, 7u);
  EXPECT_EQ(got[1].key.episode, 1u);
  EXPECT_EQ(got[1].dropped, 0u);
  std::lock_guard lock(mutex_);
  EXPECT_EQ(episodes_, (std::vector<uint64_t>{0, 1}));
}

TEST_F(StepSyncTest, StaleSamplesAndStragglersOfOldEpisodesAreIgnored) {
  make();
  a(2, 5);
  b(2, 5);
  ASSERT_TRUE(wait_calls(1));
  a(2, 4);  // older than the step used
  b(2, 4);
  a(1, 9);  // an episode that is over
  b(1, 9);
  settle();
  EXPECT_EQ(calls().size(), 1u);
  b(2, 6);
  a(2, 6);
  ASSERT_TRUE(wait_calls(2));
  EXPECT_EQ(calls()[1].key.step, 6u);
  EXPECT_EQ(calls()[1].dropped, 0u) << "ignored samples are not steps dropped";
}

TEST_F(StepSyncTest, ALateJoinerStartsAtTheFirstStepItSeesComplete) {
  make();
  b(3, 57);  // joined in the middle of episode 3: /a's step 57 went by before
  a(3, 58);
  b(3, 58);
  ASSERT_TRUE(wait_calls(1));
  EXPECT_EQ(calls()[0].key.episode, 3u);
  EXPECT_EQ(calls()[0].key.step, 58u);
  std::lock_guard lock(mutex_);
  EXPECT_EQ(episodes_, (std::vector<uint64_t>{3})) << "the episode it joined, announced once";
}

TEST_F(StepSyncTest, AStepTheHandlerKeepsIsOfferedAgainByRetry) {
  make();
  {
    std::lock_guard lock(mutex_);
    use_ = false;
  }
  a(0, 7);
  b(0, 7);
  ASSERT_TRUE(wait_refused(1));
  {
    std::lock_guard lock(mutex_);
    use_ = true;
  }
  poke();
  ASSERT_TRUE(wait_calls(1));
  EXPECT_EQ(calls()[0].key.step, 7u);
  poke();  // nothing left to offer
  settle();
  EXPECT_EQ(calls().size(), 1u);
}

TEST_F(StepSyncTest, TheQueueIsBoundedPerTopic) {
  StepSyncOptions o;
  o.queue_steps = 2;
  make(o);
  a(0, 0);
  a(0, 1);
  a(0, 2);  // step 0 goes: the queue holds 2
  settle();
  b(0, 0);  // too late: step 0 was dropped, and this opens a new pending entry on /b only
  b(0, 2);
  ASSERT_TRUE(wait_calls(1));
  EXPECT_EQ(calls()[0].key.step, 2u);
  EXPECT_GE(calls()[0].dropped, 2u) << "step 0 (queue) and step 1 (incomplete) dropped";
}

}  // namespace
