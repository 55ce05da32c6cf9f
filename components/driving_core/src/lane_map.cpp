#include "iahrl/driving/lane_map.hpp"

#include <utility>

namespace iahrl::driving {

static_assert(
    static_cast<uint8_t>(Turn::kUnknown) == iahrl_msgs::msg::Lane_Constants::TURN_UNKNOWN &&
    static_cast<uint8_t>(Turn::kStraight) == iahrl_msgs::msg::Lane_Constants::TURN_STRAIGHT &&
    static_cast<uint8_t>(Turn::kLeft) == iahrl_msgs::msg::Lane_Constants::TURN_LEFT &&
    static_cast<uint8_t>(Turn::kPartLeft) == iahrl_msgs::msg::Lane_Constants::TURN_PARTLEFT &&
    static_cast<uint8_t>(Turn::kRight) == iahrl_msgs::msg::Lane_Constants::TURN_RIGHT &&
    static_cast<uint8_t>(Turn::kPartRight) == iahrl_msgs::msg::Lane_Constants::TURN_PARTRIGHT &&
    static_cast<uint8_t>(Turn::kTurnaround) == iahrl_msgs::msg::Lane_Constants::TURN_TURNAROUND);

std::vector<LaneInfo> lanes_from_msg(const iahrl_msgs::msg::LaneMap& map) {
  std::vector<LaneInfo> lanes;
  lanes.reserve(map.lanes().size());
  std::vector<double> x, y;
  for (const auto& l : map.lanes()) {
    LaneInfo li;
    li.id = l.id();
    li.edge = l.edge_id();
    li.internal = l.internal();
    li.width = l.width_m();
    li.speed_limit = l.speed_limit_mps();
    x.clear();
    y.clear();
    for (const auto& p : l.centerline()) {
      x.push_back(p.x());
      y.push_back(p.y());
    }
    li.centre = Polyline::from_points(x, y);
    li.successors = l.successors();
    // checked on receipt: one per successor, each a TURN_* value
    for (uint8_t t : l.successor_turns()) li.turns.push_back(static_cast<Turn>(t));
    lanes.push_back(std::move(li));
  }
  return lanes;
}

iahrl_msgs::msg::LaneMap lanes_to_msg(const std::vector<LaneInfo>& lanes) {
  iahrl_msgs::msg::LaneMap map;
  for (const auto& l : lanes) {
    iahrl_msgs::msg::Lane lane;
    lane.id(l.id);
    lane.edge_id(l.edge);
    lane.internal(l.internal);
    lane.width_m(l.width);
    lane.speed_limit_mps(l.speed_limit);
    for (std::size_t i = 0; i < l.centre.x.size(); ++i) {
      geometry_msgs::msg::Point p;
      p.x(l.centre.x[i]);
      p.y(l.centre.y[i]);
      lane.centerline().push_back(p);
    }
    lane.successors(l.successors);
    for (Turn t : l.turns) lane.successor_turns().push_back(static_cast<uint8_t>(t));
    map.lanes().push_back(std::move(lane));
  }
  return map;
}

}  // namespace iahrl::driving
