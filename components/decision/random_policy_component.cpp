// decision::RandomPolicy: the paper's RANDOM (a uniformly random behaviour every step) and
// H-RANDOM (a uniformly random behaviour every H steps) baselines, and `fixed` (always the
// behaviour `action`: what one low-level behaviour does on its own). For every step's
// /imagination/behaviors it publishes /decision/behavior with the chosen behaviour, uniform
// probabilities and no attention. Seeded: the draws of episode e come from (seed, e), counted
// from the episode's start (driving::EpisodeStarts: a start offered again starts them again).

#include <optional>
#include <random>
#include <string>

#include "iahrl/driving/checked.hpp"
#include "iahrl/driving/episode_start.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl_msgs/msg/behaviors.hpp"
#include "iahrl_msgs/msg/decision.hpp"

namespace decision {

using iahrl::graph::Context;
using iahrl::graph::GraphError;
namespace msg = iahrl_msgs::msg;

class RandomPolicy {
  enum class Mode { kRandom, kHRandom, kFixed };

  static Mode parse_mode(const std::string& mode) {
    if (mode == "random") return Mode::kRandom;
    if (mode == "h_random") return Mode::kHRandom;
    if (mode == "fixed") return Mode::kFixed;
    throw GraphError(
        "mode must be random (every step), h_random (every horizon_steps) or fixed (always "
        "`action`) (got '" +
        mode + "')");
  }

 public:
  explicit RandomPolicy(Context& ctx)
      : mode_(parse_mode(ctx.param<std::string>("mode"))),
        horizon_(ctx.param<int64_t>("horizon_steps", 30)),
        seed_(static_cast<uint64_t>(ctx.param<int64_t>("seed", 0))),
        action_(ctx.param<int64_t>("action", 0)),
        pub_(ctx.publisher<msg::Decision>("decision/behavior")),
        starts_(ctx) {
    if (action_ < 0) throw GraphError("action must be >= 0");
    if (horizon_ < 1) throw GraphError("horizon_steps must be >= 1");
    iahrl::graph::SubscriptionOptions<msg::Behaviors> opts;
    opts.validate = [](const msg::Behaviors& b) -> std::optional<std::string> {
      if (b.count() == 0) return "no behaviours";
      return iahrl::driving::check(b);
    };
    ctx.subscribe<msg::Behaviors>(
        "imagination/behaviors", [this](const msg::Behaviors& b) { on_behaviors(b); }, opts);
  }

 private:
  void on_behaviors(const msg::Behaviors& b) {
    const uint64_t step = b.stamp().step(), episode = b.stamp().episode();
    if (last_step_ && *last_step_ == step) return;
    last_step_ = step;
    const bool again = episode_ && *episode_ == episode && step != episode_start_ &&
                       starts_.is_start(b.stamp());  // the start offered once more
    if (!episode_ || *episode_ != episode || again) {
      if (again) high_level_step_ = high_level_at_start_;  // the first offer's draw is undone
      episode_ = episode;
      episode_start_ = step;
      high_level_at_start_ = high_level_step_;
      rng_.seed(seed_ * 0x9E3779B97F4A7C15ULL + episode);
    }
    const uint64_t in_episode = step - episode_start_;
    if (mode_ == Mode::kFixed) {
      if (static_cast<uint64_t>(action_) >= b.count())
        throw GraphError("action " + std::to_string(action_) +
                         " out of range: the planner offers " + std::to_string(b.count()) +
                         " behaviours");
      if (in_episode % static_cast<uint64_t>(horizon_) == 0) ++high_level_step_;
      chosen_ = static_cast<uint64_t>(action_);
    } else if (in_episode % (mode_ == Mode::kRandom ? 1 : static_cast<uint64_t>(horizon_)) == 0 ||
               chosen_ >= b.count()) {
      chosen_ = rng_() % b.count();
      ++high_level_step_;
    }
    auto d = pub_.loan_zeroed();
    d->stamp(b.stamp());
    d->high_level_step(high_level_step_ - 1);
    d->action_count(b.count());
    d->chosen(chosen_);
    for (uint64_t i = 0; i < b.count(); ++i)
      d->probabilities()[i] = 1.0 / static_cast<double>(b.count());
    d->vehicle_count(0);
    d->behavior(b.items()[chosen_]);
    pub_.publish(std::move(d));
  }

  Mode mode_;
  int64_t horizon_;
  uint64_t seed_;
  int64_t action_;
  iahrl::graph::Publisher<msg::Decision> pub_;
  iahrl::driving::EpisodeStarts starts_;
  std::mt19937_64 rng_;
  std::optional<uint64_t> last_step_, episode_;
  uint64_t episode_start_ = 0, chosen_ = 0, high_level_step_ = 0, high_level_at_start_ = 0;
};

}  // namespace decision

IAHRL_REGISTER_COMPONENT(decision::RandomPolicy)
