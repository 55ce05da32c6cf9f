#pragma once
// The paper's five tasks on their SUMO networks (components/sim/networks/<task>/).

#include <optional>
#include <string>
#include <vector>

#include "sim_core.hpp"

namespace iahrl::sim {

struct TaskSpec {
  std::string name;
  bool lane_change = false;
  double centre_x = 0, centre_y = 0;  // spawn-radius centre (the junction); lane change: the ego
  // The ego: from the end of `ego_from` minus `ego_start_before_end_m` to `goal_after_m` along
  // `ego_to`. Lane change: `ego_lane` of `ego_from` at `ego_start_pos_m`, goal on `target_lane`.
  std::string ego_from, ego_to;
  double ego_start_before_end_m = 30;
  double goal_after_m = 30;
  int ego_lane = 0;
  int target_lane = -1;
  double ego_start_pos_m = 0;
  int spawn_count = 7;
  double min_spawn_gap_m = 12;  // between spawned vehicles (same lane: along it) and the ego
  double spawn_radius_m = 70;
  double spawn_speed_min_mps = 0, spawn_speed_max_mps = 0;  // background and ego
  // Background vehicles keep their spawn speed as their desired speed (slow and fast traffic side
  // by side) instead of accelerating to the speed limit.
  bool background_keeps_speed = false;
  // Background vehicles entering through every entry edge during the episode (vehicles per
  // hour per entry, SUMO flows drawn from its seeded RNG): traffic that persists, as the paper's
  // roaming CARLA autopilots do, instead of draining away as the spawned vehicles leave.
  double inflow_vph = 0;
  int action_count = 2;
  double target_speed_mps = 8.33;
};

// The paper's reward weights for the task: lambda_v 2 and v_des for the lane change, else 1 and 0.
RewardConfig reward_for(const TaskSpec& task);

const std::vector<std::string>& task_names();
// The task's reference setup, or nothing for an unknown name.
std::optional<TaskSpec> find_task(const std::string& name);

}  // namespace iahrl::sim
