#include "tracking_controller.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace iahrl::control {

std::string ControllerConfig::validate() const {
  std::ostringstream o;
  if (!(speed.kp >= 0) || !(speed.ki >= 0) || !(speed.kd >= 0)) o << "gains must be >= 0; ";
  if (!(speed.integral_limit >= 0)) o << "integral_limit must be >= 0; ";
  if (!(speed.integral_zone_mps > 0)) o << "integral_zone_mps must be > 0; ";
  if (!(lookahead_min_m > 0)) o << "lookahead_min_m must be > 0; ";
  if (!(lookahead_time_s >= 0)) o << "lookahead_time_s must be >= 0; ";
  if (!(hold_brake >= 0 && hold_brake <= 1)) o << "hold_brake must be in [0, 1]; ";
  o << vehicle.validate();
  std::string s = o.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

TrackingController::TrackingController(const ControllerConfig& config) : cfg_(config) {}

std::string TrackingController::reconfigure(const ControllerConfig& config) {
  std::string problem = config.validate();
  if (problem.empty()) cfg_ = config;
  return problem;
}

void TrackingController::reset() {
  integral_ = 0;
  last_error_ = 0;
  has_last_ = false;
}

Tracking TrackingController::update(const driving::EgoKinematics& ego, const Trajectory& traj,
                                    double dt) {
  Tracking t;
  const driving::Polyline path = driving::Polyline::from_points(traj.x, traj.y);
  // Speed and acceleration references at the closest point, by arc length.
  double s0 = 0;
  std::size_t i0 = 0;
  if (!path.empty()) {
    const driving::Projection p = driving::project(path, ego.x, ego.y);
    s0 = std::max(0.0, p.s);
    t.lateral_error = p.lateral;
  }
  // the trajectory sample at arc length s0 (samples with no motion share one s)
  std::vector<double> cum(traj.x.size(), 0.0);
  for (std::size_t i = 1; i < traj.x.size(); ++i)
    cum[i] = cum[i - 1] + std::hypot(traj.x[i] - traj.x[i - 1], traj.y[i] - traj.y[i - 1]);
  while (i0 + 1 < cum.size() && cum[i0 + 1] <= s0) ++i0;
  double speed_ref = traj.speed.empty() ? 0.0 : traj.speed[std::min(i0, traj.speed.size() - 1)];
  double accel_ref = traj.accel.empty() ? 0.0 : traj.accel[std::min(i0, traj.accel.size() - 1)];
  if (i0 + 1 < cum.size() && i0 + 1 < traj.speed.size() && cum[i0 + 1] > cum[i0]) {
    const double f = std::clamp((s0 - cum[i0]) / (cum[i0 + 1] - cum[i0]), 0.0, 1.0);
    speed_ref += f * (traj.speed[i0 + 1] - traj.speed[i0]);
  }
  t.speed_ref = speed_ref;

  // Longitudinal: PID on the speed error plus feed-forward, as acceleration.
  const driving::VehicleLimits& v = cfg_.vehicle;
  const double e = speed_ref - ego.speed;
  // The integral acts near the reference only (|e| < integral_zone): no wind-up while ramping.
  if (std::abs(e) < cfg_.speed.integral_zone_mps)
    integral_ =
        std::clamp(integral_ + e * dt, -cfg_.speed.integral_limit, cfg_.speed.integral_limit);
  const double de = has_last_ ? (e - last_error_) / dt : 0.0;
  last_error_ = e;
  has_last_ = true;
  const double a = accel_ref + cfg_.speed.kp * e + cfg_.speed.ki * integral_ + cfg_.speed.kd * de;
  if (speed_ref < cfg_.stop_speed_mps && ego.speed < 2 * cfg_.stop_speed_mps) {
    t.command.brake = std::max(cfg_.hold_brake, std::clamp(-a / v.max_brake_mps2, 0.0, 1.0));
    integral_ = 0;
  } else if (a >= 0) {
    t.command.throttle = std::clamp(a / v.max_accel_mps2, 0.0, 1.0);
  } else {
    t.command.brake = std::clamp(-a / v.max_brake_mps2, 0.0, 1.0);
  }

  // Lateral: pure pursuit to the point Ld ahead of the closest point.
  t.lookahead_m = cfg_.lookahead_min_m + cfg_.lookahead_time_s * ego.speed;
  if (path.empty()) {
    t.command.steering_rad = ego.steer;
    return t;
  }
  double gx, gy, gh;
  driving::point_at(path, s0 + t.lookahead_m, gx, gy, gh);
  const double dx = gx - ego.x, dy = gy - ego.y;
  const double ld = std::max(std::hypot(dx, dy), 1e-3);
  const double alpha = driving::wrap_angle(std::atan2(dy, dx) - ego.yaw);
  t.command.steering_rad = std::clamp(std::atan2(2.0 * v.wheelbase_m * std::sin(alpha), ld),
                                      -v.max_steer_rad, v.max_steer_rad);
  return t;
}

}  // namespace iahrl::control
