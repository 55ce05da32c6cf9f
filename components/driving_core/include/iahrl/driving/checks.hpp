#pragma once
// What every component checks of a driving message before it reads one (the subscriptions'
// validation hooks): counts within capacity and every number it reads finite. A sample that
// fails is dropped and reported (graph::RejectionLog), so a malformed or hostile peer cannot
// feed NaN into a planner or index past an array. Each returns the problem, or nothing.

#include <optional>
#include <string>

#include "iahrl_msgs/msg/behaviors.hpp"
#include "iahrl_msgs/msg/control_command.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/object_array.hpp"
#include "iahrl_msgs/msg/predicted_objects.hpp"
#include "iahrl_msgs/msg/step_result.hpp"

namespace iahrl::driving {

std::optional<std::string> check(const iahrl_msgs::msg::EgoState& m);
std::optional<std::string> check(const iahrl_msgs::msg::ObjectArray& m);
std::optional<std::string> check(const iahrl_msgs::msg::PredictedObjects& m);
std::optional<std::string> check(const iahrl_msgs::msg::Behaviors& m);
std::optional<std::string> check(const iahrl_msgs::msg::Behavior& m);
std::optional<std::string> check(const iahrl_msgs::msg::StepResult& m);
std::optional<std::string> check(const iahrl_msgs::msg::ControlCommand& m);

}  // namespace iahrl::driving
