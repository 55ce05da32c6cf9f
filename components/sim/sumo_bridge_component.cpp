// sim::SumoBridge: the SUMO environment as a component. It publishes the observation of each
// step (/sim/ego, /sim/objects, /sim/step, /clock), the task and road map at each episode start
// (/sim/task, /sim/map, transient local), and advances SUMO by one step when the
// /control/command for the current step has arrived (lockstep), or every step_s of wall time
// (real_time). With ego_driver: sumo no command is needed: SUMO drives the ego and the bridge
// steps as fast as its readers allow. Episodes reset automatically with the next seed; in
// lockstep the reset waits for the command of the episode's last step too (SUMO does not step
// on it), so every component has acted on that step before the next episode's task and first
// step go out, whatever its container's threads (a decision learns its last transition there).
//
// A lockstep step left unanswered for command_timeout_s is an error (on_command_timeout: fail,
// the default) or aborts the episode in progress (abort): a StepResult with done and
// REASON_ABORTED ends it (never a success), and the next episode starts once /sim/step has its
// readers again. An episode start left unanswered is offered again (same seed, a new step) every
// command_timeout_s, so a component that was restarted (`respawn:` in the bringup) picks the run
// up; recover_timeout_s of that without an answer is an error.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "iahrl/driving/lane_map.hpp"
#include "iahrl/driving/checked.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl_msgs/msg/control_command.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/lane_map.hpp"
#include "iahrl_msgs/msg/object_array.hpp"
#include "iahrl_msgs/msg/step_result.hpp"
#include "iahrl_msgs/msg/task_info.hpp"
#include "rosgraph_msgs/msg/clock.hpp"
#include "sumo_env.hpp"

