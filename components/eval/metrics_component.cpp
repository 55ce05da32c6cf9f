// eval::Metrics: collects every episode's return, steps, success and collision from /sim/step
// and, after `episodes` episodes, writes AR/AS/SR/CR as JSON, CSV and a Markdown row under
// output_dir, prints them, and (by default) ends the launch.

#include <iterator>
#include <string>
#include <vector>

#include "iahrl/driving/checked.hpp"
#include "iahrl/driving/core.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/qos.hpp"
#include "iahrl_msgs/msg/step_result.hpp"
#include "metrics_core.hpp"

namespace eval {

using iahrl::graph::Context;
using iahrl::graph::GraphError;
namespace msg = iahrl_msgs::msg;

class Metrics {
 public:
  explicit Metrics(Context& ctx)
      : ctx_(ctx),
        episodes_(ctx.param<int64_t>("episodes")),
        task_(ctx.param<std::string>("task", "")),
        method_(ctx.param<std::string>("method", "")),
        output_dir_(ctx.param<std::string>("output_dir", "results")),
        stem_(ctx.param<std::string>("file_stem", "")),
        end_launch_(ctx.param<bool>("end_launch", true)) {
    if (episodes_ <= 0) throw GraphError("episodes must be > 0");
    if (stem_.empty())
      stem_ = (task_.empty() ? "run" : task_) + (method_.empty() ? "" : "_" + method_);
    ctx.subscribe<msg::StepResult>(
        "sim/step", [this](const msg::StepResult& r) { on_step(r); },
        iahrl::driving::checked<msg::StepResult>(
            {iahrl::graph::Qos::ros_default().keep_last(1000), {}, false}));
  }

 private:
  void on_step(const msg::StepResult& r) {
    if (done_) return;
    if (have_last_ && r.stamp().step() != last_step_ + 1)
      ctx_.log().warn("/sim/step: step ", last_step_ + 1, " to ", r.stamp().step() - 1, " missed");
    if (have_last_ && r.stamp().episode() > current_ && !last_done_)
      throw GraphError("/sim/step: the end of episode " + std::to_string(current_) + " was missed");
    have_last_ = true;
    last_step_ = r.stamp().step();
    current_ = r.stamp().episode();
    last_done_ = r.done();
    if (!r.done()) return;
    iahrl::eval::EpisodeRecord e;
    e.episode = r.stamp().episode();
    e.episode_return = r.episode_return();
    e.steps = r.episode_steps();
    e.reason = iahrl::driving::end_reason_of(r.reason());
    records_.push_back(e);
    if (static_cast<int64_t>(records_.size()) < episodes_) return;
    done_ = true;
    const iahrl::eval::Summary s = iahrl::eval::summarize(task_, method_, records_);
    iahrl::eval::write_results(output_dir_, stem_, s, records_);
    ctx_.log().info(task_, " ", method_, " over ", s.episodes, " episodes: AR ", s.ar, " AS ", s.as,
                    " SR ", s.sr, " CR ", s.cr,
                    s.aborted ? " (" + std::to_string(s.aborted) + " aborted)" : "", " (",
                    output_dir_, "/", stem_, ".{json,csv,md})");
    std::printf("%s%s", iahrl::eval::markdown_header().c_str(),
                iahrl::eval::to_markdown_row(s).c_str());
    std::fflush(stdout);
    if (end_launch_) ctx_.request_shutdown(0);
  }

  Context& ctx_;
  int64_t episodes_;
  std::string task_, method_, output_dir_, stem_;
  bool end_launch_;
  std::vector<iahrl::eval::EpisodeRecord> records_;
  bool done_ = false, have_last_ = false, last_done_ = false;
  uint64_t last_step_ = 0, current_ = 0;
};

}  // namespace eval

IAHRL_REGISTER_COMPONENT(eval::Metrics)
