#pragma once
// Trajectory prediction of the surrounding vehicles, without DDS: the m nearest relevant
// vehicles, each followed along its lane's centreline (through the junction) at constant speed
// (or constant acceleration), sampled at K+1 points; seeded Gaussian position noise for the
// robustness study.
//
// Relevant: vehicles on lanes that conflict with the ego's route (a lane, or one it leads to
// within three lanes, whose centreline comes within the two half widths of a route lane's:
// crossing, merging, adjacent and oncoming lanes), and vehicles ahead of the ego on the route.
//
// With `follow_routes` a vehicle that names its next lanes (Vehicle::next_lanes: its route, which
// the simulator knows; a privileged input, as a perfect reading of turn signals would be) is
// followed along them instead of the straightest successors, and it is relevant when its lane or
// one of its next four comes near the ego's route. A vehicle that names none is treated as above;
// a next lane that is not a successor of the one before ends what is followed.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "iahrl/driving/core.hpp"

namespace iahrl::perception {

struct PredictorConfig {
  int64_t max_vehicles = 5;     // m
  int64_t points = 6;           // K + 1, the first at the current step
  double dt_s = 0.5;            // spacing of the points
  bool constant_accel = false;  // else constant speed
  double noise_sigma_m = 0.0;   // i.i.d. Gaussian noise on every predicted x and y
  uint64_t noise_seed = 0;
  double range_m = 100.0;      // farther vehicles are ignored
  bool follow_routes = false;  // follow Vehicle::next_lanes where given (see above)
  std::string validate() const;
};

struct Vehicle {
  uint64_t id = 0;
  int64_t lane_index = -1;
  double x = 0, y = 0, yaw = 0;  // centre of the footprint
  double speed = 0, accel = 0;
  double length = 0, width = 0;
  // The lanes its route takes after lane_index, -1 after the last known (all -1: unknown).
  static constexpr std::size_t kMaxNextLanes = 8;
  std::array<int64_t, kMaxNextLanes> next_lanes = unknown_lanes();
  static constexpr std::array<int64_t, kMaxNextLanes> unknown_lanes() {
    std::array<int64_t, kMaxNextLanes> a{};
    a.fill(-1);
    return a;
  }
};

struct Prediction {
  uint64_t id = 0;
  bool valid = false;  // false: a padding slot
  double length = 0, width = 0;
  std::vector<double> x, y, yaw, speed;
};

class Predictor {
 public:
  explicit Predictor(const PredictorConfig& config);
  const PredictorConfig& config() const noexcept { return cfg_; }
  // The noise while running (σ ≥ 0); returns why not, or "".
  std::string set_noise_sigma(double sigma_m);

  // The road map and the ego's route (its lanes in order, plus the lane change's target lane).
  void set_map(std::vector<driving::LaneInfo> lanes);
  void set_route(const std::vector<int64_t>& route_lanes, int64_t target_lane = -1);
  bool ready() const noexcept { return !lanes_.empty() && !route_.empty(); }
  bool relevant_lane(int64_t lane) const;  // a conflicting lane (not a route lane)

  // Exactly max_vehicles predictions, nearest first, padding after the vehicles. `step` seeds
  // the noise (same step and seed, same noise).
  std::vector<Prediction> predict(double ego_x, double ego_y, const std::vector<Vehicle>& vehicles,
                                  uint64_t step) const;
  // One vehicle's prediction along its lane (no noise).
  Prediction predict_one(const Vehicle& v) const;

 private:
  PredictorConfig cfg_;
  std::vector<driving::LaneInfo> lanes_;
  std::vector<int64_t> route_;
  std::vector<char> on_route_, near_, conflicting_;
  bool relevant(const Vehicle& v) const;  // by its lane, or by its next lanes (follow_routes)
  bool follows(int64_t from, int64_t to) const;  // `to` is a successor of `from`
  driving::Polyline route_line_;
};

}  // namespace iahrl::perception
