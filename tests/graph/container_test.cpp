// The container through the component test harness: loading, delivery, loans without copies,
// validation, the exception boundary, sim time.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "iahrl/graph/errors.hpp"
#include "iahrl/testing/harness.hpp"
#include "iahrl_msgs/msg/ping.hpp"
#include "rcl_interfaces/msg/log.hpp"
#include "rosgraph_msgs/msg/clock.hpp"
#include "std_msgs/msg/string.hpp"

namespace {

using namespace std::chrono_literals;
using iahrl::graph::ClockKind;
using iahrl::graph::GraphError;
using iahrl_msgs::msg::Ping;

class Container : public iahrl::testing::ComponentHarness {
 protected:
  // Publishes a loaned Ping with this sequence number.
  static void send(iahrl::graph::Publisher<Ping>& pub, uint64_t seq) {
    auto s = pub.loan_zeroed();
    s->seq(seq);
    s->sent_steady_ns(1);
    pub.publish(std::move(s));
  }
  static bool eventually(const std::function<bool()>& f, std::chrono::milliseconds t = 10s) {
    const auto deadline = std::chrono::steady_clock::now() + t;
    while (!f()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(5ms);
    }
    return true;
  }
};

TEST_F(Container, TalkerPublishesToListenersInOrder) {
  auto& pings = inbox<Ping>("/ping");
  auto& chatter = inbox<std_msgs::msg::String>("/chatter");
  load("demo::Talker", "talker", "{rate_hz: 50.0, count: 3}");
  ASSERT_TRUE(pings.wait(3));
  ASSERT_TRUE(chatter.wait(3));
  const auto got = pings.samples();
  for (uint64_t i = 0; i < 3; ++i) EXPECT_EQ(got[i].seq(), i);
  EXPECT_EQ(chatter.samples()[0].data(), "hello world: 0");
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(pings.size(), 3u) << "count: 3 stops the talker";
}

TEST_F(Container, EchoRelaysThroughRemappedTopics) {
  load("demo::Echo", "relay", "{}", "/", {{"/relay/input", "/in"}, {"/relay/output", "/out"}});
  auto& out = inbox<Ping>("/out");
  auto in = publisher<Ping>("/in");
  ASSERT_TRUE(wait_matched(in));
  send(in, 7);
  ASSERT_TRUE(out.wait(1));
  EXPECT_EQ(out.samples()[0].seq(), 7u);
}

TEST_F(Container, LoanedSamplesReachInProcessReadersWithoutACopy) {
  std::atomic<const void*> seen{nullptr}, seen_copy{nullptr};
  context().subscribe<Ping>("/zc", [&](const Ping& m) { seen = &m; });
  iahrl::graph::SubscriptionOptions<Ping> copy;
  copy.copy = true;
  context().subscribe<Ping>(
      "/zc", [&](const Ping& m) { seen_copy = &m; }, copy);
  auto pub = publisher<Ping>("/zc");
  ASSERT_TRUE(wait_matched(pub, 2));
  auto s = pub.loan_zeroed();
  const void* loaned = s.get();
  s->sent_steady_ns(1);
  pub.publish(std::move(s));
  ASSERT_TRUE(eventually([&] { return seen.load() && seen_copy.load(); }));
  EXPECT_EQ(seen.load(), loaned) << "the reader got the writer's own sample memory";
  EXPECT_NE(seen_copy.load(), loaned) << "copy: true deserializes into a private sample";
}

TEST_F(Container, ValidationHookDropsBadSamplesWithAWarning) {
  iahrl::graph::SubscriptionOptions<Ping> options;
  options.validate = [](const Ping& p) -> std::optional<std::string> {
    if (p.seq() == 13) return "seq 13 is unlucky";
    return std::nullopt;
  };
  auto& box = inbox<Ping>("/checked", options);
  auto pub = publisher<Ping>("/checked");
  ASSERT_TRUE(wait_matched(pub));
  send(pub, 13);
  send(pub, 14);
  ASSERT_TRUE(box.wait(1));
  std::this_thread::sleep_for(50ms);
  ASSERT_EQ(box.size(), 1u);
  EXPECT_EQ(box.samples()[0].seq(), 14u);
}

TEST_F(Container, ConstructorFailureNamesTheComponent) {
  try {
    load("demo::Thrower", "thrower", "{where: constructor}");
    FAIL() << "the constructor's exception was swallowed";
  } catch (const GraphError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("component 'thrower' (demo::Thrower)"), std::string::npos) << what;
    EXPECT_NE(what.find("thrown in the constructor, as asked"), std::string::npos) << what;
  }
  EXPECT_FALSE(container().stopped());
}

