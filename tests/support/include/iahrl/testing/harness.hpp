#pragma once
// The component test harness: a GoogleTest fixture that runs a container in-process on this
// test's own domain, localhost only, loads components by class name with parameters, publishes
// inputs and awaits outputs with a timeout.
//
//   class TalkerTest : public iahrl::testing::ComponentHarness {};
//   TEST_F(TalkerTest, PublishesPings) {
//     load("demo::Talker", "talker", "{rate_hz: 50.0, count: 3}");
//     auto& pings = inbox<iahrl_msgs::msg::Ping>("/ping");
//     ASSERT_TRUE(pings.wait(3, 5s));
//   }

#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "iahrl/graph/component.hpp"
#include "iahrl/graph/container.hpp"

namespace iahrl::testing {

// Copies of the samples that arrived on a topic.
template <class Msg>
class Inbox {
 public:
  void push(const Msg& m) {
    {
      std::lock_guard lock(mutex_);
      samples_.push_back(m);
    }
    cv_.notify_all();
  }
  // True once at least `n` samples arrived, false after `timeout`.
  bool wait(std::size_t n, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return samples_.size() >= n; });
  }
  std::vector<Msg> samples() const {
    std::lock_guard lock(mutex_);
    return {samples_.begin(), samples_.end()};
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return samples_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Msg> samples_;
};

struct HarnessOptions {
  int threads = 1;
  graph::OnError on_error = graph::OnError::kShutdown;
  bool use_sim_time = false;
};

class ComponentHarness : public ::testing::Test {
 protected:
  void SetUp() override { start({}); }
  void TearDown() override {
    inboxes_.clear();
    container_.reset();
  }

  // (Re)starts the container with other options; drops what was loaded.
  void start(const HarnessOptions& options);

  // Loads `plugin` as `name` with parameters given as a YAML map ("{a: 1, b: x}").
  // Throws what Container::add throws.
  void load(const std::string& plugin, const std::string& name, const std::string& params = "{}",
            const std::string& ns = "/", const graph::Remaps& remaps = {});

  // A publisher owned by the harness (a node named "harness").
  template <class Msg>
  graph::Publisher<Msg> publisher(const std::string& topic,
                                  const graph::Qos& qos = graph::Qos::ros_default()) {
    return context().publisher<Msg>(topic, qos);
  }

  // Collects copies of what arrives on `topic`.
  template <class Msg>
  Inbox<Msg>& inbox(const std::string& topic,
                    graph::SubscriptionOptions<Msg> options = graph::SubscriptionOptions<Msg>{}) {
    auto box = std::make_shared<Inbox<Msg>>();
    context().subscribe<Msg>(
        topic, [box](const Msg& m) { box->push(m); }, std::move(options));
    inboxes_.push_back(box);
    return *box;
  }

  // Waits until `pub` has matched `n` readers (discovery is asynchronous even in-process).
  template <class Msg>
  bool wait_matched(const graph::Publisher<Msg>& pub, std::size_t n = 1,
                    std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (pub.matched_readers() < n) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  graph::Container& container() { return *container_; }
  graph::Context& context();

 private:
  std::unique_ptr<graph::Container> container_;
  graph::Context* context_ = nullptr;
  std::vector<std::shared_ptr<void>> inboxes_;
};

// A Parameters object from a YAML map text, each value located at "<where>:line:col".
graph::Parameters parameters(const std::string& yaml, const std::string& where = "test");

}  // namespace iahrl::testing
