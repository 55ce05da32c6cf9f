#pragma once
// The driving stack of a bringup graph in one thread, without DDS: SumoEnv, the route planner,
// the predictor, the Frenet imagination and the tracking controller, called in the order the
// lockstep graph runs them and fed the same values the messages carry (so a fixed or H-RANDOM
// high level drives the same episodes as `iahrl launch`; tests/rollout checks it). What it adds
// is speed (no DDS hop, ~3x the graph's steps per second) and exact re-simulation: an episode is
// a function of its seed and the high-level choices, which the privileged oracle uses to try
// every behaviour from the same state.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "frenet.hpp"
#include "planner.hpp"
#include "predictor.hpp"
#include "route_planner.hpp"
#include "sumo_env.hpp"
#include "tracking_controller.hpp"

namespace iahrl::rollout {

struct PipelineConfig {
  sim::EnvConfig env;
  route::RoutePlannerConfig route;
  perception::PredictorConfig predictor;
  imagination::PlannerConfig planner;
  control::ControllerConfig controller;
  // A probe of the observation alone: when > 0, observed_predictions() holds predictions with
  // this many points (a second predictor, same settings otherwise) while the imagination still
  // plans against the predictor's own; 0: the same predictions.
  int64_t observe_points = 0;
};

// The configuration of every part as the task bringups give it (the components' defaults, the
// task's reward, and on the junction tasks the predictor and imagination settings of
// bringup/params/junctions.yaml).
PipelineConfig reference_config(const std::string& task);

class Pipeline {
 public:
  explicit Pipeline(const PipelineConfig& config);

  // Starts an episode with seed `seed`: SUMO's reset, the route, the map for the predictor and
  // the imagination's stop line. Returns false (see route_message()) when the route planner
  // found no reference: every behaviour is then an emergency stop, as in the graph.
  // `first_step`: the graph's global step number of the episode's first step (the predictor's
  // noise is seeded by it); by default the number the bridge gives it after the last episode.
  bool reset(uint64_t seed, std::optional<uint64_t> first_step = std::nullopt);
  uint64_t first_step() const noexcept { return first_step_; }
  // The graph's step counter as it stands after an episode of `steps` steps that began at
  // `first_step` (the oracle's last re-simulation may have stopped elsewhere).
  void end_episode_at(uint64_t first_step, uint64_t steps) noexcept { step_ = first_step + steps; }
  // The behaviours of the current step (one per high-level action).
  const std::vector<imagination::Behaviour>& behaviours();
  // The predictions the behaviours of the current step were planned against (after behaviours()).
  const std::vector<perception::Prediction>& predictions() const noexcept { return predictions_; }
  // The predictions the observation is built from (PipelineConfig::observe_points).
  const std::vector<perception::Prediction>& observed_predictions() const noexcept {
    return cfg_.observe_points > 0 ? observed_ : predictions_;
  }
  // Tracks behaviour `action` for one step; the behaviours of the step must have been planned.
  sim::StepOutcome step(uint32_t action);

  uint32_t action_count() const noexcept;
  uint64_t episode_step() const noexcept { return env_.episode_steps(); }
  sim::SumoEnv& env() noexcept { return env_; }
  const std::string& route_message() const noexcept { return route_message_; }

 private:
  PipelineConfig cfg_;
  sim::SumoEnv env_;
  imagination::BehaviourPlanner planner_;
  perception::Predictor predictor_;
  std::optional<perception::Predictor> observer_;
  std::vector<perception::Prediction> observed_;
  control::TrackingController controller_;
  std::vector<driving::LaneInfo> lanes_;
  bool map_set_ = false;
  std::optional<imagination::FrenetFrame> frame_;
  imagination::Reference target_;
  double s_stop_ = -1;
  std::array<std::optional<imagination::Behaviour>, 4> previous_;
  std::vector<imagination::Behaviour> behaviours_;
  std::vector<perception::Vehicle> vehicles_;
  std::vector<perception::Prediction> predictions_;
  bool planned_ = false;
  uint64_t step_ = 0, first_step_ = 0;
  bool first_episode_ = true;
  std::string route_message_;
  // The route of the last seed: a re-simulation of the same episode reuses it (the planner is
  // seeded, but its wall-time guard could cut an attempt on a loaded machine).
  std::optional<uint64_t> route_seed_;
  route::RouteResult route_;
};

}  // namespace iahrl::rollout
