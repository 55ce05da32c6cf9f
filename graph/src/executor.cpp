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

Executor::Executor(int threads) : threads_(std::max(1, threads)) {}

Executor::~Executor() {
  stop();
  join();
}

Executor::Group* Executor::create_group() {
  std::lock_guard lock(mutex_);
  groups_.push_back(std::make_unique<Group>());
  return groups_.back().get();
}

void Executor::post(Group* group, std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    if (stop_) return;
    group->tasks.push_back(std::move(task));
    if (group->queued || group->active) return;
    group->queued = true;
    ready_.push_back(group);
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
      task();
      lock.lock();
      g->active = false;
      if (!g->tasks.empty() && !g->queued && !stop_) {
        g->queued = true;
        ready_.push_back(g);
        cv_.notify_one();
      }
      continue;
    }
    // 3. Sleep until a task arrives or the next timer is due.
    if (timers_.empty()) {
      cv_.wait(lock);
    } else {
      cv_.wait_until(lock, timers_.front().due);
    }
  }
}

}  // namespace iahrl::graph
