#include "route_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

namespace iahrl::route {

namespace ob = ompl::base;
namespace og = ompl::geometric;

const char* to_string(RouteStatus s) {
  switch (s) {
    case RouteStatus::kOk:
      return "ok";
    case RouteStatus::kNoSolution:
      return "no solution";
    case RouteStatus::kInvalidStart:
      return "invalid start";
    case RouteStatus::kInvalidGoal:
      return "invalid goal";
    case RouteStatus::kEmptyMap:
      return "empty map";
  }
  return "?";
}

std::string RoutePlannerConfig::validate() const {
  std::ostringstream o;
  if (planner != "rrt_connect" && planner != "rrt_star")
    o << "planner must be rrt_connect or rrt_star; ";
  if (!(turning_radius_m > 0)) o << "turning_radius_m must be > 0; ";
  if (!(range_m > 0)) o << "range_m must be > 0; ";
  if (max_iterations <= 0) o << "max_iterations must be > 0; ";
  if (!(time_limit_s > 0)) o << "time_limit_s must be > 0; ";
  if (attempts <= 0) o << "attempts must be > 0; ";
  if (!(heading_sigma_rad >= 0)) o << "heading_sigma_rad must be >= 0; ";
  if (!(lane_margin_m >= 0)) o << "lane_margin_m must be >= 0; ";
  if (!(spacing_m > 0)) o << "spacing_m must be > 0; ";
  if (smoothing_iterations < 0) o << "smoothing_iterations must be >= 0; ";
  if (!(smoothing_weight >= 0 && smoothing_weight <= 0.5))
    o << "smoothing_weight must be in [0, 0.5]; ";
  if (!(max_curvature_1pm > 0)) o << "max_curvature_1pm must be > 0; ";
  if (!(centering_weight >= 0 && centering_weight <= 1))
    o << "centering_weight must be in [0, 1]; ";
  o << vehicle.validate();
  std::string s = o.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

namespace {

bool point_inside(const std::vector<driving::LaneInfo>& lanes, const std::vector<int64_t>& corridor,
                  double margin, double x, double y) {
  for (int64_t li : corridor) {
    const driving::LaneInfo& l = lanes[static_cast<std::size_t>(li)];
    if (l.centre.empty()) continue;
    const driving::Projection p = driving::project(l.centre, x, y);
    if (p.distance <= l.width / 2 + margin) return true;
  }
  return false;
}

}  // namespace

bool footprint_inside(const std::vector<driving::LaneInfo>& lanes,
                      const std::vector<int64_t>& corridor, const driving::VehicleLimits& v,
                      double margin, const driving::Pose2& pose) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double front = v.length_m - v.rear_overhang_m, rear = -v.rear_overhang_m,
               half = v.width_m / 2;
  // corners, edge midpoints and the centre
  const double lx[] = {front,
                       front,
                       rear,
                       rear,
                       front,
                       rear,
                       (front + rear) / 2,
                       (front + rear) / 2,
                       (front + rear) / 2};
  const double ly[] = {half, -half, half, -half, 0, 0, half, -half, 0};
  for (int i = 0; i < 9; ++i) {
    if (!point_inside(lanes, corridor, margin, pose.x + c * lx[i] - s * ly[i],
                      pose.y + s * lx[i] + c * ly[i]))
      return false;
  }
  return true;
}

ReferenceLine spline_resample(const std::vector<double>& xs, const std::vector<double>& ys,
                              double spacing) {
  ReferenceLine out;
  // chord-length parameter, duplicates removed
  std::vector<double> t, x, y;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (!x.empty() && std::hypot(xs[i] - x.back(), ys[i] - y.back()) < 1e-6) continue;
    t.push_back(x.empty() ? 0.0 : t.back() + std::hypot(xs[i] - x.back(), ys[i] - y.back()));
    x.push_back(xs[i]);
    y.push_back(ys[i]);
  }
  const std::size_t n = x.size();
  if (n < 2) return out;
  // natural cubic spline second derivatives (tridiagonal solve), per coordinate
  auto second = [&](const std::vector<double>& v) {
    std::vector<double> m(n, 0.0);
    if (n < 3) return m;
    std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 0.0), d(n, 0.0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
      a[i] = h0 / 6;
      b[i] = (h0 + h1) / 3;
      c[i] = h1 / 6;
      d[i] = (v[i + 1] - v[i]) / h1 - (v[i] - v[i - 1]) / h0;
    }
    for (std::size_t i = 1; i < n; ++i) {
      const double w = a[i] / b[i - 1];
      b[i] -= w * c[i - 1];
      d[i] -= w * d[i - 1];
    }
    m[n - 1] = d[n - 1] / b[n - 1];
    for (std::size_t i = n - 1; i-- > 0;) m[i] = (d[i] - c[i] * m[i + 1]) / b[i];
    return m;
  };
  const std::vector<double> mx = second(x), my = second(y);
  auto eval = [&](const std::vector<double>& v, const std::vector<double>& m, std::size_t i,
                  double u, double& f, double& f1, double& f2) {
    const double h = t[i + 1] - t[i];
    const double A = (t[i + 1] - u) / h, B = (u - t[i]) / h;
    f = A * v[i] + B * v[i + 1] + ((A * A * A - A) * m[i] + (B * B * B - B) * m[i + 1]) * h * h / 6;
    f1 = (v[i + 1] - v[i]) / h + (-(3 * A * A - 1) * m[i] + (3 * B * B - 1) * m[i + 1]) * h / 6;
    f2 = A * m[i] + B * m[i + 1];
  };
  // sample densely in t, then pick points every `spacing` of true arc length
  const double total_t = t.back();
  const int dense = std::max(2, static_cast<int>(total_t / (spacing / 64)) + 1);
  std::size_t seg = 0;
  double s_acc = 0, next_s = 0, px = 0, py = 0;
  for (int k = 0; k < dense; ++k) {
    const double u = total_t * k / (dense - 1);
    while (seg + 2 < n && u > t[seg + 1]) ++seg;
    double fx, fx1, fx2, fy, fy1, fy2;
    eval(x, mx, seg, u, fx, fx1, fx2);
    eval(y, my, seg, u, fy, fy1, fy2);
    if (k > 0) s_acc += std::hypot(fx - px, fy - py);
    px = fx;
    py = fy;
    if (s_acc + 1e-9 >= next_s || k == dense - 1) {
      const double speed2 = fx1 * fx1 + fy1 * fy1;
      const double kappa = speed2 > 0 ? (fx1 * fy2 - fy1 * fx2) / std::pow(speed2, 1.5) : 0.0;
      out.s.push_back(s_acc);
      out.x.push_back(fx);
      out.y.push_back(fy);
      out.yaw.push_back(std::atan2(fy1, fx1));
      out.curvature.push_back(kappa);
      out.max_abs_curvature = std::max(out.max_abs_curvature, std::abs(kappa));
      next_s += spacing;
    }
  }
  return out;
}