namespace sim {

using iahrl::graph::Context;
using iahrl::graph::GraphError;
using iahrl::graph::Publisher;
using iahrl::graph::Qos;
using iahrl::sim::EnvConfig;
using iahrl::sim::SumoEnv;
namespace msg = iahrl_msgs::msg;

namespace {

// EndReason's values are StepResult's REASON_* on the wire.
using iahrl::driving::EndReason;
static_assert(static_cast<uint8_t>(EndReason::kSuccess) ==
              msg::StepResult_Constants::REASON_SUCCESS);
static_assert(static_cast<uint8_t>(EndReason::kCollision) ==
              msg::StepResult_Constants::REASON_COLLISION);
static_assert(static_cast<uint8_t>(EndReason::kTimeout) ==
              msg::StepResult_Constants::REASON_TIMEOUT);
static_assert(static_cast<uint8_t>(EndReason::kOffRoute) ==
              msg::StepResult_Constants::REASON_OFF_ROUTE);
static_assert(static_cast<uint8_t>(EndReason::kAborted) ==
              msg::StepResult_Constants::REASON_ABORTED);

EnvConfig read_config(Context& ctx) {
  EnvConfig c;
  const std::string task = ctx.param<std::string>("task");
  auto spec = iahrl::sim::find_task(task);
  if (!spec && !ctx.describing()) {
    std::string names;
    for (const auto& n : iahrl::sim::task_names()) names += (names.empty() ? "" : ", ") + n;
    throw GraphError("unknown task '" + task + "' (one of " + names + ")");
  }
  c.task = spec.value_or(iahrl::sim::TaskSpec{});
  c.task.name = task;
  c.task.spawn_count = static_cast<int>(ctx.param<int64_t>("spawn_count", c.task.spawn_count));
  c.task.spawn_radius_m = ctx.param<double>("spawn_radius_m", c.task.spawn_radius_m);
  c.task.target_speed_mps = ctx.param<double>("target_speed_mps", c.task.target_speed_mps);
  c.network_file = ctx.param<std::string>("network_file", "");
  c.network_dir = ctx.param<std::string>("network_dir", "");
  c.connection.backend = ctx.param<std::string>("backend", "libsumo");
  c.connection.binary = ctx.param<std::string>("sumo_binary", "sumo");
  c.connection.host = ctx.param<std::string>("sumo_host", "localhost");
  c.connection.port = static_cast<int>(ctx.param<int64_t>("sumo_port", 0));
  const std::string driver = ctx.param<std::string>("ego_driver", "model");
  if (driver != "model" && driver != "sumo")
    throw GraphError("ego_driver must be 'model' or 'sumo' (got '" + driver + "')");
  c.ego_driver = driver == "sumo" ? iahrl::sim::EgoDriver::kSumo : iahrl::sim::EgoDriver::kModel;
  auto& v = c.vehicle;
  v.wheelbase_m = ctx.param<double>("vehicle.wheelbase_m", v.wheelbase_m);
  v.length_m = ctx.param<double>("vehicle.length_m", v.length_m);
  v.width_m = ctx.param<double>("vehicle.width_m", v.width_m);
  v.rear_overhang_m = ctx.param<double>("vehicle.rear_overhang_m", v.rear_overhang_m);
  v.max_steer_rad = ctx.param<double>("vehicle.max_steer_rad", v.max_steer_rad);
  v.max_steer_rate_radps =
      ctx.param<double>("vehicle.max_steer_rate_radps", v.max_steer_rate_radps);
  v.max_accel_mps2 = ctx.param<double>("vehicle.max_accel_mps2", v.max_accel_mps2);
  v.max_brake_mps2 = ctx.param<double>("vehicle.max_brake_mps2", v.max_brake_mps2);
  v.max_speed_mps = ctx.param<double>("vehicle.max_speed_mps", v.max_speed_mps);
  auto& r = c.reward;
  r = iahrl::sim::reward_for(c.task);
  r.lambda_v = ctx.param<double>("reward.lambda_v", r.lambda_v);
  r.lambda_c = ctx.param<double>("reward.lambda_c", r.lambda_c);
  r.lambda_s = ctx.param<double>("reward.lambda_s", r.lambda_s);
  r.v_max_mps = ctx.param<double>("reward.v_max_mps", r.v_max_mps);
  r.v_des_mps = ctx.param<double>("reward.v_des_mps", r.v_des_mps);
  const std::string survive = ctx.param<std::string>("reward.survive_penalty", "on_failure");
  if (survive != "on_failure" && survive != "per_step")
    throw GraphError("reward.survive_penalty must be 'on_failure' or 'per_step'");
  r.survive_per_step = survive == "per_step";
  c.step_s = ctx.param<double>("step_s", c.step_s);
  c.max_steps = static_cast<int>(ctx.param<int64_t>("max_steps", c.max_steps));
  c.safe_distance_m = ctx.param<double>("safe_distance_m", c.safe_distance_m);
  c.off_route_m = ctx.param<double>("off_route_m", c.off_route_m);
  c.task.min_spawn_gap_m = ctx.param<double>("min_spawn_gap_m", c.task.min_spawn_gap_m);
  c.ignore_foe_prob = ctx.param<double>("background.ignore_foe_prob", c.ignore_foe_prob);
  c.impatience = ctx.param<double>("background.impatience", c.impatience);
  c.driver_sigma = ctx.param<double>("background.sigma", c.driver_sigma);
  c.lc_assertive = ctx.param<double>("background.lc_assertive", c.lc_assertive);
  c.lane_change_duration_s =
      ctx.param<double>("background.lane_change_duration_s", c.lane_change_duration_s);
  c.task.inflow_vph = ctx.param<double>("background.inflow_vph", c.task.inflow_vph);
  return c;
}

void set_time(builtin_interfaces::msg::Time& t, int64_t ns) {
  t.sec(static_cast<int32_t>(ns / 1000000000LL));
  t.nanosec(static_cast<uint32_t>(ns % 1000000000LL));
}

void set_pose(geometry_msgs::msg::Pose& p, const iahrl::sim::Pose2& q) {
  p.position().x(q.x);
  p.position().y(q.y);
  p.position().z(0);
  p.orientation().x(0);
  p.orientation().y(0);
  p.orientation().z(std::sin(q.yaw / 2));
  p.orientation().w(std::cos(q.yaw / 2));
}

// `on_command_timeout`: fail (the default) or abort; true for abort. Throws for anything else.
bool abort_on_timeout(Context& ctx) {
  const std::string v = ctx.param<std::string>("on_command_timeout", "fail");
  if (v != "fail" && v != "abort")
    throw GraphError("on_command_timeout must be 'fail' or 'abort' (got '" + v + "')");
  return v == "abort";
}

// `mode`: lockstep (the default) or real_time; true for real_time. Throws for anything else.
bool real_time_mode(Context& ctx) {
  const std::string mode = ctx.param<std::string>("mode", "lockstep");
  if (mode != "lockstep" && mode != "real_time")
    throw GraphError("mode must be 'lockstep' or 'real_time' (got '" + mode + "')");
  return mode == "real_time";
}

}  // namespace

class SumoBridge {
 public:
  explicit SumoBridge(Context& ctx)
      : ctx_(ctx),
        config_(read_config(ctx)),
        seed_(static_cast<uint64_t>(ctx.param<int64_t>("seed", 0))),
        seed_stride_(static_cast<uint64_t>(ctx.param<int64_t>("seed_stride", 1))),
        episodes_(ctx.param<int64_t>("episodes", 0)),
        real_time_(real_time_mode(ctx)),
        command_timeout_s_(ctx.param<double>("command_timeout_s", 10.0)),
        start_retry_s_(ctx.param<double>("start_retry_s", 1.0)),
        abort_on_timeout_(abort_on_timeout(ctx)),
        recover_timeout_s_(ctx.param<double>("recover_timeout_s", 300.0)),
        wait_for_readers_(ctx.param<int64_t>("wait_for_readers", 1)),
        wait_for_ego_readers_(ctx.param<int64_t>("wait_for_ego_readers", 1)),
        ego_pub_(ctx.publisher<msg::EgoState>("sim/ego")),
        objects_pub_(ctx.publisher<msg::ObjectArray>("sim/objects")),
        step_pub_(ctx.publisher<msg::StepResult>("sim/step", Qos::ros_default().keep_last(1000))),
        task_pub_(ctx.publisher<msg::TaskInfo>("sim/task", Qos::latched())),
        map_pub_(ctx.publisher<msg::LaneMap>("sim/map", Qos::latched())),
        clock_pub_(
            ctx.publisher<rosgraph_msgs::msg::Clock>("/clock", Qos::ros_default().keep_last(1))) {
    if (episodes_ < 0) throw GraphError("episodes must be >= 0 (0: until stopped)");
    if (!(command_timeout_s_ > 0)) throw GraphError("command_timeout_s must be > 0");
    if (!(start_retry_s_ > 0)) throw GraphError("start_retry_s must be > 0");
    if (wait_for_readers_ < 0) throw GraphError("wait_for_readers must be >= 0");
    if (wait_for_ego_readers_ < 1) throw GraphError("wait_for_ego_readers must be >= 1");
    if (!(recover_timeout_s_ >= 0))
      throw GraphError("recover_timeout_s must be >= 0 (0: wait for ever)");
    if (const std::string problems = config_.validate(); !problems.empty() && !ctx.describing())
      throw GraphError(problems);
    model_driver_ = config_.ego_driver == iahrl::sim::EgoDriver::kModel;
    iahrl::graph::SubscriptionOptions<msg::ControlCommand> opts;
    opts = iahrl::driving::checked(opts);
    ctx.subscribe<msg::ControlCommand>(
        "control/command", [this](const msg::ControlCommand& c) { on_command(c); }, opts);
    if (seed_stride_ < 1 || seed_stride_ > 1000000)
      throw GraphError("seed_stride must be in [1, 1000000] (got " + std::to_string(seed_stride_) +
                       ")");
    if (ctx.describing()) return;
    env_ = std::make_unique<SumoEnv>(config_);
    ctx.log().info("task ", config_.task.name, " on ", env_->network_file(), " (",
                   config_.connection.backend, ", ego driven by ",
                   model_driver_ ? "the bicycle model" : "SUMO", ", ",
                   real_time_ ? "real time" : "lockstep", ")");
    // Start once the readers are there (a sample before that would be lost), then step.
    ctx.timer(std::chrono::milliseconds(20), [this] { tick(); });
    if (real_time_ || !model_driver_) {
      const auto period = real_time_
                              ? std::chrono::nanoseconds(static_cast<int64_t>(config_.step_s * 1e9))
                              : std::chrono::nanoseconds(1000);
      ctx.timer(period, [this] { free_step(); });
    }
  }

