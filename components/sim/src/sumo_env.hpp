#pragma once
// The driving environment on SUMO, without DDS: one episode of one task at a time.
//
//   SumoEnv env(config);          // validates everything, loads the SUMO backend
//   env.reset(seed);              // loads the network, spawns the ego and the background
//   while (!out.done) out = env.step(actuation);
//
// The ego is a kinematic bicycle model placed in SUMO with moveToXY (its route set, so SUMO
// vehicles see it), or, with `ego_driver = sumo`, a SUMO vehicle driven by SUMO's own model on
// the same route (the SUMO baseline). Background vehicles are SUMO vehicles whose junction model
// ignores right of way with a probability. Everything is seeded: one seed, one episode.

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "sim_core.hpp"
#include "sumo_api.hpp"
#include "tasks.hpp"

namespace iahrl::sim {

// A bad configuration: the message names the parameter.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class EgoDriver : uint8_t { kModel, kSumo };
using driving::EndReason;
using driving::to_string;

struct EnvConfig {
  TaskSpec task;
  std::string network_file;  // empty: <network_dir>/<task>.net.xml
  std::string network_dir;   // empty: default_network_dir()
  SumoConnection connection;
  EgoDriver ego_driver = EgoDriver::kModel;
  VehicleLimits vehicle;
  RewardConfig reward;
  double step_s = 0.1;
  int max_steps = 600;
  double safe_distance_m = 0.5;   // a box gap below this counts as a collision
  double off_route_m = 4.0;       // lateral distance from the route's lanes that ends an episode
  double goal_lateral_m = 0.5;    // lane change: centred on the target lane within this
  double goal_heading_rad = 0.1;  // lane change: aligned with the target lane within this
  // Background traffic (SUMO vType attributes).
  double ignore_foe_prob = 1.0;  // jmIgnoreFoeProb and jmIgnoreJunctionFoeProb
  double impatience = 0.5;
  double driver_sigma = 0.5;
  double lc_assertive = 3.0;            // lane change task: lcAssertive of the background
  double lane_change_duration_s = 3.0;  // SUMO's --lanechange.duration (0: instant)
  // Returns an empty string when valid, else every problem, each naming its parameter.
  std::string validate() const;
};

struct TaskDescription {
  uint64_t seed = 0;
  Pose2 start;  // rear axle
  Pose2 goal;
  double goal_radius_m = 0;
  std::vector<std::string> route_edges;
  std::vector<int64_t> route_lanes;
  int64_t target_lane = -1;  // LaneMap index
};

struct ObjectObservation {
  uint64_t id = 0;
  std::string sumo_id;
  int64_t lane_index = -1;
  double lane_s = 0;
  Box box;  // centre and footprint
  double speed = 0;
  double accel = 0;
  // The lanes its route takes after lane_index. Its intention, read from SUMO: privileged (a
  // perception stack infers it), used only by a predictor set to follow routes.
  driving::NextLanes next_lanes = driving::unknown_next_lanes();
  // Its turn indicators as SUMO's driver sets them (before a turn at a junction, at a lane change
  // or a roundabout's exit): what a camera sees, read by a predictor set to follow signals.
  driving::TurnSignal turn_signal = driving::TurnSignal::kNone;
};

struct EgoObservation {
  EgoKinematics kin;  // rear axle
  int64_t lane_index = -1;
  Box box;
};

struct StepOutcome {
  double reward = 0;
  bool done = false;
  EndReason reason = EndReason::kNone;
  bool collision = false;  // overlap or safe-distance violation
  bool overlap = false;
  bool safe_distance_violation = false;
  double min_gap_m = 0;  // to the nearest vehicle
};

struct StepTiming {
  uint64_t steps = 0;
  std::chrono::nanoseconds in_sumo{0};  // inside backend calls
  std::chrono::nanoseconds total{0};    // the whole step()
};

class SumoEnv {
 public:
  explicit SumoEnv(EnvConfig config);  // throws ConfigError, std::runtime_error
  ~SumoEnv();
  SumoEnv(const SumoEnv&) = delete;
  SumoEnv& operator=(const SumoEnv&) = delete;

  // Starts an episode. Throws std::runtime_error when the task cannot be set up (e.g. the
  // requested vehicles do not fit within the spawn radius).
  void reset(uint64_t seed);
  // Advances one step with the ego's actuation (ignored with ego_driver = sumo).
  StepOutcome step(const Actuation& u);
  // From now to the episode's end the background is the traffic present now, driven without
  // noise: every background vehicle's imperfection (sigma) is set to 0, and a vehicle entering
  // later is removed in the step it enters, before anyone observes it. What remains random in an
  // episode (the inflow's insertions, the drivers' speed noise) is gone, so the rest of the
  // episode is the current state's continuation under SUMO's driver models (deterministic with
  // ignore_foe_prob 0 or 1): a probe of what the current state alone says about the future (the
  // oracle's `--future frozen`), not a task. A newcomer's collision is not counted. reset() ends
  // it.
  void freeze_traffic();
  bool traffic_frozen() const noexcept { return !frozen_ids_.empty(); }

  const EnvConfig& config() const noexcept { return cfg_; }
  const TaskDescription& task() const noexcept { return task_; }
  const std::vector<LaneInfo>& lanes() const noexcept { return lanes_; }
  const EgoObservation& ego() const noexcept { return ego_; }
  const std::vector<ObjectObservation>& objects() const noexcept { return objects_; }
  uint64_t episode_steps() const noexcept { return episode_steps_; }
  double episode_return() const noexcept { return episode_return_; }
  double sim_time() const noexcept { return sim_time_; }
  // Background vehicles that collided with each other this episode (SUMO's check; removed).
  uint64_t background_collisions() const noexcept { return bg_collisions_; }
  const StepTiming& timing() const noexcept { return timing_; }
  const std::string& network_file() const noexcept { return net_file_; }

 private:
  struct Clock;
  std::vector<std::string> load_args(uint64_t seed) const;
  void read_map();
  void plan_routes();
  void spawn(std::mt19937_64& rng);
  void observe();
  int64_t lane_index(const std::string& id) const;
  driving::NextLanes next_lanes(const std::string& id, int64_t lane);
  bool leads_to(int64_t lane, const std::string& edge, int depth = 0) const;
  Box ego_box(const EgoKinematics& k) const;

  EnvConfig cfg_;
  BicycleModel model_;
  std::unique_ptr<SumoApi> api_;
  std::string net_file_;
  std::filesystem::path work_dir_;
  std::string vtypes_file_;
  bool map_read_ = false;
  std::vector<LaneInfo> lanes_;
  std::unordered_map<std::string, int64_t> lane_of_;
  std::vector<std::vector<std::string>> bg_routes_;
  Polyline route_line_;  // centreline of the ego's route lanes
  double goal_s_ = 0;
  std::vector<int64_t> drivable_;
  TaskDescription task_;
  EgoObservation ego_;
  std::vector<ObjectObservation> objects_;
  uint64_t episode_steps_ = 0;
  double episode_return_ = 0;
  double sim_time_ = 0;
  uint64_t bg_collisions_ = 0;
  std::unordered_map<std::string, uint64_t> flow_ids_;  // entered vehicles' ObjectObservation ids
  std::unordered_set<std::string> frozen_ids_;  // freeze_traffic(): the vehicles present then
  // the vehicles' routes (their edges), read once per vehicle and episode
  std::unordered_map<std::string, std::vector<std::string>> routes_;
  bool episode_live_ = false;
  StepTiming timing_;
};

}  // namespace iahrl::sim