ReferenceLine lane_reference(const std::vector<driving::LaneInfo>& lanes,
                             const std::vector<int64_t>& chain, double spacing_m) {
  std::vector<double> x, y;
  for (int64_t li : chain) {
    if (li < 0 || static_cast<std::size_t>(li) >= lanes.size()) return {};  // no such lane
    const auto& c = lanes[static_cast<std::size_t>(li)].centre;
    x.insert(x.end(), c.x.begin(), c.x.end());
    y.insert(y.end(), c.y.begin(), c.y.end());
  }
  // thin the lane's own points to ~2 m so the spline does not ring on SUMO's shape vertices
  std::vector<double> tx, ty;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!tx.empty() && i + 1 < x.size() && std::hypot(x[i] - tx.back(), y[i] - ty.back()) < 2.0)
      continue;
    tx.push_back(x[i]);
    ty.push_back(y[i]);
  }
  return spline_resample(tx, ty, spacing_m);
}

namespace {

// Samples states in the corridor: a random lane (by length), a random point on its centreline
// offset laterally within the lane, the heading of the lane there plus Gaussian noise.
class CorridorSampler : public ob::StateSampler {
 public:
  CorridorSampler(const ob::StateSpace* space, const RouteRequest& req, double sigma, uint64_t seed)
      : ob::StateSampler(space), req_(req), sigma_(sigma), rng_(seed) {
    double total = 0;
    for (int64_t li : req.corridor) {
      total += (*req.lanes)[static_cast<std::size_t>(li)].centre.length();
      cumulative_.push_back(total);
    }
  }
  void sampleUniform(ob::State* state) override {
    const double u = uniform() * cumulative_.back();
    const std::size_t k = static_cast<std::size_t>(
        std::lower_bound(cumulative_.begin(), cumulative_.end(), u) - cumulative_.begin());
    const driving::LaneInfo& lane =
        (*req_.lanes)[static_cast<std::size_t>(req_.corridor[std::min(k, cumulative_.size() - 1)])];
    double x, y, h;
    driving::point_at(lane.centre, uniform() * lane.centre.length(), x, y, h);
    const double d = (uniform() - 0.5) * lane.width * 0.5;
    auto* se2 = state->as<ob::SE2StateSpace::StateType>();
    se2->setX(x - std::sin(h) * d);
    se2->setY(y + std::cos(h) * d);
    se2->setYaw(driving::wrap_angle(h + sigma_ * gaussian()));
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const auto* n = near->as<ob::SE2StateSpace::StateType>();
    auto* se2 = state->as<ob::SE2StateSpace::StateType>();
    se2->setX(n->getX() + (2 * uniform() - 1) * distance);
    se2->setY(n->getY() + (2 * uniform() - 1) * distance);
    se2->setYaw(driving::wrap_angle(n->getYaw() + sigma_ * gaussian()));
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    const auto* n = mean->as<ob::SE2StateSpace::StateType>();
    auto* se2 = state->as<ob::SE2StateSpace::StateType>();
    se2->setX(n->getX() + std_dev * gaussian());
    se2->setY(n->getY() + std_dev * gaussian());
    se2->setYaw(driving::wrap_angle(n->getYaw() + sigma_ * gaussian()));
  }

