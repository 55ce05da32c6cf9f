#include "iahrl/driving/lane_map.hpp"

#include <utility>

namespace iahrl::driving {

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
    map.lanes().push_back(std::move(lane));
  }
  return map;
}

}  // namespace iahrl::driving
