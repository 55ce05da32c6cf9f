#pragma once
// The road map between the driving core and its message, in one place: sim::SumoBridge publishes
// its lanes on /sim/map (iahrl_msgs/LaneMap) with lanes_to_msg, and every component that reads
// the map converts it back with lanes_from_msg.

#include <vector>

#include "iahrl/driving/core.hpp"
#include "iahrl_msgs/msg/lane_map.hpp"

namespace iahrl::driving {

// Every lane of `map`, in order (a lane's index is its index in the message), with its centre
// line as a Polyline.
std::vector<LaneInfo> lanes_from_msg(const iahrl_msgs::msg::LaneMap& map);

// The message of `lanes`, unstamped (the publisher stamps it).
iahrl_msgs::msg::LaneMap lanes_to_msg(const std::vector<LaneInfo>& lanes);

}  // namespace iahrl::driving
