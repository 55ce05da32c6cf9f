#pragma once
// A small executor: a ready queue of per-component task groups and a timer heap, served by N
// threads. Tasks of one group never run concurrently, in the order they were posted; groups run
// in parallel when N > 1. Wall timers fire on the threads; one wake-up per delivered sample.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace iahrl::graph {

class Executor {
 public:
  class Group;  // one per component

  explicit Executor(int threads);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  Group* create_group();
  // Queues `task` on `group` (any thread).
  void post(Group* group, std::function<void()> task);
  // Fires `callback` on `group` every `period` of steady time from now.
  void add_timer(Group* group, std::chrono::nanoseconds period, std::function<void()> callback);

  // Starts the worker threads; stop() asks them to finish the running tasks and return;
  // join() waits. Pending tasks are dropped at stop.
  void start();
  void stop();
  void join();
  bool stopping() const;
  int threads() const noexcept { return threads_; }

 private:
  struct Timer {
    std::chrono::steady_clock::time_point due;
    std::chrono::nanoseconds period;
    Group* group;
    std::shared_ptr<std::function<void()>> callback;
  };
  void work();

  const int threads_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::unique_ptr<Group>> groups_;
  std::deque<Group*> ready_;
  std::vector<Timer> timers_;  // a min-heap on `due`
  std::vector<std::thread> workers_;
  bool stop_ = false;
};

}  // namespace iahrl::graph
