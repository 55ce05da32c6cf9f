// perception::Predictor: for every step, the m nearest relevant vehicles' predicted
// trajectories (/perception/predictions, a loaned plain sample), from /sim/objects and /sim/ego
// of the same step (joined by the framework's StepSync), the road map (/sim/map) and the ego's
// route (/sim/task); a step that comes before the map or the route is kept and offered again
// when they arrive.

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "iahrl/driving/lane_map.hpp"
#include "iahrl/driving/checked.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/step_sync.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/lane_map.hpp"
#include "iahrl_msgs/msg/object_array.hpp"
#include "iahrl_msgs/msg/predicted_objects.hpp"
#include "iahrl_msgs/msg/task_info.hpp"
#include "predictor.hpp"

namespace perception {

using iahrl::graph::Context;
using iahrl::graph::GraphError;
using iahrl::graph::Qos;
namespace msg = iahrl_msgs::msg;
namespace core = iahrl::perception;

namespace {

core::PredictorConfig read(Context& ctx) {
  core::PredictorConfig c;
  c.max_vehicles = ctx.param<int64_t>("max_vehicles", c.max_vehicles);
  c.points = ctx.param<int64_t>("points", c.points);
  c.dt_s = ctx.param<double>("dt_s", c.dt_s);
  const std::string model = ctx.param<std::string>("model", core::to_string(c.model));
  if (!core::model_of(model, c.model))
    throw GraphError("model must be constant_speed, constant_accel or car_following (got '" +
                     model + "')");
  c.accel_mps2 = ctx.param<double>("accel_mps2", c.accel_mps2);
  c.decel_mps2 = ctx.param<double>("decel_mps2", c.decel_mps2);
  c.headway_s = ctx.param<double>("headway_s", c.headway_s);
  c.min_gap_m = ctx.param<double>("min_gap_m", c.min_gap_m);
  c.noise_sigma_m = ctx.param<double>("noise_sigma_m", c.noise_sigma_m);  // live: see below
  c.noise_seed = static_cast<uint64_t>(ctx.param<int64_t>("noise_seed", 0));
  c.range_m = ctx.param<double>("range_m", c.range_m);
  const std::string paths = ctx.param<std::string>("paths", core::to_string(c.paths));
  if (!core::paths_of(paths, c.paths))
    throw GraphError("paths must be lanes, routes or signals (got '" + paths + "')");
  if (const std::string p = c.validate(); !p.empty()) throw GraphError(p);
  return c;
}

}  // namespace

class Predictor {
 public:
  explicit Predictor(Context& ctx)
      : predictor_(read(ctx)),
        pub_(ctx.publisher<msg::PredictedObjects>("perception/predictions")),
        predict_stage_(ctx.profile_stage("predict")) {
    // σ_xy may change while running (`ros2 param set /predictor noise_sigma_m 0.3`).
    ctx.live<double>("noise_sigma_m", [this](double s) -> std::optional<std::string> {
      std::string problem = predictor_.set_noise_sigma(s);
      if (problem.empty()) return std::nullopt;
      return problem;
    });
    iahrl::graph::SubscriptionOptions<msg::ObjectArray> oopts;
    oopts = iahrl::driving::checked(oopts);
    sync_.emplace(
        ctx, std::array<std::string, 2>{"sim/objects", "sim/ego"},
        [this](const msg::ObjectArray& a, const msg::EgoState& e) { return act(a, e); },
        std::tuple{oopts, iahrl::driving::checked<msg::EgoState>()});
    ctx.subscribe<msg::LaneMap>(
        "sim/map",
        [this](const msg::LaneMap& m) {
          std::vector<iahrl::driving::LaneInfo> lanes = iahrl::driving::lanes_from_msg(m);
          if (lanes.size() !=
              lane_count_) {  // the network changed (the same one is re-sent each episode)
            lane_count_ = lanes.size();
            predictor_.set_map(std::move(lanes));
          }
          sync_->retry();
        },
        iahrl::driving::latched_checked<msg::LaneMap>());
    ctx.subscribe<msg::TaskInfo>(
        "sim/task",
        [this](const msg::TaskInfo& t) {
          route_ = t.route_lanes();
          target_ = t.target_lane();
          route_episode_ = t.stamp().episode();
          routed_ = false;
          sync_->retry();  // the step's ego and objects may be waiting
        },
        iahrl::driving::latched_checked<msg::TaskInfo>());
  }

 private:
  // false (the step kept for retry) until the map and this episode's route are there.
  bool act(const msg::ObjectArray& objects, const msg::EgoState& ego) {
    if (lane_count_ == 0 || !route_episode_ || *route_episode_ != ego.stamp().episode()) {
      return false;
    }
    if (!routed_) {
      predictor_.set_route(route_, target_);
      routed_ = true;
    }
    vehicles_.clear();
    for (uint64_t i = 0; i < objects.count(); ++i) {
      const auto& o = objects.objects()[i];
      vehicles_.push_back({o.id(), o.lane_index(), o.x_m(), o.y_m(), o.yaw_rad(), o.speed_mps(),
                           o.accel_mps2(), o.length_m(), o.width_m()});
      static_assert(iahrl::driving::kMaxNextLanes == msg::ObjectState_Constants::MAX_NEXT_LANES);
      const uint64_t known = std::min<uint64_t>(o.next_lane_count(), iahrl::driving::kMaxNextLanes);
      std::copy_n(o.next_lanes().begin(), known, vehicles_.back().next_lanes.begin());
      // checked on receipt: one of TURN_SIGNAL_*, the values of driving::TurnSignal
      vehicles_.back().turn_signal = static_cast<iahrl::driving::TurnSignal>(o.turn_signal());
    }
    // the ego's footprint centre, from the rear axle (overhangs taken equal: EgoState has no
    // overhang)
    const double off = ego.length_m() / 2 - (ego.length_m() - ego.wheelbase_m()) / 2;
    auto timer = predict_stage_.time();  // the prediction, the loan and the publish
    const auto preds = predictor_.predict(ego.x_m() + off * std::cos(ego.yaw_rad()),
                                          ego.y_m() + off * std::sin(ego.yaw_rad()), vehicles_,
                                          ego.stamp().step());
    auto s = pub_.loan_zeroed();
    s->stamp(ego.stamp());
    s->count(preds.size());
    for (std::size_t i = 0; i < preds.size(); ++i) {
      auto& t = s->objects()[i];
      const core::Prediction& p = preds[i];
      t.object_id(p.id);
      t.valid(p.valid ? 1 : 0);
      t.point_count(p.x.size());
      t.dt_s(predictor_.config().dt_s);
      t.length_m(p.length);
      t.width_m(p.width);
      for (std::size_t j = 0; j < p.x.size(); ++j) {
        t.x_m()[j] = p.x[j];
        t.y_m()[j] = p.y[j];
        t.yaw_rad()[j] = p.yaw[j];
        t.speed_mps()[j] = p.speed[j];
      }
    }
    pub_.publish(std::move(s));
    return true;
  }

  core::Predictor predictor_;
  iahrl::graph::Publisher<msg::PredictedObjects> pub_;
  std::size_t lane_count_ = 0;
  std::vector<int64_t> route_;
  int64_t target_ = -1;
  std::optional<uint64_t> route_episode_;
  bool routed_ = false;
  std::vector<core::Vehicle> vehicles_;  // reused every step
  std::optional<iahrl::graph::StepSync<msg::ObjectArray, msg::EgoState>> sync_;
  iahrl::graph::ProfileStage predict_stage_;
};

}  // namespace perception

IAHRL_REGISTER_COMPONENT(perception::Predictor)
