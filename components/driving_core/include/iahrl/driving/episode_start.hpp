#pragma once
// Where the episode in progress started, for a component that keeps state from step to step (a
// random policy's draws, a controller's integrator). sim::SumoBridge stamps each episode's
// /sim/task with the step of its start, and publishes it before that step's samples. A start
// that went unanswered is offered again (on_command_timeout: abort, after a restarted container)
// with the same episode and seed at a new step, its task published again first: a component that
// handled the first offer must treat the second as the episode's start, not as its next step,
// or the episode it drives differs from the one a fresh stack drives. Without a /sim/task
// publisher (a peer feeding the component directly) no step is a start, and the component keys
// on the episode number alone.

#include <cstdint>
#include <optional>

#include "iahrl/driving/checked.hpp"
#include "iahrl_msgs/msg/task_info.hpp"

namespace iahrl::driving {

class EpisodeStarts {
 public:
  explicit EpisodeStarts(graph::Context& ctx) {
    ctx.subscribe<iahrl_msgs::msg::TaskInfo>(
        "sim/task",
        [this](const iahrl_msgs::msg::TaskInfo& t) {
          start_ = Start{t.stamp().episode(), t.stamp().step()};
        },
        latched_checked<iahrl_msgs::msg::TaskInfo>());
  }

  // Whether `stamp` is the start of its episode (the newest offer of it).
  bool is_start(const iahrl_msgs::msg::StepStamp& stamp) const {
    return start_ && start_->episode == stamp.episode() && start_->step == stamp.step();
  }

 private:
  struct Start {
    uint64_t episode = 0, step = 0;
  };
  std::optional<Start> start_;
};

}  // namespace iahrl::driving
