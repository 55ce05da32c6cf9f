#pragma once
// The driving core every component shares, with no DDS, SUMO or OMPL in it: angles, the ego's
// kinematic bicycle model, oriented boxes (overlap and gap), polylines (projection, points at an
// arc length) and the road map's lanes. Messages are converted in lane_map.hpp.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace iahrl::driving {

constexpr double kPi = 3.14159265358979323846;

// How an episode ended, with the values StepResult.REASON_* carries on the wire (the bridge
// asserts they agree). Named once here for the simulator's log, the metrics and their files.
enum class EndReason : uint8_t {
  kNone = 0,
  kSuccess = 1,
  kCollision = 2,
  kTimeout = 3,
  kOffRoute = 4,
  kAborted = 5  // set by the bridge: the episode was cut short (a peer stopped answering)
};
const char* to_string(EndReason r);  // "none", "success", ..., "aborted"
// A wire value (StepResult.reason) as the enum; std::invalid_argument for one outside it (the
// subscription checks refuse such a message before a component reads it).
EndReason end_reason_of(unsigned reason);

double wrap_angle(double a);  // to (-pi, pi]
// Navigational degrees (0 north, clockwise) <-> mathematical radians (0 east, counter-clockwise).
double nav_deg_to_yaw(double deg);
double yaw_to_nav_deg(double yaw);

// --- the ego vehicle ---------------------------------------------------------------------

struct VehicleLimits {
  double wheelbase_m = 2.7;
  double length_m = 4.5;
  double width_m = 1.8;
  double rear_overhang_m = 0.8;  // rear bumper to rear axle
  double max_steer_rad = 0.6;    // front-wheel angle
  double max_steer_rate_radps = 0.8;
  double max_accel_mps2 = 3.0;  // at full throttle
  double max_brake_mps2 = 6.0;  // at full brake
  double max_speed_mps = 16.7;
  std::string validate() const;  // empty when sane, else what is wrong
};

struct EgoKinematics {
  double x = 0;  // rear axle, map frame
  double y = 0;
  double yaw = 0;
  double speed = 0;
  double accel = 0;
  double steer = 0;
  double yaw_rate = 0;
};

struct Actuation {
  double throttle = 0;  // [0, 1]
  double brake = 0;     // [0, 1]
  double steering_rad = 0;
};

// Kinematic bicycle model about the rear axle: the steering angle follows the command at the
// limited rate, acceleration = throttle * max_accel - brake * max_brake, speed in
// [0, max_speed] (no reverse). Inputs outside their ranges are clamped.
class BicycleModel {
 public:
  explicit BicycleModel(const VehicleLimits& limits) : lim_(limits) {}
  const VehicleLimits& limits() const noexcept { return lim_; }
  EgoKinematics step(const EgoKinematics& s, const Actuation& u, double dt) const;
  // Centre of the footprint and of the front bumper, from the rear-axle state.
  double centre_offset() const noexcept { return lim_.length_m / 2 - lim_.rear_overhang_m; }
  double front_offset() const noexcept { return lim_.length_m - lim_.rear_overhang_m; }

 private:
  VehicleLimits lim_;
};

// --- geometry ----------------------------------------------------------------------------

struct Box {
  double cx = 0, cy = 0;  // centre
  double yaw = 0;
  double length = 0, width = 0;
  // corners counter-clockwise starting front-left
  void corners(double out_x[4], double out_y[4]) const;
};

bool boxes_overlap(const Box& a, const Box& b);  // separating axis test
// A box's corners and heading axis, computed once for many tests (the same arithmetic as
// Box::corners and boxes_overlap, so the results are identical).
struct BoxCorners {
  double x[4], y[4];
  double c, s;  // cos and sin of the heading
};
BoxCorners corners_of(const Box& b);
// Same as corners_of with the heading's cos and sin already known (c = cos(b.yaw), s = sin(b.yaw)).
BoxCorners corners_of(const Box& b, double c, double s);
bool boxes_overlap(const BoxCorners& a, const BoxCorners& b);
double box_gap(const Box& a, const Box& b);  // 0 when overlapping, else the shortest distance

struct Polyline {
  std::vector<double> x, y, s;  // s: cumulative arc length
  static Polyline from_points(const std::vector<double>& x, const std::vector<double>& y);
  double length() const { return s.empty() ? 0.0 : s.back(); }
  bool empty() const { return x.size() < 2; }
  bool operator==(const Polyline&) const = default;
};

struct Projection {
  double s = 0;         // arc length of the closest point
  double lateral = 0;   // signed: positive to the left of the direction of travel
  double distance = 0;  // |lateral| inside, distance to the end point beyond the ends
  double heading = 0;   // direction of the segment at the closest point
};
Projection project(const Polyline& line, double x, double y);
void point_at(const Polyline& line, double s, double& x, double& y, double& heading);

// --- the road map ---------------------------------------------------------------------

// How a connection to a successor lane turns, as the network names it (SUMO's link direction),
// with the values Lane.TURN_* carries on the wire (lane_map.cpp asserts they agree).
enum class Turn : uint8_t {
  kUnknown = 0,
  kStraight = 1,
  kLeft = 2,
  kPartLeft = 3,
  kRight = 4,
  kPartRight = 5,
  kTurnaround = 6
};

struct LaneInfo {
  std::string id;
  std::string edge;
  bool internal = false;
  double width = 0;
  double speed_limit = 0;
  Polyline centre;
  std::vector<int64_t> successors;
  std::vector<Turn> turns;  // one per successor, or empty when the map does not say
  bool operator==(const LaneInfo&) const = default;
};

// A vehicle's next lanes after the one it is on, in order (internal lanes included), -1 after the
// last one known (all -1: unknown). Its capacity is iahrl_msgs/ObjectState's MAX_NEXT_LANES (the
// sim bridge and the predictor assert it).
inline constexpr std::size_t kMaxNextLanes = 8;
using NextLanes = std::array<int64_t, kMaxNextLanes>;
constexpr NextLanes unknown_next_lanes() {
  NextLanes a{};
  a.fill(-1);
  return a;
}

// A vehicle's turn indicators, with the values ObjectState.TURN_SIGNAL_* carries on the wire (the
// bridge asserts they agree): a bit for each side, both for the hazard lights.
enum class TurnSignal : uint8_t { kNone = 0, kLeft = 1, kRight = 2, kBoth = 3 };

// Whether a driver showing `signal` may take a connection that turns `turn`: left (also partly
// left and a turnaround) for the left indicator, right or partly right for the right one, straight
// on without a signal or with the hazard lights (they say nothing about the turn).
constexpr bool signal_allows(TurnSignal signal, Turn turn) {
  switch (signal) {
    case TurnSignal::kLeft:
      return turn == Turn::kLeft || turn == Turn::kPartLeft || turn == Turn::kTurnaround;
    case TurnSignal::kRight:
      return turn == Turn::kRight || turn == Turn::kPartRight;
    default:
      return turn == Turn::kStraight;
  }
}

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
  bool operator==(const Pose2&) const = default;
};

}  // namespace iahrl::driving
