#pragma once
// The simulator's own core: the paper's low-level reward, and the driving core's names that the
// environment uses unqualified.

#include "iahrl/driving/core.hpp"

namespace iahrl::sim {

using driving::Actuation;
using driving::BicycleModel;
using driving::Box;
using driving::box_gap;
using driving::boxes_overlap;
using driving::EgoKinematics;
using driving::kPi;
using driving::LaneInfo;
using driving::nav_deg_to_yaw;
using driving::point_at;
using driving::Polyline;
using driving::Pose2;
using driving::project;
using driving::Projection;
using driving::VehicleLimits;
using driving::wrap_angle;
using driving::yaw_to_nav_deg;

// --- reward ------------------------------------------------------------------------------

// The paper's low-level reward (eq. 10/11): r = lambda_v * (v - v_des) / v_max
// - lambda_c * 1_collision - lambda_s * 1_s. v_des is 0 on the intersection and roundabout tasks.
// The paper calls 1_s "whether our agent survives"; its tables (positive returns over hundreds of
// steps) rule out a per-step penalty, so 1_s here marks the step on which the episode ends
// without success and without collision (timeout, off route): `survive_penalty: on_failure`.
// `per_step` charges it on every step instead, as the formula reads literally.
struct RewardConfig {
  double lambda_v = 1.0;
  double lambda_c = 2.0;
  double lambda_s = 1.0;
  double v_max_mps = 13.89;
  double v_des_mps = 0.0;
  bool survive_per_step = false;
};
double low_level_reward(const RewardConfig& c, double speed, bool collision, bool failed_end);

}  // namespace iahrl::sim
