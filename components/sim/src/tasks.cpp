#include "tasks.hpp"

namespace iahrl::sim {

RewardConfig reward_for(const TaskSpec& task) {
  RewardConfig r;
  if (task.lane_change) {
    r.lambda_v = 2.0;
    // The top of the 10-30 km/h traffic. Measured with the trained policies: with v_des = 20 km/h
    // the return grows with the time spent driving and they never change lanes (SR 0.00); with
    // 30 km/h a step at the target speed earns ~0 and the road's end costs only lambda_s, so the
    // lane change still has no pull (SR 0.02). See README, Results.
    r.v_des_mps = 30 / 3.6;
  }
  return r;
}

const std::vector<std::string>& task_names() {
  static const std::vector<std::string> names{"three_way", "four_way", "five_way", "roundabout",
                                              "lane_change"};
  return names;
}

std::optional<TaskSpec> find_task(const std::string& name) {
  TaskSpec t;
  t.name = name;
  if (name == "three_way") {
    // from the minor southern arm, left across both lanes of the priority road
    t.ego_from = "S_in";
    t.ego_to = "W_out";
    t.inflow_vph = 200;  // components/sim/README.md, Calibration
  } else if (name == "four_way") {
    // from the minor southern arm, left across the east-west priority road and the oncoming arm
    t.ego_from = "S_in";
    t.ego_to = "W_out";
    t.inflow_vph = 150;
  } else if (name == "five_way") {
    // from minor arm A3 across the A0-A2 priority road to A1
    t.ego_from = "A3_in";
    t.ego_to = "A1_out";
    t.inflow_vph = 300;
  } else if (name == "roundabout") {
    // enter from the south, half way round, leave to the north
    t.ego_from = "S_in";
    t.ego_to = "N_out";
    t.spawn_count = 10;
    t.spawn_radius_m = 80;
    t.inflow_vph = 400;
  } else if (name == "lane_change") {
    t.lane_change = true;
    t.ego_from = t.ego_to = "road";
    t.ego_lane = 0;
    t.target_lane = 1;
    t.ego_start_pos_m = 150;
    t.goal_after_m = 250;  // a point on the target lane, for route planning
    t.spawn_count = 20;
    t.spawn_radius_m = 50;
    t.min_spawn_gap_m = 9;
    t.spawn_speed_min_mps = 10 / 3.6;
    t.spawn_speed_max_mps = 30 / 3.6;
    // Heavy traffic at different speeds: each vehicle drives on at its initial 10-30 km/h. With
    // everyone accelerating to the speed limit instead, the ego's own lane flowed at v_des and
    // never changing lanes scored the same return as always changing (-20.1 vs -20.7 over 100
    // episodes), so the task asked for no lane change at all.
    t.background_keeps_speed = true;
    t.action_count = 3;
  } else {
    return std::nullopt;
  }
  return t;
}

}  // namespace iahrl::sim