 private:
  // Startup and the lockstep watchdog.
  void tick() {
    if (!started_) {
      const bool ready =
          static_cast<int64_t>(step_pub_.matched_readers()) >= wait_for_readers_ &&
          (!model_driver_ || real_time_ ||
           static_cast<int64_t>(ego_pub_.matched_readers()) >= wait_for_ego_readers_);
      if (!ready) {
        if (aborted_ > 0)
          recover_or_fail("after episode " + std::to_string(episode_ - 1) +
                          " was aborted, the readers are not back");
        return;
      }
      started_ = true;
      begin_episode();
      return;
    }
    if (!model_driver_ || real_time_ || finished_) return;
    const auto now = std::chrono::steady_clock::now();
    const double waited = std::chrono::duration<double>(now - published_at_).count();
    if (!ever_answered_ && !answered_ && waited > start_retry_s_ &&
        std::chrono::duration<double>(now - unanswered_since_).count() <= command_timeout_s_ &&
        (!start_acknowledged() || start_readers() > start_readers_)) {
      // The run's first start, unanswered, and not acknowledged by every reader or with readers
      // that matched after it went out: a stack in another process may still be connecting (its
      // readers matched at our writers before our samples can reach them: slower with DDS
      // Security, whose endpoints exchange keys after matching). The same step is published
      // again every start_retry_s, for up to command_timeout_s. A start every reader there is
      // acknowledged (in one container: at once) is not repeated, so a slow stack does not see
      // its first step twice (and a repeated one is acted on once: the step is the same).
      ctx_.log().info("episode ", episode_, "'s start unanswered for ", start_retry_s_,
                      " s: publishing it again (the stack may still be connecting)");
      publish_start();
      return;
    }
    if (waited <= command_timeout_s_) return;
    const std::string what = "no /control/command for step " + std::to_string(step_) + " within " +
                             std::to_string(command_timeout_s_) + " s";
    if (ending_ && abort_on_timeout_) {  // the episode is over: on to the next one
      ctx_.log().warn(what, " (the last step of episode ", episode_, "): starting the next");
      ending_ = false;
      if (end_episode()) begin_episode();
      return;
    }
    if (!abort_on_timeout_)
      throw GraphError(what + " (lockstep: a controller must answer every step)");
    if (answered_) {  // an episode in progress: it ends here, as aborted
      abort_episode(what);
      return;
    }
    // The episode's start went unanswered: its readers are gone or not back yet.
    recover_or_fail(what);
    ctx_.log().warn(what, ": offering episode ", episode_, " again (", step_readers(),
                    " /sim/step readers)");
    ++step_;
    begin_episode(/*again=*/true);
  }

