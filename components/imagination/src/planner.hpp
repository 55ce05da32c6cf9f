#pragma once
// Werling et al. (2010) Frenet-optimal behaviour planning for one high-level action, without
// DDS: candidate end states around the action's target, costs C = k_lat C_lat + k_lon C_lon,
// kinematic limits, time-indexed oriented-box collision checks against the predicted
// trajectories; candidates are sorted by cost and checked lazily, so the cheapest valid one is
// found without checking them all. No valid candidate gives a fallback (an emergency stop, or
// the trajectory safe the longest), flagged.

#include <cstdint>
#include <string>
#include <vector>

#include "frenet.hpp"
#include "iahrl/driving/core.hpp"

namespace iahrl::imagination {

// The high-level actions. Intersections and roundabout (n = 2): go, yield. Lane change (n = 3):
// change lane, keep lane fast, keep lane slow.
enum class Action : uint8_t { kGo, kYield, kChangeLane, kKeepFast, kKeepSlow };
const char* to_string(Action a);
// Action i of a task with n actions.
Action action_of(uint32_t index, uint32_t action_count);

struct PlannerConfig {
  // costs (Werling): C_lat = k_j J_lat + k_t T + k_p (d1 - d_target)^2, C_lon likewise
  double k_j = 0.1, k_t = 0.1, k_p = 1.0, k_lat = 1.0, k_lon = 1.0;
  // the end-state grid
  double t_min_s = 2.0, t_max_s = 6.0, t_step_s = 0.5;  // manoeuvre durations
  int64_t d_samples = 2;                                // lateral: target +- d_samples * d_step
  double d_step_m = 0.25;
  double v_step_mps = 0.5;  // velocity keeping: speeds in the band
  int64_t s_samples = 4;    // follow: target - s_samples * s_step ... target
  double s_step_m = 1.0;
  int64_t stop_samples = 12;  // stop: the stop line - stop_samples * stop_step ... it
  double stop_step_m = 0.5;
  // the behaviours
  double speed_split_mps = 5.0 / 3.6;  // go / keep fast above, yield / keep slow below
  double d0_m = 3.0, tau_s = 2.5;      // following: D0 + tau * v_lead
  double stop_margin_m = 1.0;          // the stop line: s_stop minus this
  // limits and checks
  double max_speed_mps = 16.7, max_accel_mps2 = 3.0, max_decel_mps2 = 6.0, max_curvature_1pm = 0.25;
  double collision_margin_m =
      0.6;  // the ego's footprint grown by this on every side must not touch a prediction
  // ... and by this much more per second ahead (predictions err more the farther they reach)
  double collision_margin_growth_mps = 0.0;
  double stitch_distance_m = 0.5;      // stitching: the ego within this of the previous plan
  double stitch_speed_mps = 1.0;       // ... and within this of its speed
  double horizon_s = 6.0, dt_s = 0.1;  // the full-rate trajectory
  int64_t imagined_points = 6;         // zeta: K + 1 points
  double imagined_dt_s = 0.5;
  // The points of each prediction the collision checks use (0: all of them; past the last one
  // a vehicle is extrapolated): fixes the low level's view while the high level's imagination
  // horizon is swept (the predictor then carries more points than the checks read).
  int64_t obstacle_points = 0;
  // Fast rejection (the same chosen behaviour either way): a candidate is first tested at the
  // samples where the last rejected ones failed (a cached witness), and per sample only the
  // predictions that can reach any candidate are tested (a space-time broad phase). false: every
  // candidate is checked sample by sample against every prediction (the reference that the tests
  // and the benchmark compare against).
  bool fast_rejection = true;
  // What a behaviour without a valid candidate drives. kStop: full braking in place, whatever
  // the braking runs into. kLongestSafe: the braking when it touches no prediction over the
  // horizon, else of it (checked for contact) and the candidates within the longitudinal limits
  // (checked for contact and the speed and curvature limits, sample by sample) the one whose
  // first violation comes latest (ties: the braking, then the cheaper candidate). Either is
  // flagged infeasible.
  enum class Fallback : uint8_t { kStop, kLongestSafe };
  Fallback fallback = Fallback::kStop;
  driving::VehicleLimits vehicle;  // the footprint
  std::string validate() const;
};

// "stop", "longest_safe"; fallback_of returns false for any other name.
const char* to_string(PlannerConfig::Fallback f);
bool fallback_of(const std::string& name, PlannerConfig::Fallback& out);

struct Obstacle {  // a predicted vehicle (centre of its footprint)
  std::vector<double> x, y, yaw;
  double dt_s = 0.5;
  double length = 4.5, width = 1.8;
};

struct PlanInput {
  const FrenetFrame* frame = nullptr;
  CartesianState ego;  // rear axle
  std::vector<Obstacle> obstacles;
  double target_speed_mps = 8.33;
  double s_stop = -1;     // station of the conflict zone on the reference (< 0: none)
  double target_d_m = 0;  // lane change: the target lane's lateral offset
  // This action's behaviour of the previous cycle (one dt_s ago). When the ego is still on it,
  // planning starts from its state at dt_s instead of the measured one (Werling's stitching: the
  // plan does not chase the tracking error, and a deceleration already begun is kept).
  const struct Behaviour* previous = nullptr;
  // For a lane change: the keep-fast behaviour already planned this cycle from this same input
  // (all but `previous`). A blocked change holds the lane with the keep-fast plan from its own
  // start state; when that state is the keep-fast plan's (bit for bit, stitched alike) the plan
  // is reused instead of planned again (with fast_rejection; the result is the same).
  const struct Behaviour* keep_fast = nullptr;
};

struct Behaviour {
  Action action = Action::kGo;
  bool feasible = false;  // false: no valid candidate: the fallback (PlannerConfig::fallback),
                          // or for a lane change holding the current lane (the fallback if that
                          // fails too)
  double cost = 0;
  uint64_t candidates_total = 0;
  uint64_t candidates_checked = 0;  // visited in cost order (all of them when none is valid)
  uint64_t samples_tested = 0;      // (candidate, sample) states tested: the checks' work
  std::vector<double> x, y, yaw, speed, accel, curvature;    // every dt_s over horizon_s
  std::vector<double> zeta_x, zeta_y, zeta_yaw, zeta_speed;  // imagined_points every imagined_dt_s
  double dt_s = 0.1, imagined_dt_s = 0.5;
  std::vector<FrenetState> frenet;  // the full-rate samples in the Frenet frame (for stitching)
  bool stitched = false;            // planned from the previous cycle's state
  FrenetState start;                // the state planned from (measured or stitched)
};

// The stop line's station on the reference: where the route enters its first junction (the first
// internal lane's start); -1 when the route has none.
double stop_station(const FrenetFrame& frame, const std::vector<driving::LaneInfo>& lanes,
                    const std::vector<int64_t>& route_lanes);

// The target lane's lateral offset from the reference at the ego's station (the lane change).
double target_offset(const FrenetFrame& frame, const Reference& target, const CartesianState& ego);

// Without a reference: braking in place along the heading, flagged infeasible.
Behaviour standstill(const PlannerConfig& config, Action action, const CartesianState& ego);

class BehaviourPlanner {
 public:
  explicit BehaviourPlanner(const PlannerConfig& config);
  const PlannerConfig& config() const noexcept { return cfg_; }
  Behaviour plan(Action action, const PlanInput& in) const;

 private:
  PlannerConfig cfg_;
};

}  // namespace iahrl::imagination
