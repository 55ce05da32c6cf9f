#pragma once
// Reference-path generation, without DDS: OMPL (Reeds-Shepp space, RRTConnect or RRT*) plans
// the ego's footprint from the start pose to the goal inside the drivable area of the route's
// lanes; the path is then smoothed and fitted with a cubic spline (curvature-continuous) and
// resampled by arc length.
//
// Determinism: OMPL's process-wide RNG is not used. States come from our own sampler seeded per
// request (points in the corridor's lanes, headings near the lane direction), nearest neighbours
// are searched linearly, and the termination is an iteration budget, so a request and a seed
// give one path (a wall-time cap only guards against runaway cases and is reported).

#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "iahrl/driving/core.hpp"

namespace iahrl::route {

enum class RouteStatus : uint8_t {
  kOk = 0,
  kNoSolution = 1,
  kInvalidStart = 2,
  kInvalidGoal = 3,
  kEmptyMap = 4
};
const char* to_string(RouteStatus s);

struct RoutePlannerConfig {
  std::string planner = "rrt_connect";  // rrt_connect | rrt_star
  double turning_radius_m = 4.0;        // Reeds-Shepp steering radius
  double range_m = 8.0;                 // the planner's extension step
  int64_t max_iterations = 20000;       // samples per attempt (the deterministic budget)
  double time_limit_s = 2.0;            // wall-time guard per attempt
  int64_t attempts = 4;                 // re-plans (next sub-seed) when a path is unusable
  double heading_sigma_rad = 0.1;       // sampled headings: lane direction + N(0, sigma)
  double lane_margin_m = 0.3;           // the footprint may exceed a lane edge by this much
  double spacing_m = 0.5;               // resampling step of the reference
  int64_t smoothing_iterations = 300;
  double smoothing_weight = 0.3;    // neighbour pull per iteration (data pull 0.05)
  double centering_weight = 0.8;    // 0: smooth the planned path as is; 1: toward the lane centre
  double max_curvature_1pm = 0.25;  // the vehicle's limit, tan(max steer) / wheelbase
  driving::VehicleLimits vehicle;   // footprint
  std::string validate() const;
};

struct RouteRequest {
  const std::vector<driving::LaneInfo>* lanes = nullptr;
  std::vector<int64_t> corridor;  // lane indices whose union is the drivable area
  driving::Pose2 start;           // rear axle
  driving::Pose2 goal;
  uint64_t seed = 0;
};

struct ReferenceLine {
  std::vector<double> s, x, y, yaw, curvature;
  double max_abs_curvature = 0;
};

struct RouteResult {
  RouteStatus status = RouteStatus::kNoSolution;
  std::string message;  // what went wrong, or a summary
  ReferenceLine line;
  double max_lateral_deviation_m = 0;  // from the corridor lanes' centrelines
  double mean_lateral_deviation_m = 0;
  int64_t attempts_used = 0;
  bool cusps_removed = false;  // the planned path backed up somewhere; those points were dropped
  int64_t iterations = 0;
  bool guard_fired = false;    // an attempt was stopped by the wall-time guard (time_limit_s)
  double plan_seconds = 0;     // the planning itself (on the prefetch thread when planned ahead)
  bool planned_ahead = false;  // handed over by RoutePlanner::plan from a prefetch
  double waited_seconds = 0;   // how long plan() waited for it (the part not hidden)
};

// `cancel` (another thread sets it) stops a plan in progress: kNoSolution, "cancelled".
RouteResult plan_route(const RouteRequest& request, const RoutePlannerConfig& config,
                       const std::atomic<bool>* cancel = nullptr);

// Plans with one configuration, and can plan one request ahead on a thread of its own (the next
// episode's route while this one runs). plan() hands the prefetched result over only when its
// request is exactly the prefetched one (equal lanes, corridor, poses and seed) and otherwise
// plans as plan_route does, so prefetching changes when the work is done, never the route a
// request gets. A prefetch that the wall-time guard (time_limit_s) cut short is planned again
// then: a thread competing for the cores must not change a route the guard would have spared.
class RoutePlanner {
 public:
  struct Stats {
    int64_t prefetches = 0;  // prefetch() calls
    int64_t hits = 0;        // plan() calls served by a prefetch
    int64_t misses = 0;      // plan() calls that found a prefetch for another request
  };

  explicit RoutePlanner(RoutePlannerConfig config);
  ~RoutePlanner();  // cancels a prefetch in progress and joins it
  RoutePlanner(const RoutePlanner&) = delete;
  RoutePlanner& operator=(const RoutePlanner&) = delete;

  const RoutePlannerConfig& config() const { return cfg_; }
  RouteResult plan(const RouteRequest& request);
  // Starts planning `request` (its lanes are copied) and drops an earlier prefetch.
  void prefetch(const RouteRequest& request);
  const Stats& stats() const { return stats_; }

 private:
  struct Job {
    std::vector<driving::LaneInfo> lanes;
    RouteRequest request;  // .lanes points at `lanes`
    std::atomic<bool> cancel{false};
    RouteResult result;
    std::exception_ptr error;
    std::thread thread;
  };
  void drop();

  RoutePlannerConfig cfg_;
  std::unique_ptr<Job> job_;
  Stats stats_;
};

// The request of a task: the corridor is the route's lanes; for a lane change (target_lane >= 0)
// it is the start lane alone and the goal moves to the goal's station on it (the keep-lane
// reference). A lane index out of range leaves the corridor empty (plan_route: kEmptyMap).
RouteRequest task_request(const std::vector<driving::LaneInfo>& lanes,
                          const std::vector<int64_t>& route_lanes, int64_t target_lane,
                          driving::Pose2 start, driving::Pose2 goal, uint64_t seed);

// The lane change's target lane as a reference, cut to the stretch an episode can use: from 20 m
// behind the start to 100 m past the goal. Empty when the lane has no centreline.
ReferenceLine target_lane_line(const std::vector<driving::LaneInfo>& lanes, int64_t target_lane,
                               const driving::Pose2& start, const driving::Pose2& goal,
                               double spacing_m);

// A line of more than `capacity` points resampled coarser so that it fits; `spacing_m` becomes
// the spacing used. Returns whether it was resampled.
bool fit_capacity(ReferenceLine& line, std::size_t capacity, double& spacing_m);

// A lane centreline (or a chain of them) as a reference: spline-fitted, resampled.
ReferenceLine lane_reference(const std::vector<driving::LaneInfo>& lanes,
                             const std::vector<int64_t>& chain, double spacing_m);

// Natural cubic spline through (x, y) parameterised by chord length, sampled every `spacing`.
ReferenceLine spline_resample(const std::vector<double>& x, const std::vector<double>& y,
                              double spacing);

// Whether the footprint of a vehicle whose rear axle is at `pose` lies in the corridor.
bool footprint_inside(const std::vector<driving::LaneInfo>& lanes,
                      const std::vector<int64_t>& corridor, const driving::VehicleLimits& vehicle,
                      double margin, const driving::Pose2& pose);

}  // namespace iahrl::route