// Samples that queued for a component while its constructor ran are dropped when it throws: no
// callback reaches the object that has gone (each constructor subscribes, then throws 0.5 s
// later while pings keep coming).
TEST_F(Container, SamplesQueuedForAConstructorThatThrowsAreDropped) {
  // two workers: the queued drain can run on the other the moment the constructor's task ends
  start({.threads = 2, .on_error = iahrl::graph::OnError::kShutdown, .use_sim_time = false});
  iahrl::graph::SubscriptionOptions<rcl_interfaces::msg::Log> lopts;
  lopts.qos = iahrl::graph::Qos::ros_default().keep_last(1000);
  lopts.copy = true;
  auto& lines = inbox<rcl_interfaces::msg::Log>("/rosout", lopts);
  auto pub = publisher<Ping>("/late_input");
  std::atomic<bool> sending{true}, send_failed{false};
  std::thread sender([&] {
    try {
      for (uint64_t i = 0; sending.load(); ++i) {
        send(pub, i);
        std::this_thread::sleep_for(2ms);
      }
    } catch (const std::exception&) {
      send_failed.store(true);
    }
  });
  // six of them: which of the drain and the failed flag comes first is a race (the drain won 2
  // of 5 single tries when the flag was set only after the constructor's task had returned)
  for (int k = 0; k < 6; ++k) {
    const std::string name = "thrower_" + std::to_string(k);
    EXPECT_THROW(load("demo::Thrower", name, "{where: late_constructor}", "/",
                      {{"/" + name + "/input", "/late_input"}}),
                 GraphError);
  }
  std::this_thread::sleep_for(300ms);
  sending.store(false);
  sender.join();
  EXPECT_FALSE(send_failed.load()) << "the harness could not publish";
  std::this_thread::sleep_for(100ms);
  for (const auto& l : lines.samples())
    EXPECT_EQ(l.msg().find("a sample reached"), std::string::npos) << l.msg();
  EXPECT_FALSE(container().stopped());
}

