// control::PidController: follows the selected behaviour's full-rate trajectory. For each step
// the framework's StepSync hands it the ego state and the decision of that step together
// (lockstep: matching stamps), and it publishes the command for that step. Gains in params.yaml.
// The speed loop's integrator and derivative start afresh at each episode's start (a new episode,
// or its start offered again: driving::EpisodeStarts).

#include <cmath>
#include <optional>
#include <string>

#include "iahrl/driving/checked.hpp"
#include "iahrl/driving/episode_start.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/step_sync.hpp"
#include "iahrl_msgs/msg/control_command.hpp"
#include "iahrl_msgs/msg/decision.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "tracking_controller.hpp"

namespace control {

using iahrl::graph::Context;
using iahrl::graph::GraphError;
namespace msg = iahrl_msgs::msg;

class PidController {
 public:
  explicit PidController(Context& ctx)
      : ctx_(ctx),
        ctl_(read(ctx)),
        pub_(ctx.publisher<msg::ControlCommand>("control/command")),
        starts_(ctx) {
    step_s_ = ctx.param<double>("step_s", 0.1);
    // The gains and the lookahead may change while running (`ros2 param set /controller
    // speed.kp 0.8`); the rest is read once.
    live(ctx, "speed.kp", [](auto& c) -> double& { return c.speed.kp; });
    live(ctx, "speed.ki", [](auto& c) -> double& { return c.speed.ki; });
    live(ctx, "speed.kd", [](auto& c) -> double& { return c.speed.kd; });
    live(ctx, "lookahead_min_m", [](auto& c) -> double& { return c.lookahead_min_m; });
    live(ctx, "lookahead_time_s", [](auto& c) -> double& { return c.lookahead_time_s; });
    if (!(step_s_ > 0)) throw GraphError("step_s must be > 0");
    sync_.emplace(
        ctx, std::array<std::string, 2>{"sim/ego", "decision/behavior"},
        [this](const msg::EgoState& e, const msg::Decision& d) {
          act(e, d);
          return true;
        },
        std::tuple{iahrl::driving::checked<msg::EgoState>(),
                   iahrl::driving::checked<msg::Decision>()});
    sync_->on_episode([this](uint64_t) { ctl_.reset(); });
  }

 private:
  static iahrl::control::ControllerConfig read(Context& ctx) {
    iahrl::control::ControllerConfig c;
    c.speed.kp = ctx.param<double>("speed.kp");
    c.speed.ki = ctx.param<double>("speed.ki");
    c.speed.kd = ctx.param<double>("speed.kd");
    c.speed.integral_limit = ctx.param<double>("speed.integral_limit", c.speed.integral_limit);
    c.speed.integral_zone_mps =
        ctx.param<double>("speed.integral_zone_mps", c.speed.integral_zone_mps);
    c.lookahead_min_m = ctx.param<double>("lookahead_min_m");
    c.lookahead_time_s = ctx.param<double>("lookahead_time_s");
    c.stop_speed_mps = ctx.param<double>("stop_speed_mps", c.stop_speed_mps);
    c.hold_brake = ctx.param<double>("hold_brake", c.hold_brake);
    auto& v = c.vehicle;
    v.wheelbase_m = ctx.param<double>("vehicle.wheelbase_m", v.wheelbase_m);
    v.max_steer_rad = ctx.param<double>("vehicle.max_steer_rad", v.max_steer_rad);
    v.max_accel_mps2 = ctx.param<double>("vehicle.max_accel_mps2", v.max_accel_mps2);
    v.max_brake_mps2 = ctx.param<double>("vehicle.max_brake_mps2", v.max_brake_mps2);
    if (const std::string p = c.validate(); !p.empty() && !ctx.describing()) throw GraphError(p);
    return c;
  }

  // Makes `name` (read by read()) live: a new value goes into field(config).
  template <class Field>
  void live(Context& ctx, const std::string& name, Field field) {
    ctx.live<double>(name, [this, field](double v) -> std::optional<std::string> {
      iahrl::control::ControllerConfig c = ctl_.config();
      field(c) = v;
      std::string problem = ctl_.reconfigure(c);
      if (problem.empty()) return std::nullopt;
      return problem;
    });
  }

  void act(const msg::EgoState& e, const msg::Decision& d) {
    if (starts_.is_start(e.stamp())) ctl_.reset();  // also a start offered again
    const auto& b = d.behavior();
    const auto n = static_cast<long>(b.point_count());
    traj_.x.assign(b.x_m().begin(), b.x_m().begin() + n);
    traj_.y.assign(b.y_m().begin(), b.y_m().begin() + n);
    traj_.speed.assign(b.speed_mps().begin(), b.speed_mps().begin() + n);
    traj_.accel.assign(b.accel_mps2().begin(), b.accel_mps2().begin() + n);
    traj_.dt = b.dt_s();
    ego_.x = e.x_m();
    ego_.y = e.y_m();
    ego_.yaw = e.yaw_rad();
    ego_.speed = e.speed_mps();
    ego_.steer = e.steer_rad();
    const iahrl::control::Tracking t = ctl_.update(ego_, traj_, step_s_);
    auto s = pub_.loan();
    s->stamp(e.stamp());
    s->throttle(t.command.throttle);
    s->brake(t.command.brake);
    s->steering_rad(t.command.steering_rad);
    pub_.publish(std::move(s));
  }

  Context& ctx_;
  iahrl::control::TrackingController ctl_;
  iahrl::graph::Publisher<msg::ControlCommand> pub_;
  iahrl::driving::EpisodeStarts starts_;
  double step_s_ = 0.1;
  iahrl::control::Trajectory traj_;  // buffers reused every step
  iahrl::driving::EgoKinematics ego_;
  std::optional<iahrl::graph::StepSync<msg::EgoState, msg::Decision>> sync_;
};

}  // namespace control

IAHRL_REGISTER_COMPONENT(control::PidController)
