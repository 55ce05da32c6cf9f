// imagination::FrenetImagination: for every step, one Werling Frenet-optimal behaviour per
// high-level action of the task (go/yield, or change lane/keep fast/keep slow), planned on the
// route's reference against the predicted vehicles, published as iahrl_msgs/Behaviors through a
// loan: the imagined trajectory zeta (K+1 points) for the decision, the full-rate trajectory for
// the controller, its cost and validity.

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "iahrl/driving/lane_map.hpp"
#include "iahrl/driving/checked.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/step_sync.hpp"
#include "iahrl_msgs/msg/behaviors.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/lane_map.hpp"
#include "iahrl_msgs/msg/predicted_objects.hpp"
#include "iahrl_msgs/msg/reference_path.hpp"
#include "iahrl_msgs/msg/task_info.hpp"
#include "planner.hpp"

namespace imagination {

using iahrl::graph::Context;
using iahrl::graph::GraphError;
using iahrl::graph::Qos;
namespace msg = iahrl_msgs::msg;
namespace core = iahrl::imagination;

namespace {

core::PlannerConfig read(Context& ctx) {
  core::PlannerConfig c;
  c.k_j = ctx.param<double>("cost.k_j", c.k_j);
  c.k_t = ctx.param<double>("cost.k_t", c.k_t);
  c.k_p = ctx.param<double>("cost.k_p", c.k_p);
  c.k_lat = ctx.param<double>("cost.k_lat", c.k_lat);
  c.k_lon = ctx.param<double>("cost.k_lon", c.k_lon);
  c.t_min_s = ctx.param<double>("grid.t_min_s", c.t_min_s);
  c.t_max_s = ctx.param<double>("grid.t_max_s", c.t_max_s);
  c.t_step_s = ctx.param<double>("grid.t_step_s", c.t_step_s);
  c.d_samples = ctx.param<int64_t>("grid.d_samples", c.d_samples);
  c.d_step_m = ctx.param<double>("grid.d_step_m", c.d_step_m);
  c.v_step_mps = ctx.param<double>("grid.v_step_mps", c.v_step_mps);
  c.s_samples = ctx.param<int64_t>("grid.s_samples", c.s_samples);
  c.s_step_m = ctx.param<double>("grid.s_step_m", c.s_step_m);
  c.stop_samples = ctx.param<int64_t>("grid.stop_samples", c.stop_samples);
  c.stop_step_m = ctx.param<double>("grid.stop_step_m", c.stop_step_m);
  c.speed_split_mps = ctx.param<double>("speed_split_mps", c.speed_split_mps);
  c.d0_m = ctx.param<double>("d0_m", c.d0_m);
  c.tau_s = ctx.param<double>("tau_s", c.tau_s);
  c.stop_margin_m = ctx.param<double>("stop_margin_m", c.stop_margin_m);
  c.max_speed_mps = ctx.param<double>("limits.max_speed_mps", c.max_speed_mps);
  c.max_accel_mps2 = ctx.param<double>("limits.max_accel_mps2", c.max_accel_mps2);
  c.max_decel_mps2 = ctx.param<double>("limits.max_decel_mps2", c.max_decel_mps2);
  c.max_curvature_1pm = ctx.param<double>("limits.max_curvature_1pm", c.max_curvature_1pm);
  c.collision_margin_m = ctx.param<double>("collision_margin_m", c.collision_margin_m);
  c.collision_margin_growth_mps =
      ctx.param<double>("collision_margin_growth_mps", c.collision_margin_growth_mps);
  c.stitch_distance_m = ctx.param<double>("stitch_distance_m", c.stitch_distance_m);
  c.stitch_speed_mps = ctx.param<double>("stitch_speed_mps", c.stitch_speed_mps);
  c.horizon_s = ctx.param<double>("horizon_s", c.horizon_s);
  c.dt_s = ctx.param<double>("dt_s", c.dt_s);
  c.imagined_points = ctx.param<int64_t>("imagined_points", c.imagined_points);
  c.imagined_dt_s = ctx.param<double>("imagined_dt_s", c.imagined_dt_s);
  c.obstacle_points = ctx.param<int64_t>("obstacle_points", c.obstacle_points);
  c.fast_rejection = ctx.param<bool>("fast_rejection", c.fast_rejection);
  const std::string fallback = ctx.param<std::string>("fallback", to_string(c.fallback));
  if (!fallback_of(fallback, c.fallback))
    throw GraphError("fallback must be stop or longest_safe (got '" + fallback + "')");
  c.vehicle.length_m = ctx.param<double>("vehicle.length_m", c.vehicle.length_m);
  c.vehicle.width_m = ctx.param<double>("vehicle.width_m", c.vehicle.width_m);
  c.vehicle.rear_overhang_m =
      ctx.param<double>("vehicle.rear_overhang_m", c.vehicle.rear_overhang_m);
  c.vehicle.wheelbase_m = ctx.param<double>("vehicle.wheelbase_m", c.vehicle.wheelbase_m);
  if (const std::string p = c.validate(); !p.empty()) throw GraphError(p);
  return c;
}

core::Reference to_reference(const msg::ReferencePath& r) {
  core::Reference out;
  const auto n = static_cast<long>(
      std::min<uint64_t>(r.point_count(), msg::ReferencePath_Constants::CAPACITY));
  out.s.assign(r.s_m().begin(), r.s_m().begin() + n);
  out.x.assign(r.x_m().begin(), r.x_m().begin() + n);
  out.y.assign(r.y_m().begin(), r.y_m().begin() + n);
  out.yaw.assign(r.yaw_rad().begin(), r.yaw_rad().begin() + n);
  out.curvature.assign(r.curvature_1pm().begin(), r.curvature_1pm().begin() + n);
  return out;
}

}  // namespace

class FrenetImagination {
 public:
  explicit FrenetImagination(Context& ctx)
      : ctx_(ctx),
        planner_(read(ctx)),
        pub_(ctx.publisher<msg::Behaviors>("imagination/behaviors")) {
    iahrl::graph::SubscriptionOptions<msg::PredictedObjects> popts;
    popts = iahrl::driving::checked(popts);
    sync_.emplace(
        ctx, std::array<std::string, 2>{"sim/ego", "perception/predictions"},
        [this](const msg::EgoState& e, const msg::PredictedObjects& p) { return act(e, p); },
        std::tuple{iahrl::driving::checked<msg::EgoState>(), popts});
    ctx.subscribe<msg::ReferencePath>(
        "route/reference",
        [this](const msg::ReferencePath& r) {
          reference_episode_ = r.stamp().episode();
          frame_.reset();
          if (r.status() == msg::ReferencePath_Constants::STATUS_OK && r.point_count() >= 2) {
            frame_.emplace(to_reference(r));
          } else {
            ctx_.log().error("episode ", r.stamp().episode(), ": no usable reference (status ",
                             r.status(), "): every behaviour is an emergency stop");
          }
          update_stop_line();
          sync_->retry();
        },
        iahrl::driving::latched_checked<msg::ReferencePath>());
    ctx.subscribe<msg::ReferencePath>(
        "route/target_lane",
        [this](const msg::ReferencePath& r) {
          target_episode_ = r.stamp().episode();
          target_ = to_reference(r);
          sync_->retry();
        },
        iahrl::driving::latched_checked<msg::ReferencePath>());
    ctx.subscribe<msg::TaskInfo>(
        "sim/task",
        [this](const msg::TaskInfo& t) {
          task_ = t;
          previous_.fill(std::nullopt);
          update_stop_line();
          sync_->retry();
        },
        iahrl::driving::latched_checked<msg::TaskInfo>());
    ctx.subscribe<msg::LaneMap>(
        "sim/map",
        [this](const msg::LaneMap& m) {
          lanes_ = iahrl::driving::lanes_from_msg(m);
          update_stop_line();
        },
        iahrl::driving::latched_checked<msg::LaneMap>());
  }

