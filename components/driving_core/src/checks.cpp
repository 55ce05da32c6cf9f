#include "iahrl/driving/checks.hpp"

#include <cmath>
#include <initializer_list>

namespace iahrl::driving {

namespace msg = iahrl_msgs::msg;

namespace {

// The first of `values` that is not finite, by its name.
std::optional<std::string> finite(std::initializer_list<std::pair<const char*, double>> values) {
  for (const auto& [name, v] : values)
    if (!std::isfinite(v)) return std::string(name) + " is not finite";
  return std::nullopt;
}

template <class Array>
std::optional<std::string> finite_prefix(const char* name, const Array& a, uint64_t n) {
  for (uint64_t i = 0; i < n; ++i)
    if (!std::isfinite(a[i]))
      return std::string(name) + "[" + std::to_string(i) + "] is not finite";
  return std::nullopt;
}

std::optional<std::string> at(const char* what, uint64_t i, std::optional<std::string> p) {
  if (!p) return p;
  return std::string(what) + "[" + std::to_string(i) + "]: " + *p;
}

}  // namespace

std::optional<std::string> check(const msg::EgoState& m) {
  if (auto p = finite({{"x_m", m.x_m()},
                       {"y_m", m.y_m()},
                       {"yaw_rad", m.yaw_rad()},
                       {"speed_mps", m.speed_mps()},
                       {"accel_mps2", m.accel_mps2()},
                       {"yaw_rate_radps", m.yaw_rate_radps()},
                       {"steer_rad", m.steer_rad()},
                       {"length_m", m.length_m()},
                       {"width_m", m.width_m()},
                       {"wheelbase_m", m.wheelbase_m()}}))
    return p;
  if (m.length_m() < 0 || m.width_m() < 0 || m.wheelbase_m() < 0) return "a negative dimension";
  return std::nullopt;
}

std::optional<std::string> check(const msg::ObjectArray& m) {
  if (m.count() > msg::ObjectArray_Constants::CAPACITY)
    return "count " + std::to_string(m.count()) + " over capacity";
  for (uint64_t i = 0; i < m.count(); ++i) {
    const msg::ObjectState& o = m.objects()[i];
    if (auto p = at("objects", i,
                    finite({{"lane_s_m", o.lane_s_m()},
                            {"x_m", o.x_m()},
                            {"y_m", o.y_m()},
                            {"yaw_rad", o.yaw_rad()},
                            {"speed_mps", o.speed_mps()},
                            {"accel_mps2", o.accel_mps2()},
                            {"length_m", o.length_m()},
                            {"width_m", o.width_m()}})))
      return p;
    if (o.next_lane_count() > msg::ObjectState_Constants::MAX_NEXT_LANES)
      return "objects[" + std::to_string(i) + "]: next_lane_count over capacity";
    if (o.turn_signal() > msg::ObjectState_Constants::TURN_SIGNAL_BOTH)
      return "objects[" + std::to_string(i) + "]: turn_signal " + std::to_string(o.turn_signal()) +
             " is none of TURN_SIGNAL_*";
  }
  return std::nullopt;
}

std::optional<std::string> check(const msg::PredictedObjects& m) {
  if (m.count() > msg::PredictedObjects_Constants::CAPACITY)
    return "count " + std::to_string(m.count()) + " over capacity";
  for (uint64_t i = 0; i < m.count(); ++i) {
    const msg::PredictedTrajectory& t = m.objects()[i];
    const uint64_t n = t.point_count();
    if (n > msg::PredictedTrajectory_Constants::MAX_POINTS)
      return "objects[" + std::to_string(i) + "]: point_count over capacity";
    std::optional<std::string> p =
        finite({{"dt_s", t.dt_s()}, {"length_m", t.length_m()}, {"width_m", t.width_m()}});
    if (!p) p = finite_prefix("x_m", t.x_m(), n);
    if (!p) p = finite_prefix("y_m", t.y_m(), n);
    if (!p) p = finite_prefix("yaw_rad", t.yaw_rad(), n);
    if (!p) p = finite_prefix("speed_mps", t.speed_mps(), n);
    if (p) return at("objects", i, p);
  }
  return std::nullopt;
}

std::optional<std::string> check(const msg::Behavior& b) {
  const uint64_t n = b.point_count(), k = b.imagined_count();
  if (n > msg::Behavior_Constants::MAX_TRAJECTORY_POINTS) return "point_count over capacity";
  if (k > msg::Behavior_Constants::MAX_IMAGINED_POINTS) return "imagined_count over capacity";
  std::optional<std::string> p =
      finite({{"cost", b.cost()}, {"dt_s", b.dt_s()}, {"imagined_dt_s", b.imagined_dt_s()}});
  if (!p) p = finite_prefix("x_m", b.x_m(), n);
  if (!p) p = finite_prefix("y_m", b.y_m(), n);
  if (!p) p = finite_prefix("yaw_rad", b.yaw_rad(), n);
  if (!p) p = finite_prefix("speed_mps", b.speed_mps(), n);
  if (!p) p = finite_prefix("accel_mps2", b.accel_mps2(), n);
  if (!p) p = finite_prefix("curvature_1pm", b.curvature_1pm(), n);
  if (!p) p = finite_prefix("imagined_x_m", b.imagined_x_m(), k);
  if (!p) p = finite_prefix("imagined_y_m", b.imagined_y_m(), k);
  if (!p) p = finite_prefix("imagined_yaw_rad", b.imagined_yaw_rad(), k);
  if (!p) p = finite_prefix("imagined_speed_mps", b.imagined_speed_mps(), k);
  return p;
}

std::optional<std::string> check(const msg::Behaviors& m) {
  if (m.count() > msg::Behaviors_Constants::CAPACITY)
    return "count " + std::to_string(m.count()) + " over capacity";
  for (uint64_t i = 0; i < m.count(); ++i)
    if (auto p = at("items", i, check(m.items()[i]))) return p;
  return std::nullopt;
}

std::optional<std::string> check(const msg::StepResult& m) {
  if (auto p = finite({{"reward", m.reward()}, {"episode_return", m.episode_return()}})) return p;
  if (m.reason() > msg::StepResult_Constants::REASON_ABORTED) return "an unknown reason";
  return std::nullopt;
}

std::optional<std::string> check(const msg::ControlCommand& m) {
  return finite(
      {{"throttle", m.throttle()}, {"brake", m.brake()}, {"steering_rad", m.steering_rad()}});
}

std::optional<std::string> check(const msg::Decision& m) {
  if (auto p = check(m.behavior())) return "behavior: " + *p;
  return std::nullopt;
}

std::optional<std::string> check(const msg::ReferencePath& m) {
  const uint64_t n = m.point_count();
  if (n > msg::ReferencePath_Constants::CAPACITY) return "point_count over capacity";
  std::optional<std::string> p = finite({{"spacing_m", m.spacing_m()}});
  if (!p) p = finite_prefix("s_m", m.s_m(), n);
  if (!p) p = finite_prefix("x_m", m.x_m(), n);
  if (!p) p = finite_prefix("y_m", m.y_m(), n);
  if (!p) p = finite_prefix("yaw_rad", m.yaw_rad(), n);
  if (!p) p = finite_prefix("curvature_1pm", m.curvature_1pm(), n);
  return p;
}

std::optional<std::string> check(const msg::LaneMap& m) {
  const auto& lanes = m.lanes();
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    const msg::Lane& l = lanes[i];
    std::optional<std::string> p =
        finite({{"width_m", l.width_m()}, {"speed_limit_mps", l.speed_limit_mps()}});
    for (std::size_t k = 0; !p && k < l.centerline().size(); ++k) {
      const auto& q = l.centerline()[k];
      if (!std::isfinite(q.x()) || !std::isfinite(q.y()) || !std::isfinite(q.z()))
        p = "centerline[" + std::to_string(k) + "] is not finite";
    }
    for (std::size_t k = 0; !p && k < l.successors().size(); ++k) {
      const int64_t s = l.successors()[k];
      if (s < 0 || static_cast<uint64_t>(s) >= lanes.size())
        p = "successors[" + std::to_string(k) + "] = " + std::to_string(s) + " is no lane";
    }
    if (!p && !l.successor_turns().empty() && l.successor_turns().size() != l.successors().size())
      p = "successor_turns: " + std::to_string(l.successor_turns().size()) + " for " +
          std::to_string(l.successors().size()) + " successors";
    for (std::size_t k = 0; !p && k < l.successor_turns().size(); ++k)
      if (l.successor_turns()[k] > msg::Lane_Constants::TURN_TURNAROUND)
        p = "successor_turns[" + std::to_string(k) +
            "] = " + std::to_string(l.successor_turns()[k]) + " is none of TURN_*";
    if (p) return at("lanes", i, p);
  }
  return std::nullopt;
}

std::optional<std::string> check(const msg::TaskInfo& m) {
  const auto& a = m.start().position();
  const auto& b = m.goal().position();
  if (auto p = finite({{"target_speed_mps", m.target_speed_mps()},
                       {"goal_radius_m", m.goal_radius_m()},
                       {"start.x", a.x()},
                       {"start.y", a.y()},
                       {"goal.x", b.x()},
                       {"goal.y", b.y()},
                       {"start.orientation.z", m.start().orientation().z()},
                       {"start.orientation.w", m.start().orientation().w()},
                       {"goal.orientation.z", m.goal().orientation().z()},
                       {"goal.orientation.w", m.goal().orientation().w()}}))
    return p;
  if (m.action_count() > msg::Behaviors_Constants::CAPACITY)
    return "action_count " + std::to_string(m.action_count()) + " over capacity";
  for (std::size_t k = 0; k < m.route_lanes().size(); ++k)
    if (m.route_lanes()[k] < 0) return "route_lanes[" + std::to_string(k) + "] is negative";
  if (m.target_lane() < -1) return "target_lane below -1";
  return std::nullopt;
}

}  // namespace iahrl::driving
