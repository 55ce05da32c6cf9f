#pragma once
// What every component checks of a driving message before it reads one (the subscriptions'
// validation hooks): counts within capacity and every number it reads finite. A sample that
// fails is dropped and reported (graph::RejectionLog), so a malformed or hostile peer cannot
// feed NaN into a planner or index past an array. Each returns the problem, or nothing.

#include <optional>
#include <string>

#include "iahrl_msgs/msg/behaviors.hpp"
#include "iahrl_msgs/msg/control_command.hpp"
#include "iahrl_msgs/msg/decision.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/lane_map.hpp"
#include "iahrl_msgs/msg/object_array.hpp"
#include "iahrl_msgs/msg/predicted_objects.hpp"
#include "iahrl_msgs/msg/reference_path.hpp"
#include "iahrl_msgs/msg/step_result.hpp"
#include "iahrl_msgs/msg/task_info.hpp"

namespace iahrl::driving {

std::optional<std::string> check(const iahrl_msgs::msg::EgoState& m);
std::optional<std::string> check(const iahrl_msgs::msg::ObjectArray& m);
std::optional<std::string> check(const iahrl_msgs::msg::PredictedObjects& m);
std::optional<std::string> check(const iahrl_msgs::msg::Behaviors& m);
std::optional<std::string> check(const iahrl_msgs::msg::Behavior& m);
std::optional<std::string> check(const iahrl_msgs::msg::StepResult& m);
std::optional<std::string> check(const iahrl_msgs::msg::ControlCommand& m);
std::optional<std::string> check(const iahrl_msgs::msg::Decision& m);
std::optional<std::string> check(const iahrl_msgs::msg::ReferencePath& m);
// Lane indices within the map: LaneMap's successors, TaskInfo's route lanes and target lane
// (-1: none) against no map, only their sign (the receiver holds the map and checks the rest).
std::optional<std::string> check(const iahrl_msgs::msg::LaneMap& m);
std::optional<std::string> check(const iahrl_msgs::msg::TaskInfo& m);

}  // namespace iahrl::driving
