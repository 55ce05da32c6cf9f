#pragma once
// A small executor: a ready queue of per-component task groups and a timer heap, served by N
// threads. Tasks of one group never run concurrently, in the order they were posted; groups run
// in parallel when N > 1. Wall timers fire on the threads.
//
// Waking (N > 1): with Wake::kEager every post that makes a group ready wakes a sleeping thread.
// With Wake::kLazy a post from one of the executor's own threads wakes none while the posting
// task is short: that thread takes the work itself when its task returns (a sequential chain of
// callbacks stays on one thread, cache-hot, without a futex wake and a migration per hand-off).
// A posting task that has run for `lazy_after` or longer wakes a thread as kEager does, and a
// task about to do long work after publishing calls wake_idle() so that what it queued runs in
// parallel. Posts from other threads (DDS listener threads, foreign samples) always wake.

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

enum class Wake : uint8_t { kEager, kLazy };

class Executor {
 public:
  class Group;  // one per component

  explicit Executor(int threads, Wake wake = Wake::kEager,
                    std::chrono::microseconds lazy_after = std::chrono::microseconds(1000));
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  Group* create_group();
  // Queues `task` on `group` (any thread).
  void post(Group* group, std::function<void()> task);
  // Wakes a sleeping thread when tasks are waiting (for a task about to do long work).
  void wake_idle();
  // Fires `callback` on `group` every `period` of steady time from now.
  void add_timer(Group* group, std::chrono::nanoseconds period, std::function<void()> callback);

  // Starts the worker threads; stop() asks them to finish the running tasks and return;
  // join() waits. Pending tasks are dropped at stop.
  void start();
  void stop();
  void join();
  bool stopping() const;
  int threads() const noexcept { return threads_; }
  Wake wake() const noexcept { return wake_; }

 private:
  struct Timer {
    std::chrono::steady_clock::time_point due;
    std::chrono::nanoseconds period;
    Group* group;
    std::shared_ptr<std::function<void()>> callback;
  };
  void work();

  const int threads_;
  const Wake wake_;
  const std::chrono::microseconds lazy_after_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::unique_ptr<Group>> groups_;
  std::deque<Group*> ready_;
  std::vector<Timer> timers_;  // a min-heap on `due`
  std::vector<std::thread> workers_;
  bool stop_ = false;
};

}  // namespace iahrl::graph