 private:
  double uniform() { return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0); }
  double gaussian() {  // Box-Muller on our uniform draws (identical on every standard library)
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * driving::kPi * u2);
  }
  const RouteRequest& req_;
  double sigma_;
  std::mt19937_64 rng_;
  std::vector<double> cumulative_;
};

struct Dense {
  std::vector<double> x, y, yaw;
  bool reverses = false;
};

Dense densify(const og::PathGeometric& path, double step) {
  og::PathGeometric p(path);
  const double len = p.length();
  p.interpolate(std::max<unsigned>(2, static_cast<unsigned>(len / step) + 1));
  Dense d;
  for (std::size_t i = 0; i < p.getStateCount(); ++i) {
    const auto* s = p.getState(i)->as<ob::SE2StateSpace::StateType>();
    d.x.push_back(s->getX());
    d.y.push_back(s->getY());
    d.yaw.push_back(s->getYaw());
  }
  for (std::size_t i = 0; i + 1 < d.x.size(); ++i) {
    const double dx = d.x[i + 1] - d.x[i], dy = d.y[i + 1] - d.y[i];
    if (std::hypot(dx, dy) > 1e-6 && dx * std::cos(d.yaw[i]) + dy * std::sin(d.yaw[i]) < 0)
      d.reverses = true;
  }
  return d;
}

}  // namespace