 private:
  // The stop line: where the route enters its first junction.
  void update_stop_line() {
    s_stop_ = -1;
    if (!task_ || lanes_.empty() || !frame_) return;
    s_stop_ = core::stop_station(*frame_, lanes_, task_->route_lanes());
  }

  // One step (ego and predictions of the same step, joined by StepSync); false (the step kept
  // for retry) until this episode's task, reference and, on the lane change, target lane are in.
  bool act(const msg::EgoState& ego, const msg::PredictedObjects& preds) {
    if (!task_) return false;
    const uint64_t episode = ego.stamp().episode();
    if (task_->stamp().episode() != episode) return false;
    if (!reference_episode_ || *reference_episode_ != episode) return false;
    const uint32_t n =
        std::clamp<uint32_t>(task_->action_count(), 1, msg::Behaviors_Constants::CAPACITY);
    const bool lane_change = task_->target_lane() >= 0;
    if (lane_change && (!target_episode_ || *target_episode_ != episode)) return false;
    // An episode's start (the task's step; also a start offered again, driving::EpisodeStarts)
    // plans from the ego's state, not from the cycle before it.
    if (ego.stamp().step() == task_->stamp().step()) previous_.fill(std::nullopt);

    const double kappa = std::tan(ego.steer_rad()) / std::max(0.1, ego.wheelbase_m());
    core::PlanInput in;
    in.ego = {ego.x_m(), ego.y_m(), ego.yaw_rad(), ego.speed_mps(), ego.accel_mps2(), kappa};
    in.target_speed_mps = task_->target_speed_mps();
    in.s_stop = s_stop_;
    for (uint64_t i = 0; i < preds.count(); ++i) {
      const auto& p = preds.objects()[i];
      if (!p.valid()) continue;
      core::Obstacle o;
      const auto k = static_cast<long>(p.point_count());
      o.x.assign(p.x_m().begin(), p.x_m().begin() + k);
      o.y.assign(p.y_m().begin(), p.y_m().begin() + k);
      o.yaw.assign(p.yaw_rad().begin(), p.yaw_rad().begin() + k);
      o.dt_s = p.dt_s();
      o.length = p.length_m();
      o.width = p.width_m();
      in.obstacles.push_back(std::move(o));
    }
    auto timer = plan_stage_.time();  // the planning, the loan and the publish
    auto out = pub_.loan();
    out->stamp(ego.stamp());
    out->count(n);
    // Keep fast before the lane change (index 1 before 0): a blocked change reuses its plan as
    // the hold when both start from the same state.
    const std::array<uint32_t, 3> order =
        n == 3 ? std::array<uint32_t, 3>{1, 0, 2} : std::array<uint32_t, 3>{0, 1, 2};
    const core::Behaviour* keep_fast = nullptr;  // this cycle's, once planned
    for (uint32_t o = 0; o < n; ++o) {
      const uint32_t i = order[o];
      const core::Action action = core::action_of(i, n);
      core::Behaviour b;
      if (frame_) {
        in.frame = &*frame_;
        in.target_d_m = lane_change ? core::target_offset(*frame_, target_, in.ego) : 0.0;
        in.previous = previous_[i] ? &*previous_[i] : nullptr;
        in.keep_fast = keep_fast;
        b = planner_.plan(action, in);
      } else {
        b = core::standstill(planner_.config(), action, in.ego);
      }
      write(out->items()[i], i, b);
      previous_[i] = std::move(b);
      if (frame_ && action == core::Action::kKeepFast) keep_fast = &*previous_[i];
    }
    for (uint32_t i = n; i < msg::Behaviors_Constants::CAPACITY; ++i) {
      out->items()[i].point_count(0);
      out->items()[i].imagined_count(0);
      out->items()[i].feasible(0);
    }
    pub_.publish(std::move(out));
    return true;
  }