  // Nothing has answered since unanswered_since_: an error once that is recover_timeout_s ago.
  void recover_or_fail(const std::string& what) const {
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - unanswered_since_).count();
    if (recover_timeout_s_ > 0 && waited > recover_timeout_s_)
      throw GraphError(what + "; nothing answered for " + std::to_string(recover_timeout_s_) +
                       " s (recover_timeout_s)");
  }

  std::string step_readers() const { return std::to_string(step_pub_.matched_readers()); }

  // Ends the episode in progress without a step of SUMO: done, REASON_ABORTED, counted by the
  // metrics as aborted. The next one starts when tick() sees the readers again.
  void abort_episode(const std::string& why) {
    ++aborted_;
    ctx_.log().warn("episode ", episode_, " (seed ", env_->task().seed, ") aborted after ",
                    env_->episode_steps(), " steps: ", why, " (", aborted_, " aborted so far)");
    iahrl::sim::StepOutcome out;
    out.done = true;
    out.reason = iahrl::sim::EndReason::kAborted;
    ++step_;
    publish_step(out);
    if (!end_episode()) return;
    started_ = false;  // tick() starts the next episode once /sim/step has its readers
    unanswered_since_ = std::chrono::steady_clock::now();
  }

  void on_command(const msg::ControlCommand& c) {
    last_command_ = {c.throttle(), c.brake(), c.steering_rad()};
    have_command_ = true;
    if (!started_ || finished_ || real_time_ || !model_driver_) return;
    if (c.stamp().step() != step_) return;  // an answer to an earlier step
    answered_ = true;
    ever_answered_ = true;
    if (ending_) {  // the answer to an episode's last step: SUMO resets instead of stepping
      ending_ = false;
      if (end_episode()) begin_episode();
      return;
    }
    advance(last_command_);
  }

  void free_step() {
    if (!started_ || finished_) return;
    iahrl::sim::Actuation u = have_command_ ? last_command_ : iahrl::sim::Actuation{0, 1, 0};
    advance(u);
  }

  void advance(const iahrl::sim::Actuation& u) {
    const iahrl::sim::StepOutcome out = [&] {
      auto t = sumo_step_stage_.time();
      return env_->step(u);
    }();
    ++step_;
    publish_step(out);
    if (!out.done) return;
    ctx_.log().info("episode ", episode_, " (seed ", env_->task().seed,
                    "): ", iahrl::sim::to_string(out.reason), " after ", env_->episode_steps(),
                    " steps, return ", env_->episode_return());
    if (model_driver_ && !real_time_) {
      ending_ = true;  // the reset follows the last step's command (on_command)
      return;
    }
    if (end_episode()) begin_episode();
  }

