#pragma once
// Trajectory tracking for the ego, without DDS: a PID on speed (with the trajectory's
// acceleration as feed-forward) to throttle/brake, and pure pursuit on the trajectory's path to
// the steering angle.

#include <vector>

#include "iahrl/driving/core.hpp"

namespace iahrl::control {

struct PidGains {
  double kp = 1.5;
  double ki = 0.3;
  double kd = 0.0;
  double integral_limit = 2.0;     // |integral of the speed error| in m
  double integral_zone_mps = 0.5;  // integrate only while |speed error| is below this
};

struct ControllerConfig {
  PidGains speed;
  double lookahead_min_m = 3.0;  // pure pursuit: Ld = lookahead_min + lookahead_time * v
  double lookahead_time_s = 0.6;
  double stop_speed_mps = 0.2;  // below this reference the vehicle is held with `hold_brake`
  double hold_brake = 0.5;
  driving::VehicleLimits vehicle;  // wheelbase, steering and acceleration limits
  std::string validate() const;
};

// A time-sampled trajectory in the map frame (the behaviour's full-rate trajectory).
struct Trajectory {
  std::vector<double> x, y, speed, accel;
  double dt = 0.1;
};

struct Tracking {
  driving::Actuation command;
  double speed_ref = 0;
  double lateral_error = 0;  // signed, of the rear axle from the path (left positive)
  double lookahead_m = 0;
};

class TrackingController {
 public:
  explicit TrackingController(const ControllerConfig& config);
  const ControllerConfig& config() const noexcept { return cfg_; }
  // New gains or limits while running (the state is kept); returns why `config` is invalid
  // (then nothing changes), or "".
  std::string reconfigure(const ControllerConfig& config);
  // One control step of length dt (the simulation step).
  Tracking update(const driving::EgoKinematics& ego, const Trajectory& trajectory, double dt);
  void reset();

 private:
  ControllerConfig cfg_;
  double integral_ = 0;
  double last_error_ = 0;
  bool has_last_ = false;
};

}  // namespace iahrl::control
