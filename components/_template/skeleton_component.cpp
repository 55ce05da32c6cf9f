// skeleton::EgoSpeedLimit, the template component: for every /sim/ego it publishes the same
// EgoState on ~/output/ego with the speed clamped to `limit_mps` (a loaned plain sample), and
// warns (rate-limited by episode) when the input was above it. It shows every convention once:
// typed parameters read in the constructor, a validation hook, a loan, the core kept apart.
// Copy it with `tools/new_component.sh NAME Class` (components/README.md walks through it).

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "skeleton_core.hpp"

namespace skeleton {

using iahrl::graph::Context;
using iahrl::graph::GraphError;
using iahrl_msgs::msg::EgoState;
namespace core = iahrl::skeleton;

class EgoSpeedLimit {
 public:
  explicit EgoSpeedLimit(Context& ctx)
      : ctx_(ctx), params_(read(ctx)), pub_(ctx.publisher<EgoState>("~/output/ego")) {
    iahrl::graph::SubscriptionOptions<EgoState> options;
    options.validate = [](const EgoState& e) -> std::optional<std::string> {
      if (!std::isfinite(e.speed_mps())) return "speed_mps is not finite";
      return std::nullopt;
    };
    ctx.subscribe<EgoState>(
        "sim/ego", [this](const EgoState& e) { on_ego(e); }, options);
  }

 private:
  // Tunables have no silent default: a missing one fails at bringup with file and key.
  static core::Params read(Context& ctx) {
    core::Params p;
    p.limit_mps = ctx.param<double>("limit_mps");
    if (const std::string problem = p.validate(); !problem.empty() && !ctx.describing()) {
      throw GraphError(problem);
    }
    return p;
  }

  void on_ego(const EgoState& in) {
    const core::Limited out = core::limit_speed(params_, in.speed_mps());
    if (out.excess_mps > 0 && warned_episode_ != in.stamp().episode()) {
      warned_episode_ = in.stamp().episode();
      ctx_.log().warn("episode ", in.stamp().episode(), ": speed ", in.speed_mps(),
                      " m/s above the limit ", params_.limit_mps, " m/s");
    }
    auto s = pub_.loan();
    *s = in;  // plain type: a flat copy into the loaned sample
    s->speed_mps(out.speed_mps);
    pub_.publish(std::move(s));
  }

  Context& ctx_;
  core::Params params_;
  iahrl::graph::Publisher<EgoState> pub_;
  std::optional<uint64_t> warned_episode_;
};

}  // namespace skeleton

IAHRL_REGISTER_COMPONENT(skeleton::EgoSpeedLimit)
