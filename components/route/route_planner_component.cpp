// route::OmplRoutePlanner: on each episode's task (/sim/task) and road map (/sim/map), plans the
// ego's reference path with OMPL and publishes it on /route/reference (iahrl_msgs/ReferencePath,
// a loaned plain sample, transient local) and as nav_msgs/Path on /route/path for ROS tools; on
// the lane change also the target lane's centreline on /route/target_lane. A failure is an
// explicit status on the topic and a logged error, never a silent straight line. After each plan
// it plans the next seed's route on a thread of its own (prefetch_next_seed), so an episode reset
// waits only for what that thread has not finished.

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "iahrl/driving/lane_map.hpp"
#include "iahrl/driving/checked.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl_msgs/msg/lane_map.hpp"
#include "iahrl_msgs/msg/reference_path.hpp"
#include "iahrl_msgs/msg/task_info.hpp"
#include "nav_msgs/msg/path.hpp"
#include "route_planner.hpp"

namespace route {

using iahrl::graph::Context;
using iahrl::graph::GraphError;
using iahrl::graph::Qos;
namespace msg = iahrl_msgs::msg;
namespace core = iahrl::route;

namespace {

double yaw_of(const geometry_msgs::msg::Quaternion& q) {
  return std::atan2(2 * (q.w() * q.z() + q.x() * q.y()), 1 - 2 * (q.y() * q.y() + q.z() * q.z()));
}

}  // namespace

class OmplRoutePlanner {
 public:
  explicit OmplRoutePlanner(Context& ctx)
      : ctx_(ctx),
        reference_pub_(ctx.publisher<msg::ReferencePath>("route/reference", Qos::latched())),
        target_pub_(ctx.publisher<msg::ReferencePath>("route/target_lane", Qos::latched())),
        path_pub_(ctx.publisher<nav_msgs::msg::Path>("route/path", Qos::latched())) {
    auto& c = cfg_;
    c.planner = ctx.param<std::string>("planner", c.planner);
    c.turning_radius_m = ctx.param<double>("turning_radius_m", c.turning_radius_m);
    c.range_m = ctx.param<double>("range_m", c.range_m);
    c.max_iterations = ctx.param<int64_t>("max_iterations", c.max_iterations);
    c.time_limit_s = ctx.param<double>("time_limit_s", c.time_limit_s);
    c.attempts = ctx.param<int64_t>("attempts", c.attempts);
    c.heading_sigma_rad = ctx.param<double>("heading_sigma_rad", c.heading_sigma_rad);
    c.lane_margin_m = ctx.param<double>("lane_margin_m", c.lane_margin_m);
    c.spacing_m = ctx.param<double>("spacing_m", c.spacing_m);
    c.smoothing_iterations = ctx.param<int64_t>("smoothing_iterations", c.smoothing_iterations);
    c.smoothing_weight = ctx.param<double>("smoothing_weight", c.smoothing_weight);
    c.centering_weight = ctx.param<double>("centering_weight", c.centering_weight);
    c.max_curvature_1pm = ctx.param<double>("max_curvature_1pm", c.max_curvature_1pm);
    c.vehicle.length_m = ctx.param<double>("vehicle.length_m", c.vehicle.length_m);
    c.vehicle.width_m = ctx.param<double>("vehicle.width_m", c.vehicle.width_m);
    c.vehicle.rear_overhang_m =
        ctx.param<double>("vehicle.rear_overhang_m", c.vehicle.rear_overhang_m);
    c.vehicle.wheelbase_m = ctx.param<double>("vehicle.wheelbase_m", c.vehicle.wheelbase_m);
    if (const std::string p = c.validate(); !p.empty() && !ctx.describing()) throw GraphError(p);
    prefetch_next_seed_ = ctx.param<bool>("prefetch_next_seed", true);
    planner_ = std::make_unique<core::RoutePlanner>(cfg_);
    ctx.subscribe<msg::TaskInfo>(
        "sim/task",
        [this](const msg::TaskInfo& t) {
          task_ = t;
          try_plan();
        },
        iahrl::driving::latched_checked<msg::TaskInfo>());
    ctx.subscribe<msg::LaneMap>(
        "sim/map",
        [this](const msg::LaneMap& m) {
          map_episode_ = m.stamp().episode();
          lanes_ = iahrl::driving::lanes_from_msg(m);
          try_plan();
        },
        iahrl::driving::latched_checked<msg::LaneMap>());
  }