  // After an episode's last step is published: on to the next episode, or, when that was the
  // last one, the launch is asked to end (false).
  bool end_episode() {
    ++episode_;
    if (episodes_ > 0 && episode_ >= static_cast<uint64_t>(episodes_)) {
      finished_ = true;
      ctx_.request_shutdown(0);
      return false;
    }
    ++step_;
    return true;
  }

  // `again`: the same episode offered once more after its start went unanswered.
  void begin_episode(bool again = false) {
    {
      auto t = sumo_reset_stage_.time();
      env_->reset(seed_ + episode_ * seed_stride_);
    }
    if (!again) unanswered_since_ = std::chrono::steady_clock::now();
    answered_ = false;
    publish_start();
  }

  // The matched readers of the ego state and the step result.
  int64_t start_readers() const {
    return static_cast<int64_t>(ego_pub_.matched_readers() + step_pub_.matched_readers());
  }

  // Whether every matched reader of the step's ego state and result acknowledged all of them.
  bool start_acknowledged() {
    return ego_pub_.wait_for_all_acked(std::chrono::nanoseconds(0)) &&
           step_pub_.wait_for_all_acked(std::chrono::nanoseconds(0));
  }

  // The start of the episode in progress (again, unchanged, when nothing has stepped yet).
  void publish_start() {
    start_readers_ = start_readers();
    publish_task();
    publish_step(iahrl::sim::StepOutcome{});
  }

  int64_t sim_ns() const {
    return static_cast<int64_t>(std::llround(static_cast<double>(step_) * config_.step_s * 1e9));
  }

  template <class Stamp>
  void stamp(Stamp& s) const {
    s.step(step_);
    s.episode(episode_);
    set_time(s.sim_time(), sim_ns());
  }

  void publish_task() {
    const auto& t = env_->task();
    msg::TaskInfo info;
    stamp(info.stamp());
    info.task(config_.task.name);
    info.seed(t.seed);
    info.action_count(static_cast<uint32_t>(config_.task.action_count));
    info.target_speed_mps(config_.task.target_speed_mps);
    set_pose(info.start(), t.start);
    set_pose(info.goal(), t.goal);
    info.goal_radius_m(t.goal_radius_m);
    info.route_edges(t.route_edges);
    info.route_lanes(t.route_lanes);
    info.target_lane(t.target_lane);
    task_pub_.publish(info);
    {
      msg::LaneMap map = iahrl::driving::lanes_to_msg(env_->lanes());
      stamp(map.stamp());
      map_pub_.publish(map);  // stamped with the episode it belongs to
    }
  }

