#include "iahrl/graph/executor.hpp"

#include <algorithm>

namespace iahrl::graph {

class Executor::Group {
 public:
  std::deque<std::function<void()>> tasks;
  bool queued = false;  // in ready_
  bool active = false;  // a thread runs one of its tasks
};

namespace {
bool later(const auto& a, const auto& b) { return a.due > b.due; }
}  // namespace

Executor::Executor(int threads, Wake wake, std::chrono::microseconds lazy_after)
    : threads_(std::max(1, threads)), wake_(wake), lazy_after_(lazy_after) {}

Executor::~Executor() {
  stop();
  join();
}

Executor::Group* Executor::create_group() {
  std::lock_guard lock(mutex_);
  groups_.push_back(std::make_unique<Group>());
  return groups_.back().get();
}

namespace {
// The executor whose worker this thread is (null on other threads), and when its current task
// began.
thread_local const Executor* tl_worker_of = nullptr;
thread_local std::chrono::steady_clock::time_point tl_task_began;
}  // namespace

void Executor::post(Group* group, std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    if (stop_) return;
    group->tasks.push_back(std::move(task));
    if (group->queued || group->active) return;
    group->queued = true;
    ready_.push_back(group);
  }
  if (wake_ == Wake::kLazy && threads_ > 1 && tl_worker_of == this &&
      std::chrono::steady_clock::now() - tl_task_began < lazy_after_)
    return;  // this thread takes it when its task returns
  cv_.notify_one();
}

void Executor::wake_idle() {
  {
    std::lock_guard lock(mutex_);
    if (ready_.empty()) return;
  }
  cv_.notify_one();
}

void Executor::add_timer(Group* group, std::chrono::nanoseconds period,
                         std::function<void()> callback) {
  {
    std::lock_guard lock(mutex_);
    timers_.push_back({std::chrono::steady_clock::now() + period, period, group,
                       std::make_shared<std::function<void()>>(std::move(callback))});
    std::push_heap(timers_.begin(), timers_.end(), later<Timer, Timer>);
  }
  cv_.notify_one();
}

void Executor::start() {
  std::lock_guard lock(mutex_);
  for (int i = static_cast<int>(workers_.size()); i < threads_; ++i) {
    workers_.emplace_back([this] { work(); });
  }
}

void Executor::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    ready_.clear();
    for (auto& g : groups_) {
      g->tasks.clear();
      g->queued = false;
    }
  }
  cv_.notify_all();
}

void Executor::join() {
  for (auto& t : workers_) {
    if (t.joinable() && t.get_id() != std::this_thread::get_id()) t.join();
  }
  workers_.clear();
}

bool Executor::stopping() const {
  std::lock_guard lock(mutex_);
  return stop_;
}

void Executor::work() {
  tl_worker_of = this;
  std::unique_lock lock(mutex_);
  while (!stop_) {
    // 1. Due timers become tasks of their group.
    const auto now = std::chrono::steady_clock::now();
    while (!timers_.empty() && timers_.front().due <= now) {
      std::pop_heap(timers_.begin(), timers_.end(), later<Timer, Timer>);
      Timer& t = timers_.back();
      Group* g = t.group;
      g->tasks.push_back([cb = t.callback] { (*cb)(); });
      if (!g->queued && !g->active) {
        g->queued = true;
        ready_.push_back(g);
      }
      // Skip periods missed while busy rather than firing a burst.
      do {
        t.due += t.period;
      } while (t.due <= now);
      std::push_heap(timers_.begin(), timers_.end(), later<Timer, Timer>);
    }
    // 2. Run one task of the first ready group, outside the lock.
    if (!ready_.empty()) {
      Group* g = ready_.front();
      ready_.pop_front();
      g->queued = false;
      if (g->tasks.empty()) continue;
      g->active = true;
      std::function<void()> task = std::move(g->tasks.front());
      g->tasks.pop_front();
      lock.unlock();
      if (wake_ == Wake::kLazy)
        tl_task_began = std::chrono::steady_clock::now();  // post() reads it
      task();
      lock.lock();
      g->active = false;
      if (!g->tasks.empty() && !g->queued && !stop_) {
        g->queued = true;
        ready_.push_back(g);
        if (wake_ == Wake::kEager) cv_.notify_one();  // lazy: this thread goes on with it
      }
      continue;
    }
    // 3. Sleep until a task arrives or the next timer is due; lazily woken threads also look
    // again every lazy_after, so work a busy thread deferred waits no longer than that (a
    // callback that blocks after publishing cannot starve what it queued).
    auto until = std::chrono::steady_clock::time_point::max();
    if (!timers_.empty()) until = timers_.front().due;
    if (wake_ == Wake::kLazy && threads_ > 1)
      until = std::min(until, std::chrono::steady_clock::now() + lazy_after_);
    if (until == std::chrono::steady_clock::time_point::max()) {
      cv_.wait(lock);
    } else {
      cv_.wait_until(lock, until);
    }
  }
}

}  // namespace iahrl::graph