 private:
  void try_plan() {
    if (!task_ || !map_episode_ || *map_episode_ != task_->stamp().episode()) return;
    if (planned_ && *planned_ == task_->stamp().episode()) return;
    planned_ = task_->stamp().episode();
    const msg::TaskInfo& t = *task_;
    const bool lane_change = t.target_lane() >= 0;
    const core::RouteRequest req = core::task_request(
        lanes_, t.route_lanes(), t.target_lane(),
        {t.start().position().x(), t.start().position().y(), yaw_of(t.start().orientation())},
        {t.goal().position().x(), t.goal().position().y(), yaw_of(t.goal().orientation())},
        t.seed());
    const core::RouteResult r = planner_->plan(req);
    if (r.status == core::RouteStatus::kOk) {
      const std::string ahead =
          r.planned_ahead ? ", planned ahead (waited " + std::to_string(r.waited_seconds) + " s)"
                          : "";
      ctx_.log().info("episode ", t.stamp().episode(), " (", t.task(), "): reference of ",
                      r.message, " in ", r.plan_seconds, " s", ahead);
    } else {
      ctx_.log().error("episode ", t.stamp().episode(), " (", t.task(),
                       "): no reference: ", core::to_string(r.status), ": ", r.message);
    }
    publish(reference_pub_, t.stamp(), r.status, r.line);
    publish_path(t.stamp(), r.line);
    if (lane_change) {
      const core::ReferenceLine target = core::target_lane_line(
          lanes_, t.target_lane(), req.start,
          {t.goal().position().x(), t.goal().position().y(), 0.0}, cfg_.spacing_m);
      publish(target_pub_, t.stamp(),
              target.s.empty() ? core::RouteStatus::kEmptyMap : core::RouteStatus::kOk, target);
    }
    // The next episode's route while this one runs: sim::SumoBridge resets with the next seed
    // on the same map and poses, so the request is this one with the seed one stride on (the
    // step between the last two seeds: 1 at first, N for an actor of N with seed_stride N).
    // Any other next request (another bridge, a changed map) is planned as before; the
    // prefetch is dropped.
    if (last_seed_ && req.seed > *last_seed_) seed_step_ = req.seed - *last_seed_;
    last_seed_ = req.seed;
    if (prefetch_next_seed_) {
      core::RouteRequest next = req;
      next.seed = req.seed + seed_step_;
      planner_->prefetch(next);
    }
  }

  void publish(iahrl::graph::Publisher<msg::ReferencePath>& pub, const msg::StepStamp& stamp,
               core::RouteStatus status, core::ReferenceLine line) {
    constexpr std::size_t cap = msg::ReferencePath_Constants::CAPACITY;
    double spacing = cfg_.spacing_m;
    const double length = line.s.empty() ? 0.0 : line.s.back();
    if (core::fit_capacity(line, cap, spacing))  // too long for the fixed capacity
      ctx_.log().warn("reference of ", length, " m resampled at ", spacing, " m to fit ", cap,
                      " points");
    auto s = pub.loan_zeroed();
    s->stamp(stamp);
    s->status(static_cast<uint64_t>(status));
    const std::size_t n = std::min(line.s.size(), cap);
    s->point_count(n);
    s->spacing_m(spacing);
    for (std::size_t i = 0; i < n; ++i) {
      s->s_m()[i] = line.s[i];
      s->x_m()[i] = line.x[i];
      s->y_m()[i] = line.y[i];
      s->yaw_rad()[i] = line.yaw[i];
      s->curvature_1pm()[i] = line.curvature[i];
    }
    pub.publish(std::move(s));
  }

  void publish_path(const msg::StepStamp& stamp, const core::ReferenceLine& line) {
    nav_msgs::msg::Path p;
    p.header().stamp(stamp.sim_time());
    p.header().frame_id("map");
    for (std::size_t i = 0; i < line.s.size(); ++i) {
      geometry_msgs::msg::PoseStamped ps;
      ps.header() = p.header();
      ps.pose().position().x(line.x[i]);
      ps.pose().position().y(line.y[i]);
      ps.pose().orientation().z(std::sin(line.yaw[i] / 2));
      ps.pose().orientation().w(std::cos(line.yaw[i] / 2));
      p.poses().push_back(ps);
    }
    path_pub_.publish(p);
  }

  Context& ctx_;
  core::RoutePlannerConfig cfg_;
  bool prefetch_next_seed_ = true;
  std::optional<uint64_t> last_seed_;            // of the last request planned
  uint64_t seed_step_ = 1;                       // between the last two seeds
  std::unique_ptr<core::RoutePlanner> planner_;  // a prefetch plans on copies of the lanes
  iahrl::graph::Publisher<msg::ReferencePath> reference_pub_, target_pub_;
  iahrl::graph::Publisher<nav_msgs::msg::Path> path_pub_;
  std::optional<msg::TaskInfo> task_;
  std::optional<uint64_t> map_episode_, planned_;
  std::vector<iahrl::driving::LaneInfo> lanes_;
};

}  // namespace route

IAHRL_REGISTER_COMPONENT(route::OmplRoutePlanner)