  void publish_step(const iahrl::sim::StepOutcome& out) {
    const auto& e = env_->ego();
    {
      auto s = ego_pub_.loan();
      stamp(s->stamp());
      s->lane_index(e.lane_index);
      s->x_m(e.kin.x);
      s->y_m(e.kin.y);
      s->yaw_rad(e.kin.yaw);
      s->speed_mps(e.kin.speed);
      s->accel_mps2(e.kin.accel);
      s->yaw_rate_radps(e.kin.yaw_rate);
      s->steer_rad(e.kin.steer);
      s->length_m(config_.vehicle.length_m);
      s->width_m(config_.vehicle.width_m);
      s->wheelbase_m(config_.vehicle.wheelbase_m);
      auto t = publish_ego_stage_.time();
      ego_pub_.publish(std::move(s));
    }
    {
      auto s = objects_pub_.loan();
      stamp(s->stamp());
      const auto& objs = env_->objects();
      const std::size_t n =
          std::min<std::size_t>(objs.size(), msg::ObjectArray_Constants::CAPACITY);
      s->count(n);
      for (std::size_t i = 0; i < n; ++i) {
        auto& o = s->objects()[i];
        o.id(objs[i].id);
        o.lane_index(objs[i].lane_index);
        o.lane_s_m(objs[i].lane_s);
        o.x_m(objs[i].box.cx);
        o.y_m(objs[i].box.cy);
        o.yaw_rad(objs[i].box.yaw);
        o.speed_mps(objs[i].speed);
        o.accel_mps2(objs[i].accel);
        o.length_m(objs[i].box.length);
        o.width_m(objs[i].box.width);
        static_assert(iahrl::driving::kMaxNextLanes == msg::ObjectState_Constants::MAX_NEXT_LANES);
        uint64_t known = 0;
        for (std::size_t k = 0; k < iahrl::driving::kMaxNextLanes && objs[i].next_lanes[k] >= 0;
             ++k)
          o.next_lanes()[known++] = objs[i].next_lanes[k];
        o.next_lane_count(known);
        static_assert(static_cast<uint8_t>(iahrl::driving::TurnSignal::kNone) ==
                          msg::ObjectState_Constants::TURN_SIGNAL_NONE &&
                      static_cast<uint8_t>(iahrl::driving::TurnSignal::kLeft) ==
                          msg::ObjectState_Constants::TURN_SIGNAL_LEFT &&
                      static_cast<uint8_t>(iahrl::driving::TurnSignal::kRight) ==
                          msg::ObjectState_Constants::TURN_SIGNAL_RIGHT &&
                      static_cast<uint8_t>(iahrl::driving::TurnSignal::kBoth) ==
                          msg::ObjectState_Constants::TURN_SIGNAL_BOTH);
        o.turn_signal(static_cast<uint64_t>(objs[i].turn_signal));
      }
      auto t = publish_objects_stage_.time();
      objects_pub_.publish(std::move(s));
    }
    {
      auto s = step_pub_.loan();
      stamp(s->stamp());
      s->reward(out.reward);
      s->episode_return(env_->episode_return());
      s->episode_steps(static_cast<uint32_t>(env_->episode_steps()));
      s->done(out.done);
      s->reason(static_cast<uint8_t>(out.reason));
      s->collision(out.collision);
      s->safe_distance_violation(out.safe_distance_violation);
      auto t = publish_step_stage_.time();
      step_pub_.publish(std::move(s));
    }
    {
      rosgraph_msgs::msg::Clock c;
      set_time(c.clock(), sim_ns());
      auto t = publish_clock_stage_.time();
      clock_pub_.publish(c);
    }
    published_at_ = std::chrono::steady_clock::now();
  }

  Context& ctx_;
  EnvConfig config_;
  uint64_t seed_, seed_stride_;  // episode e runs with seed_ + e * seed_stride_
  int64_t episodes_;
  bool real_time_;
  double command_timeout_s_;
  double start_retry_s_;
  bool abort_on_timeout_;
  double recover_timeout_s_;
  int64_t wait_for_readers_;
  int64_t wait_for_ego_readers_;
  bool model_driver_ = true;
  Publisher<msg::EgoState> ego_pub_;
  Publisher<msg::ObjectArray> objects_pub_;
  Publisher<msg::StepResult> step_pub_;
  Publisher<msg::TaskInfo> task_pub_;
  Publisher<msg::LaneMap> map_pub_;
  // Profiled stages (IAHRL_PROFILE_DIR): SUMO's step and an episode's reset.
  iahrl::graph::ProfileStage sumo_step_stage_ = ctx_.profile_stage("sumo.step");
  iahrl::graph::ProfileStage sumo_reset_stage_ = ctx_.profile_stage("sumo.reset");
  // each publish of a step (delivery to in-process readers happens inside it)
  iahrl::graph::ProfileStage publish_ego_stage_ = ctx_.profile_stage("publish /sim/ego");
  iahrl::graph::ProfileStage publish_objects_stage_ = ctx_.profile_stage("publish /sim/objects");
  iahrl::graph::ProfileStage publish_step_stage_ = ctx_.profile_stage("publish /sim/step");
  iahrl::graph::ProfileStage publish_clock_stage_ = ctx_.profile_stage("publish /clock");
  Publisher<rosgraph_msgs::msg::Clock> clock_pub_;
  std::unique_ptr<SumoEnv> env_;
  bool started_ = false;
  bool finished_ = false;
  bool have_command_ = false;
  iahrl::sim::Actuation last_command_;
  uint64_t step_ = 0;
  uint64_t episode_ = 0;
  uint64_t aborted_ = 0;
  // Lockstep recovery: whether a command answered the episode in progress, and since when its
  // start has been offered without an answer.
  bool answered_ = false;
  bool ending_ = false;         // lockstep: an episode's last step is out, its command awaited
  bool ever_answered_ = false;  // any step of this run answered (the stack is connected)
  int64_t start_readers_ = 0;   // start_readers() when the episode's start went out
  std::chrono::steady_clock::time_point unanswered_since_;
  std::chrono::steady_clock::time_point published_at_ = std::chrono::steady_clock::now();
};

}  // namespace sim

IAHRL_REGISTER_COMPONENT(sim::SumoBridge)
