#pragma once
// Trajectory prediction of the surrounding vehicles, without DDS: the m nearest relevant
// vehicles, each followed along its lane's centreline (through the junction) at constant speed,
// constant acceleration or as a driver follows the road (PredictorConfig::Model), sampled at K+1
// points; seeded Gaussian position noise for the robustness study.
//
// The motion along the path (PredictorConfig::model):
// - constant_speed (the default), constant_accel (never backwards);
// - car_following: a driver who keeps to the road's speed and to the car ahead. It accelerates
//   (accel_mps2) towards the speed limit of the lane it is on at each moment, scaled by how much
//   faster than its present lane's limit it drives now (at most 1.3; never below 1 unless it
//   cruises: moving, |accel| < 1 m/s^2, when it keeps its own speed); brakes
//   (decel_mps2) so as to enter a slower lane (a turn's internal lane) at that lane's speed; and
//   never drives faster than lets it stop behind the vehicle ahead on its path (Krauss's safe
//   speed with headway_s and min_gap_m, the leader predicted in the same way). The vehicle ahead
//   is the nearest vehicle in range whose centre lies within 1.5 m of the path ahead and heads
//   within 30 degrees of it; the ego is never one (its motion is the choice being made). Speeds
//   are integrated in steps of about 0.1 s (dt_s / round(dt_s / 0.1)).
//
// Relevant: vehicles on lanes that conflict with the ego's route (a lane, or one it leads to
// within three lanes, whose centreline comes within the two half widths of a route lane's:
// crossing, merging, adjacent and oncoming lanes), and vehicles ahead of the ego on the route.
//
// The paths a vehicle is followed along (PredictorConfig::paths):
// - lanes (the default): its lane, then the straightest successor at every fork;
// - routes: the next lanes it names (Vehicle::next_lanes: its route, which the simulator knows; a
//   privileged input), then as lanes; a next lane that is not a successor of the one before ends
//   what is followed, and a vehicle that names none is treated as with lanes;
// - signals: the next lanes its turn indicators say (Vehicle::turn_signal, what a camera sees):
//   at the junction its lane ends at, a successor the map's turns (LaneInfo::turns) give to the
//   signalled side (left: left, partly left or turning round; right: right or partly right; no
//   signal or the hazard lights: straight on), preferring one that meets the ego's route where
//   the signal allows several; by the geometry (the successor that turns most to the signalled
//   side, the straightest without a signal) where the map has no turns or none matches. After
//   that junction, the straightest. A vehicle already inside a junction has made that junction's
//   choice (its indicator still shows it), so the signal names nothing further.
// With routes or signals a vehicle is relevant when its lane or one of the next four it follows
// comes near the ego's route, or when its lane is on the route and it is ahead of the ego.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "iahrl/driving/core.hpp"

namespace iahrl::perception {

struct PredictorConfig {
  int64_t max_vehicles = 5;  // m
  int64_t points = 6;        // K + 1, the first at the current step
  double dt_s = 0.5;         // spacing of the points
  enum class Model { kConstantSpeed, kConstantAccel, kCarFollowing };
  Model model = Model::kConstantSpeed;  // the motion along the path (see above)
  // car_following: the driver's acceleration, comfortable braking, headway and standstill gap
  double accel_mps2 = 2.0, decel_mps2 = 3.0, headway_s = 1.0, min_gap_m = 2.5;
  double noise_sigma_m = 0.0;  // i.i.d. Gaussian noise on every predicted x and y
  uint64_t noise_seed = 0;
  double range_m = 100.0;  // farther vehicles are ignored
  enum class Paths { kLanes, kRoutes, kSignals };
  Paths paths = Paths::kLanes;  // what a vehicle is followed along (see above)
  std::string validate() const;
};

// "lanes", "routes", "signals"; paths_of returns false for any other name.
const char* to_string(PredictorConfig::Paths p);
bool paths_of(const std::string& name, PredictorConfig::Paths& out);
// "constant_speed", "constant_accel", "car_following"; model_of returns false for another name.
const char* to_string(PredictorConfig::Model m);
bool model_of(const std::string& name, PredictorConfig::Model& out);

struct Vehicle {
  uint64_t id = 0;
  int64_t lane_index = -1;
  double x = 0, y = 0, yaw = 0;  // centre of the footprint
  double speed = 0, accel = 0;
  double length = 0, width = 0;
  // The lanes its route takes after lane_index (paths: routes).
  driving::NextLanes next_lanes = driving::unknown_next_lanes();
  driving::TurnSignal turn_signal = driving::TurnSignal::kNone;  // (paths: signals)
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
  // One vehicle's prediction along its path (no noise).
  Prediction predict_one(const Vehicle& v) const;
  // The next lanes its turn indicators say (paths: signals, above), from its lane and the map.
  driving::NextLanes signalled_lanes(const Vehicle& v) const;

 private:
  PredictorConfig cfg_;
  std::vector<driving::LaneInfo> lanes_;
  std::vector<int64_t> route_;
  int64_t target_lane_ = -1;
  std::vector<char> on_route_, near_, conflicting_;
  bool following() const noexcept { return cfg_.paths != PredictorConfig::Paths::kLanes; }
  // v with the next lanes it is followed along: with signals, those its indicators say.
  Vehicle with_path(const Vehicle& v) const;
  bool relevant(const Vehicle& v) const;  // by its lane, or by its next lanes (routes, signals)
  // The centreline a vehicle is followed along (with routes or signals along v.next_lanes), where
  // it stands on it, and the speed limit from where each of its lanes begins.
  struct Path {
    driving::Polyline chain;
    double s0 = 0;
    std::vector<double> lane_start, lane_limit;
    double limit_at(double s) const;
  };
  Path path_of(const Vehicle& v) const;
  // How far the model can take v within the points' horizon (the path's length needed, less its
  // 10-m allowance; car_following: its acceleration throughout, the farthest a leader can be).
  double reach_m(const Vehicle& v) const;
  // How far along its path the vehicle has gone, and its speed, at each point's time (the
  // constant models; car_following in predict()).
  void constant_motion(const Vehicle& v, std::vector<double>& d, std::vector<double>& speed) const;
  // car_following on a grid of `sub` steps per point: `leader` (or null) with its start on v's
  // path and its motion on the same grid.
  struct Leader {
    double s0 = 0, length = 0;
    const std::vector<double>*d = nullptr, *speed = nullptr;
  };
  void follow(const Vehicle& v, const Path& path, const Leader* leader, int sub,
              std::vector<double>& d, std::vector<double>& speed) const;
  Prediction sample(const Vehicle& v, const Path& path, const std::vector<double>& d,
                    const std::vector<double>& speed, std::size_t stride) const;
  Prediction predict_path(const Vehicle& v) const;  // one vehicle, no leader
  bool follows(int64_t from, int64_t to) const;     // `to` is a successor of `from`
  // The successor of `lane` whose centreline (its chord, against the end of `lane`) turns least
  // (side 0), most to the left (+1) or most to the right (-1), a turn of more than 135° never
  // counting as the most to one side; -1 when it has none.
  int64_t successor(int64_t lane, int side) const;
  // The successor of a lane ending at a junction that a turn signal names (above); by the map's
  // turns where it has them, else by the geometry.
  int64_t signalled_successor(int64_t lane, driving::TurnSignal signal) const;
  driving::Polyline route_line_;
};

}  // namespace iahrl::perception