RouteResult plan_route(const RouteRequest& req, const RoutePlannerConfig& cfg,
                       const std::atomic<bool>* cancel) {
  RouteResult r;
  const auto t0 = std::chrono::steady_clock::now();
  auto finish = [&](RouteStatus st, std::string msg) {
    r.status = st;
    r.message = std::move(msg);
    r.plan_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (!req.lanes || req.lanes->empty() || req.corridor.empty())
    return finish(RouteStatus::kEmptyMap, "the map or the route's lanes are empty");
  for (int64_t li : req.corridor)
    if (li < 0 || static_cast<std::size_t>(li) >= req.lanes->size())
      return finish(RouteStatus::kEmptyMap,
                    "route lane " + std::to_string(li) + " is not in the map");
  const auto& lanes = *req.lanes;
  if (!footprint_inside(lanes, req.corridor, cfg.vehicle, cfg.lane_margin_m, req.start))
    return finish(RouteStatus::kInvalidStart,
                  "the start pose's footprint is outside the route's lanes");
  if (!footprint_inside(lanes, req.corridor, cfg.vehicle, cfg.lane_margin_m, req.goal))
    return finish(RouteStatus::kInvalidGoal,
                  "the goal pose's footprint is outside the route's lanes");

  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(cfg.turning_radius_m);
  ob::RealVectorBounds bounds(2);
  double lo_x = 1e18, lo_y = 1e18, hi_x = -1e18, hi_y = -1e18;
  for (int64_t li : req.corridor) {
    const auto& c = lanes[static_cast<std::size_t>(li)].centre;
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      lo_x = std::min(lo_x, c.x[i]);
      hi_x = std::max(hi_x, c.x[i]);
      lo_y = std::min(lo_y, c.y[i]);
      hi_y = std::max(hi_y, c.y[i]);
    }
  }
  bounds.setLow(0, lo_x - 10);
  bounds.setHigh(0, hi_x + 10);
  bounds.setLow(1, lo_y - 10);
  bounds.setHigh(1, hi_y + 10);
  space->setBounds(bounds);

  std::string last_problem = "no path within " + std::to_string(cfg.max_iterations) + " samples";
  for (int64_t attempt = 0; attempt < cfg.attempts; ++attempt) {
    r.attempts_used = attempt + 1;
    const uint64_t seed = req.seed * 1000003ULL + static_cast<uint64_t>(attempt);
    og::SimpleSetup ss(space);
    space->setStateSamplerAllocator([&req, &cfg, seed](const ob::StateSpace* s) {
      return std::make_shared<CorridorSampler>(s, req, cfg.heading_sigma_rad, seed);
    });
    ss.setStateValidityChecker([&](const ob::State* st) {
      const auto* se2 = st->as<ob::SE2StateSpace::StateType>();
      return footprint_inside(lanes, req.corridor, cfg.vehicle, cfg.lane_margin_m,
                              {se2->getX(), se2->getY(), se2->getYaw()});
    });
    ss.getSpaceInformation()->setStateValidityCheckingResolution(0.3 / space->getMaximumExtent());
    ob::ScopedState<ob::SE2StateSpace> start(space), goal(space);
    start->setXY(req.start.x, req.start.y);
    start->setYaw(req.start.yaw);
    goal->setXY(req.goal.x, req.goal.y);
    goal->setYaw(req.goal.yaw);
    space->enforceBounds(start.get());  // OMPL's yaw range is [-pi, pi)
    space->enforceBounds(goal.get());
    ss.setStartAndGoalStates(start, goal, 0.5);
    if (cfg.planner == "rrt_star") {
      auto p = std::make_shared<og::RRTstar>(ss.getSpaceInformation());
      p->setRange(cfg.range_m);
      p->setNearestNeighbors<ompl::NearestNeighborsLinear>();
      ss.setPlanner(p);
    } else {
      auto p = std::make_shared<og::RRTConnect>(ss.getSpaceInformation());
      p->setRange(cfg.range_m);
      p->setNearestNeighbors<ompl::NearestNeighborsLinear>();
      ss.setPlanner(p);
    }
    ss.setup();
    int64_t iterations = 0;
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(cfg.time_limit_s);
    bool timed_out = false;
    // The validity checker runs on every sample: count samples through the termination check.
    const auto cancelled = [cancel] { return cancel && cancel->load(std::memory_order_relaxed); };
    ob::PlannerTerminationCondition ptc([&] {
      ++iterations;
      if (std::chrono::steady_clock::now() > deadline) timed_out = true;
      return iterations > cfg.max_iterations || timed_out || cancelled();
    });
    const ob::PlannerStatus status = ss.solve(ptc);
    r.iterations += iterations;
    if (cancelled()) return finish(RouteStatus::kNoSolution, "cancelled");
    if (timed_out) r.guard_fired = true;
    if (status != ob::PlannerStatus::EXACT_SOLUTION) {
      last_problem = timed_out
                         ? "no path within the " + std::to_string(cfg.time_limit_s) + " s guard"
                         : "no path within " + std::to_string(cfg.max_iterations) + " samples";
      continue;
    }
    const Dense d = densify(ss.getSolutionPath(), 0.25);
    // Reeds-Shepp connections may back up (cusps): keep only the points that advance along the
    // route (the corridor's centrelines in order), so the reference never reverses.
    std::vector<double> x, y;
    {
      std::vector<double> cx, cy;
      for (int64_t li : req.corridor) {
        const auto& c = lanes[static_cast<std::size_t>(li)].centre;
        cx.insert(cx.end(), c.x.begin(), c.x.end());
        cy.insert(cy.end(), c.y.begin(), c.y.end());
      }
      const driving::Polyline route_line = driving::Polyline::from_points(cx, cy);
      double last_s = -std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < d.x.size(); ++i) {
        const double st = driving::project(route_line, d.x[i], d.y[i]).s;
        if (i + 1 < d.x.size() && st < last_s + 0.2) continue;
        x.push_back(d.x[i]);
        y.push_back(d.y[i]);
        last_s = std::max(last_s, st);
      }
      if (d.reverses) r.cusps_removed = true;
    }
    // Smooth: pull each point toward its neighbours and its original place; keep the ends.
    // every ~1 m
    std::vector<double> ox, oy;
    for (std::size_t i = 0; i < x.size(); i += 2) {
      ox.push_back(x[i]);
      oy.push_back(y[i]);
    }
    if (std::hypot(ox.back() - x.back(), oy.back() - y.back()) > 1e-9) {
      ox.push_back(x.back());
      oy.push_back(y.back());
    }
    double weight = cfg.smoothing_weight;
    ReferenceLine line;
    bool valid = false;
    for (int pass = 0; pass < 5 && !valid; ++pass, weight /= 2) {
      std::vector<double> sx = ox, sy = oy;
      // targets: the planned point moved toward its lane's centreline (centering_weight)
      std::vector<double> tx = ox, ty = oy;
      for (std::size_t i = 0; i < ox.size(); ++i) {
        double best = std::numeric_limits<double>::infinity(), cx = ox[i], cy = oy[i];
        for (int64_t li : req.corridor) {
          const driving::Polyline& c = lanes[static_cast<std::size_t>(li)].centre;
          const driving::Projection p = driving::project(c, ox[i], oy[i]);
          if (p.distance < best && p.s >= 0 && p.s <= c.length()) {
            best = p.distance;
            double h;
            driving::point_at(c, p.s, cx, cy, h);
          }
        }
        tx[i] = ox[i] + cfg.centering_weight * (cx - ox[i]);
        ty[i] = oy[i] + cfg.centering_weight * (cy - oy[i]);
      }
      for (int64_t it = 0; it < cfg.smoothing_iterations; ++it) {
        for (std::size_t i = 2; i + 2 < sx.size(); ++i) {
          sx[i] += 0.05 * (tx[i] - sx[i]) + weight * (sx[i - 1] + sx[i + 1] - 2 * sx[i]);
          sy[i] += 0.05 * (ty[i] - sy[i]) + weight * (sy[i - 1] + sy[i + 1] - 2 * sy[i]);
        }
      }
      line = spline_resample(sx, sy, cfg.spacing_m);
      valid = !line.s.empty();
      for (std::size_t i = 0; valid && i < line.s.size(); ++i)
        valid = footprint_inside(lanes, req.corridor, cfg.vehicle, cfg.lane_margin_m,
                                 {line.x[i], line.y[i], line.yaw[i]});
    }
    if (!valid) {
      last_problem = "the smoothed path leaves the route's lanes";
      continue;
    }
    if (line.max_abs_curvature > cfg.max_curvature_1pm) {
      last_problem = "the smoothed path's curvature " + std::to_string(line.max_abs_curvature) +
                     " exceeds the limit";
      continue;
    }
    r.line = std::move(line);
    double sum = 0;
    for (std::size_t i = 0; i < r.line.s.size(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int64_t li : req.corridor)
        best = std::min(best, driving::project(lanes[static_cast<std::size_t>(li)].centre,
                                               r.line.x[i], r.line.y[i])
                                  .distance);
      r.max_lateral_deviation_m = std::max(r.max_lateral_deviation_m, best);
      sum += best;
    }
    r.mean_lateral_deviation_m = sum / static_cast<double>(r.line.s.size());
    std::ostringstream o;
    o << r.line.s.back() << " m, max curvature " << r.line.max_abs_curvature
      << " 1/m, lateral deviation max " << r.max_lateral_deviation_m << " m / mean "
      << r.mean_lateral_deviation_m << " m";
    return finish(RouteStatus::kOk, o.str());
  }
  return finish(RouteStatus::kNoSolution,
                last_problem + " (" + std::to_string(cfg.attempts) + " attempts)");
}