  static void write(msg::Behavior& m, uint32_t index, const core::Behaviour& b) {
    m.action(index);
    m.feasible(b.feasible ? 1 : 0);
    m.candidates_checked(b.candidates_checked);
    m.cost(std::isfinite(b.cost) ? b.cost : 1e9);  // infeasible: a large finite cost
    const std::size_t k =
        std::min<std::size_t>(b.zeta_x.size(), msg::Behavior_Constants::MAX_IMAGINED_POINTS);
    m.imagined_count(k);
    m.imagined_dt_s(b.imagined_dt_s);
    for (std::size_t i = 0; i < k; ++i) {
      m.imagined_x_m()[i] = b.zeta_x[i];
      m.imagined_y_m()[i] = b.zeta_y[i];
      m.imagined_yaw_rad()[i] = b.zeta_yaw[i];
      m.imagined_speed_mps()[i] = b.zeta_speed[i];
    }
    const std::size_t n =
        std::min<std::size_t>(b.x.size(), msg::Behavior_Constants::MAX_TRAJECTORY_POINTS);
    m.point_count(n);
    m.dt_s(b.dt_s);
    for (std::size_t i = 0; i < n; ++i) {
      m.x_m()[i] = b.x[i];
      m.y_m()[i] = b.y[i];
      m.yaw_rad()[i] = b.yaw[i];
      m.speed_mps()[i] = b.speed[i];
      m.accel_mps2()[i] = b.accel[i];
      m.curvature_1pm()[i] = b.curvature[i];
    }
  }

  Context& ctx_;
  core::BehaviourPlanner planner_;
  iahrl::graph::Publisher<msg::Behaviors> pub_;
  std::optional<core::FrenetFrame> frame_;
  core::Reference target_;
  std::optional<uint64_t> reference_episode_, target_episode_;
  std::optional<msg::TaskInfo> task_;
  std::vector<iahrl::driving::LaneInfo> lanes_;  // the road map, empty until it arrives
  std::optional<iahrl::graph::StepSync<msg::EgoState, msg::PredictedObjects>> sync_;
  iahrl::graph::ProfileStage plan_stage_ = ctx_.profile_stage("frenet.plan");
  std::array<std::optional<core::Behaviour>, 4> previous_;
  double s_stop_ = -1;
};

}  // namespace imagination

IAHRL_REGISTER_COMPONENT(imagination::FrenetImagination)
