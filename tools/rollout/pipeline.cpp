#include "pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "iahrl/driving/lane_map.hpp"
#include "iahrl_msgs/msg/Behavior.h"
#include "iahrl_msgs/msg/ObjectArray.h"
#include "iahrl_msgs/msg/ReferencePath.h"

namespace iahrl::rollout {

namespace {

// A yaw through the geometry_msgs quaternion TaskInfo carries, as the route planner reads it.
double through_quaternion(double yaw) {
  const double z = std::sin(yaw / 2), w = std::cos(yaw / 2);
  return std::atan2(2 * (w * z), 1 - 2 * (z * z));
}

imagination::Reference to_reference(const route::ReferenceLine& l) {
  return {l.s, l.x, l.y, l.yaw, l.curvature};
}

}  // namespace

PipelineConfig reference_config(const std::string& task) {
  PipelineConfig c;
  const auto spec = sim::find_task(task);
  if (!spec) throw sim::ConfigError("unknown task '" + task + "'");
  c.env.task = *spec;
  c.env.reward = sim::reward_for(c.env.task);
  // The junction tasks' low level, as bringup/params/junctions.yaml gives it to their bringups
  // (tests/rollout compares this in-process stack with those graphs).
  if (task == "three_way" || task == "four_way" || task == "five_way" || task == "roundabout") {
    c.predictor.paths = perception::PredictorConfig::Paths::kSignals;
    c.predictor.model = perception::PredictorConfig::Model::kCarFollowing;
    c.planner.collision_margin_growth_mps = 0.2;
    c.planner.fallback = imagination::PlannerConfig::Fallback::kLongestSafe;
  }
  return c;
}

Pipeline::Pipeline(const PipelineConfig& config)
    : cfg_(config),
      env_(cfg_.env),
      planner_(cfg_.planner),
      predictor_(cfg_.predictor),
      controller_(cfg_.controller) {
  for (const std::string& p : {cfg_.route.validate(), cfg_.predictor.validate(),
                               cfg_.planner.validate(), cfg_.controller.validate()})
    if (!p.empty()) throw sim::ConfigError(p);
  if (cfg_.observe_points > 0) {
    perception::PredictorConfig o = cfg_.predictor;
    o.points = cfg_.observe_points;
    if (const std::string p = o.validate(); !p.empty()) throw sim::ConfigError(p);
    observer_.emplace(o);
  }
}

uint32_t Pipeline::action_count() const noexcept {
  return static_cast<uint32_t>(std::clamp(cfg_.env.task.action_count, 1, 4));
}

bool Pipeline::reset(uint64_t seed, std::optional<uint64_t> first_step) {
  if (!first_episode_) ++step_;  // the bridge's step counter skips one between episodes
  first_episode_ = false;
  if (first_step) step_ = *first_step;
  first_step_ = step_;
  env_.reset(seed);
  // The map as every component reads it: through iahrl_msgs/LaneMap.
  lanes_ = driving::lanes_from_msg(driving::lanes_to_msg(env_.lanes()));
  if (!map_set_) {
    predictor_.set_map(lanes_);
    if (observer_) observer_->set_map(lanes_);
    map_set_ = true;
  }
  const sim::TaskDescription& t = env_.task();
  predictor_.set_route(t.route_lanes, t.target_lane);
  if (observer_) observer_->set_route(t.route_lanes, t.target_lane);
  const driving::Pose2 start{t.start.x, t.start.y, through_quaternion(t.start.yaw)};
  const driving::Pose2 goal{t.goal.x, t.goal.y, through_quaternion(t.goal.yaw)};
  const route::RouteRequest req =
      route::task_request(lanes_, t.route_lanes, t.target_lane, start, goal, t.seed);
  // One search per seed: a re-simulation of the episode (the oracle's branches) reuses it, so a
  // search that the wall-time guard cut short on a loaded machine cannot change the replay.
  if (route_seed_ != seed) {
    route_ = route::plan_route(req, cfg_.route);
    route_seed_ = seed;
  }
  route::RouteResult r = route_;
  route_message_ = r.message;
  constexpr std::size_t cap = iahrl_msgs::msg::ReferencePath_Constants::CAPACITY;
  double spacing = cfg_.route.spacing_m;
  route::fit_capacity(r.line, cap, spacing);
  frame_.reset();
  if (r.status == route::RouteStatus::kOk && r.line.s.size() >= 2)
    frame_.emplace(to_reference(r.line));
  if (t.target_lane >= 0) {
    route::ReferenceLine target = route::target_lane_line(
        lanes_, t.target_lane, req.start, {goal.x, goal.y, 0.0}, cfg_.route.spacing_m);
    double target_spacing = cfg_.route.spacing_m;
    route::fit_capacity(target, cap, target_spacing);
    target_ = to_reference(target);
  } else {
    target_ = {};
  }
  s_stop_ = frame_ ? imagination::stop_station(*frame_, lanes_, t.route_lanes) : -1;
  previous_.fill(std::nullopt);
  controller_.reset();
  planned_ = false;
  return frame_.has_value();
}

const std::vector<imagination::Behaviour>& Pipeline::behaviours() {
  if (planned_) return behaviours_;
  const sim::EgoObservation& ego = env_.ego();
  const driving::VehicleLimits& v = cfg_.env.vehicle;
  // perception: the ego's footprint centre as the predictor computes it from EgoState
  const double off = v.length_m / 2 - (v.length_m - v.wheelbase_m) / 2;
  std::vector<perception::Vehicle>& vehicles = vehicles_;  // reused every step
  vehicles.clear();
  // as many as iahrl_msgs/ObjectArray carries (the bridge drops the rest, the newest last)
  const std::size_t count = std::min<std::size_t>(env_.objects().size(),
                                                  iahrl_msgs::msg::ObjectArray_Constants::CAPACITY);
  for (std::size_t i = 0; i < count; ++i) {
    const sim::ObjectObservation& o = env_.objects()[i];
    vehicles.push_back({o.id, o.lane_index, o.box.cx, o.box.cy, o.box.yaw, o.speed, o.accel,
                        o.box.length, o.box.width});
    vehicles.back().next_lanes = o.next_lanes;
    vehicles.back().turn_signal = o.turn_signal;
  }
  predictions_ = predictor_.predict(ego.kin.x + off * std::cos(ego.kin.yaw),
                                    ego.kin.y + off * std::sin(ego.kin.yaw), vehicles, step_);
  if (observer_)
    observed_ = observer_->predict(ego.kin.x + off * std::cos(ego.kin.yaw),
                                   ego.kin.y + off * std::sin(ego.kin.yaw), vehicles, step_);
  // imagination
  imagination::PlanInput in;
  in.ego = {ego.kin.x,     ego.kin.y,     ego.kin.yaw,
            ego.kin.speed, ego.kin.accel, std::tan(ego.kin.steer) / std::max(0.1, v.wheelbase_m)};
  in.target_speed_mps = cfg_.env.task.target_speed_mps;
  in.s_stop = s_stop_;
  for (const perception::Prediction& p : predictions_) {
    if (!p.valid) continue;
    imagination::Obstacle o;
    o.x = p.x;
    o.y = p.y;
    o.yaw = p.yaw;
    o.dt_s = cfg_.predictor.dt_s;
    o.length = p.length;
    o.width = p.width;
    in.obstacles.push_back(std::move(o));
  }
  const uint32_t n = action_count();
  const bool lane_change = env_.task().target_lane >= 0;
  behaviours_.assign(n, {});
  for (uint32_t i = 0; i < n; ++i) {
    const imagination::Action action = imagination::action_of(i, n);
    if (frame_) {
      in.frame = &*frame_;
      in.target_d_m = lane_change ? imagination::target_offset(*frame_, target_, in.ego) : 0.0;
      in.previous = previous_[i] ? &*previous_[i] : nullptr;
      behaviours_[i] = planner_.plan(action, in);
    } else {
      behaviours_[i] = imagination::standstill(cfg_.planner, action, in.ego);
    }
    previous_[i] = behaviours_[i];
  }
  planned_ = true;
  return behaviours_;
}

sim::StepOutcome Pipeline::step(uint32_t action) {
  if (!planned_) behaviours();
  if (action >= behaviours_.size()) throw std::out_of_range("action out of range");
  const imagination::Behaviour& b = behaviours_[action];
  // control: the trajectory as iahrl_msgs/Behavior carries it
  const std::size_t n =
      std::min<std::size_t>(b.x.size(), iahrl_msgs::msg::Behavior_Constants::MAX_TRAJECTORY_POINTS);
  control::Trajectory traj;
  traj.x.assign(b.x.begin(), b.x.begin() + static_cast<long>(n));
  traj.y.assign(b.y.begin(), b.y.begin() + static_cast<long>(n));
  traj.speed.assign(b.speed.begin(), b.speed.begin() + static_cast<long>(n));
  traj.accel.assign(b.accel.begin(), b.accel.begin() + static_cast<long>(n));
  traj.dt = b.dt_s;
  const sim::EgoObservation& e = env_.ego();
  driving::EgoKinematics k;
  k.x = e.kin.x;
  k.y = e.kin.y;
  k.yaw = e.kin.yaw;
  k.speed = e.kin.speed;
  k.steer = e.kin.steer;
  const control::Tracking t = controller_.update(k, traj, cfg_.env.step_s);
  const sim::StepOutcome out = env_.step(t.command);
  ++step_;
  planned_ = false;
  return out;
}

}  // namespace iahrl::rollout