RoutePlanner::RoutePlanner(RoutePlannerConfig config) : cfg_(std::move(config)) {}

RoutePlanner::~RoutePlanner() { drop(); }

void RoutePlanner::drop() {
  if (!job_) return;
  job_->cancel = true;
  if (job_->thread.joinable()) job_->thread.join();
  job_.reset();
}

void RoutePlanner::prefetch(const RouteRequest& request) {
  drop();
  ++stats_.prefetches;
  job_ = std::make_unique<Job>();
  Job& j = *job_;
  if (request.lanes) j.lanes = *request.lanes;
  j.request = request;
  j.request.lanes = &j.lanes;
  j.thread = std::thread([&j, cfg = cfg_] {
    try {
      j.result = plan_route(j.request, cfg, &j.cancel);
    } catch (...) {
      j.error = std::current_exception();
    }
  });
}

RouteResult RoutePlanner::plan(const RouteRequest& request) {
  if (job_) {
    const RouteRequest& ahead = job_->request;
    const bool same = request.lanes && *request.lanes == job_->lanes &&
                      request.corridor == ahead.corridor && request.start == ahead.start &&
                      request.goal == ahead.goal && request.seed == ahead.seed;
    if (!same) {
      drop();
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      if (job_->thread.joinable()) job_->thread.join();
      const std::unique_ptr<Job> j = std::move(job_);
      if (j->error) std::rethrow_exception(j->error);
      // A plan the wall-time guard cut short depends on timing: planned here, as without one.
      if (!j->result.guard_fired) {
        ++stats_.hits;
        RouteResult r = std::move(j->result);
        r.planned_ahead = true;
        r.waited_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return r;
      }
    }
    ++stats_.misses;
  }
  return plan_route(request, cfg_);
}