// A flood of bad samples: every one dropped, the good ones after it delivered, and the log gets
// one line naming the topic and the publisher's GID (rate-limited), not one line per sample.
TEST_F(Container, RejectedSamplesAreReportedOncePerPeriodWithThePublisher) {
  iahrl::graph::SubscriptionOptions<rcl_interfaces::msg::Log> lopts;
  lopts.qos = iahrl::graph::Qos::ros_default().keep_last(1000);
  lopts.copy = true;
  auto& lines = inbox<rcl_interfaces::msg::Log>("/rosout", lopts);
  iahrl::graph::SubscriptionOptions<Ping> options;
  options.validate = [](const Ping& p) -> std::optional<std::string> {
    if (p.seq() >= 1000) return "seq over 1000";
    return std::nullopt;
  };
  auto& box = inbox<Ping>("/checked", options);
  auto pub = publisher<Ping>("/checked");
  ASSERT_TRUE(wait_matched(pub));
  for (uint64_t i = 0; i < 300; ++i) send(pub, 1000 + i);
  for (uint64_t i = 0; i < 5; ++i) send(pub, i);
  ASSERT_TRUE(box.wait(5));
  std::this_thread::sleep_for(200ms);
  ASSERT_EQ(box.size(), 5u) << "only the good samples are delivered";
  for (uint64_t i = 0; i < 5; ++i) EXPECT_EQ(box.samples()[i].seq(), i);

  std::vector<std::string> warnings;
  for (const auto& l : lines.samples())
    if (l.msg().find("rejected") != std::string::npos) warnings.push_back(l.msg());
  ASSERT_EQ(warnings.size(), 1u) << "300 rejections within the period: one line";
  EXPECT_NE(warnings[0].find("/checked"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("seq over 1000"), std::string::npos) << warnings[0];
  // the harness's writer: its GUID starts with the participant's prefix (vendor 01.0f)
  EXPECT_NE(warnings[0].find("from publisher 01.0f."), std::string::npos) << warnings[0];
}

TEST(RejectionLog, CountsEverySampleAndReportsWhatItHeldBack) {
  iahrl::graph::RejectionLog log("/t", std::chrono::milliseconds(50));
  auto lines = std::make_shared<std::vector<std::string>>();
  const iahrl::graph::Logger logger(
      "test", std::make_shared<const iahrl::graph::LogSink>(
                  [lines](const std::string&, iahrl::graph::LogLevel, const std::string& m,
                          const std::source_location&) { lines->push_back(m); }));
  iahrl::graph::SampleMeta meta;
  meta.publisher_gid = {1, 15, 0xab};
  for (int i = 0; i < 10; ++i) log.reject(logger, "bad", meta);
  EXPECT_EQ(log.rejected(), 10u);
  ASSERT_EQ(lines->size(), 1u);
  std::this_thread::sleep_for(60ms);
  log.reject(logger, "worse", meta);
  ASSERT_EQ(lines->size(), 2u);
  EXPECT_NE((*lines)[1].find("rejected 10 samples on /t since the last report"), std::string::npos)
      << (*lines)[1];
  EXPECT_NE((*lines)[1].find("worse"), std::string::npos);
  EXPECT_EQ(log.rejected(), 11u);
  EXPECT_EQ(iahrl::graph::gid_string(meta.publisher_gid),
            "01.0f.ab.00.00.00.00.00.00.00.00.00.00.00.00.00");
}

TEST_F(Container, CallbackFailureStopsTheContainerWithExitCode1) {
  load("demo::Thrower", "thrower", "{where: callback}");
  auto pub = publisher<Ping>("/thrower/input");
  ASSERT_TRUE(wait_matched(pub));
  send(pub, 1);
  ASSERT_TRUE(eventually([&] { return container().stopped(); }));
  EXPECT_EQ(container().exit_code(), 1);
  ASSERT_EQ(container().failures().size(), 1u);
  EXPECT_NE(container().failures()[0].find("component 'thrower' (demo::Thrower): "
                                           "/thrower/input: thrown in a callback"),
            std::string::npos)
      << container().failures()[0];
}

TEST_F(Container, ContinuePolicyIsolatesTheFailingComponent) {
  start({.threads = 1, .on_error = iahrl::graph::OnError::kContinue, .use_sim_time = false});
  load("demo::Thrower", "thrower", "{where: timer}");
  load("demo::Echo", "relay", "{}", "/", {{"/relay/input", "/in"}, {"/relay/output", "/out"}});
  ASSERT_TRUE(eventually([&] { return !container().failures().empty(); }));
  auto& out = inbox<Ping>("/out");
  auto in = publisher<Ping>("/in");
  ASSERT_TRUE(wait_matched(in));
  send(in, 5);
  ASSERT_TRUE(out.wait(1));
  EXPECT_FALSE(container().stopped());
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(container().failures().size(), 1u) << "a failed component gets no more callbacks";
}

TEST_F(Container, UnknownPluginsAndMissingParametersAreClearErrors) {
  try {
    load("demo::Nope", "x");
    FAIL();
  } catch (const iahrl::graph::PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown plugin 'demo::Nope' (known: "), std::string::npos)
        << e.what();
  }
  try {
    load("demo::Talker", "talker", "{count: 1}");
    FAIL();
  } catch (const iahrl::graph::ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("parameter 'rate_hz' (double) is required"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(Container, OneTopicHasOneType) {
  auto pub = publisher<Ping>("/typed");
  EXPECT_EQ(pub.topic(), "/typed");
  EXPECT_THROW(inbox<std_msgs::msg::String>("/typed"), GraphError);
}

TEST_F(Container, SimTimersFollowTheClockTopic) {
  start({.threads = 1, .on_error = iahrl::graph::OnError::kShutdown, .use_sim_time = true});
  std::atomic<int> ticks{0};
  context().timer(
      100ms, [&] { ++ticks; }, ClockKind::kSim);
  auto clock = publisher<rosgraph_msgs::msg::Clock>("/clock");
  ASSERT_TRUE(wait_matched(clock));
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(ticks, 0) << "no /clock, no sim time";
  for (int i = 1; i <= 10; ++i) {
    rosgraph_msgs::msg::Clock c;
    c.clock().sec(i / 10);
    c.clock().nanosec((i % 10) * 100000000u);
    clock.publish(c);
    // each time taken before the next (/clock keeps the last sample only, as in ROS 2: a
    // second one before the first is read would skip a period)
    ASSERT_TRUE(
        eventually([&] { return context().now(ClockKind::kSim).ns == i * 100000000LL; }, 5s))
        << "sim time after clock " << i;
  }
  ASSERT_TRUE(eventually([&] { return ticks.load() == 10; }, 5s)) << ticks;
  EXPECT_EQ(context().now(ClockKind::kSim).ns, 1000000000);
}

TEST_F(Container, MultiThreadedExecutorRunsAChain) {
  start({.threads = 2, .on_error = iahrl::graph::OnError::kShutdown, .use_sim_time = false});
  load("demo::Echo", "a", "{}", "/", {{"/a/input", "/in"}, {"/a/output", "/mid"}});
  load("demo::Echo", "b", "{}", "/", {{"/b/input", "/mid"}, {"/b/output", "/out"}});
  auto& out = inbox<Ping>("/out");
  auto in = publisher<Ping>("/in");
  ASSERT_TRUE(wait_matched(in));
  const auto last_seq = [&]() -> int64_t {
    const auto got = out.samples();
    return got.empty() ? -1 : static_cast<int64_t>(got.back().seq());
  };
  // The middle edge matches on its own time: seq 0 goes out until one comes through the chain.
  ASSERT_TRUE(eventually([&] {
    send(in, 0);
    return eventually([&] { return out.size() > 0; }, 100ms);
  }));
  // Then 1..49 in bursts of 5, each burst through before the next, so no hop's keep_last(10)
  // history can overwrite a sample before it is read, however slow the machine.
  for (uint64_t first = 1; first < 50; first += 5) {
    const uint64_t end = std::min<uint64_t>(first + 5, 50);
    for (uint64_t i = first; i < end; ++i) send(in, i);
    ASSERT_TRUE(eventually([&] { return last_seq() == static_cast<int64_t>(end - 1); }))
        << "burst " << first << ".." << end - 1 << " stopped at " << last_seq();
  }
  // Warm-up copies of seq 0 (any number, all first), then every sample once, in order.
  const auto got = out.samples();
  std::size_t k = 0;
  while (k < got.size() && got[k].seq() == 0) ++k;
  ASSERT_GE(k, 1u);
  ASSERT_EQ(got.size() - k, 49u);
  for (uint64_t i = 1; i < 50; ++i) EXPECT_EQ(got[k + i - 1].seq(), i);
}

}  // namespace