RouteRequest task_request(const std::vector<driving::LaneInfo>& lanes,
                          const std::vector<int64_t>& route_lanes, int64_t target_lane,
                          driving::Pose2 start, driving::Pose2 goal, uint64_t seed) {
  RouteRequest req;
  req.lanes = &lanes;
  const bool lane_change = target_lane >= 0;
  req.corridor =
      lane_change && !route_lanes.empty() ? std::vector<int64_t>{route_lanes.front()} : route_lanes;
  req.start = start;
  req.goal = goal;
  req.seed = seed;
  for (int64_t li : req.corridor) {
    if (li < 0 || static_cast<std::size_t>(li) >= lanes.size()) {
      req.corridor.clear();
      break;
    }
  }
  if (lane_change && !req.corridor.empty()) {
    const auto& lane = lanes[static_cast<std::size_t>(req.corridor.front())].centre;
    driving::point_at(lane, driving::project(lane, req.goal.x, req.goal.y).s, req.goal.x,
                      req.goal.y, req.goal.yaw);
  }
  return req;
}

ReferenceLine target_lane_line(const std::vector<driving::LaneInfo>& lanes, int64_t target_lane,
                               const driving::Pose2& start, const driving::Pose2& goal,
                               double spacing_m) {
  ReferenceLine target = lane_reference(lanes, {target_lane}, spacing_m);
  if (target.s.empty()) return target;
  const driving::Polyline tl = driving::Polyline::from_points(target.x, target.y);
  const double lo = driving::project(tl, start.x, start.y).s - 20;
  const double hi = driving::project(tl, goal.x, goal.y).s + 100;
  ReferenceLine cut;
  for (std::size_t i = 0; i < target.s.size(); ++i) {
    if (target.s[i] < lo || target.s[i] > hi) continue;
    cut.s.push_back(target.s[i] - std::max(0.0, lo));
    cut.x.push_back(target.x[i]);
    cut.y.push_back(target.y[i]);
    cut.yaw.push_back(target.yaw[i]);
    cut.curvature.push_back(target.curvature[i]);
    cut.max_abs_curvature = std::max(cut.max_abs_curvature, std::abs(target.curvature[i]));
  }
  return cut;
}

bool fit_capacity(ReferenceLine& line, std::size_t capacity, double& spacing_m) {
  if (line.s.size() <= capacity || capacity < 2) return false;
  spacing_m = line.s.back() / static_cast<double>(capacity - 1) * 1.0001;
  line = spline_resample(line.x, line.y, spacing_m);
  return true;
}

}  // namespace iahrl::route
