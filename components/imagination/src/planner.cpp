#include "planner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>
#include <variant>

namespace iahrl::imagination {

const char* to_string(Action a) {
  switch (a) {
    case Action::kGo:
      return "go";
    case Action::kYield:
      return "yield";
    case Action::kChangeLane:
      return "change_lane";
    case Action::kKeepFast:
      return "keep_lane_fast";
    case Action::kKeepSlow:
      return "keep_lane_slow";
  }
  return "?";
}

Action action_of(uint32_t index, uint32_t action_count) {
  if (action_count == 3)
    return index == 0 ? Action::kChangeLane : index == 1 ? Action::kKeepFast : Action::kKeepSlow;
  return index == 0 ? Action::kGo : Action::kYield;
}

std::string PlannerConfig::validate() const {
  std::ostringstream o;
  if (!(k_j >= 0 && k_t >= 0 && k_p >= 0 && k_lat >= 0 && k_lon >= 0))
    o << "cost weights must be >= 0; ";
  if (!(t_min_s > 0 && t_max_s >= t_min_s && t_step_s > 0))
    o << "need 0 < t_min_s <= t_max_s and t_step_s > 0; ";
  if (d_samples < 0 || !(d_step_m > 0)) o << "d_samples >= 0 and d_step_m > 0; ";
  if (!(v_step_mps > 0)) o << "v_step_mps must be > 0; ";
  if (s_samples < 0 || !(s_step_m > 0)) o << "s_samples >= 0 and s_step_m > 0; ";
  if (stop_samples < 0 || !(stop_step_m > 0)) o << "stop_samples >= 0 and stop_step_m > 0; ";
  if (!(speed_split_mps > 0)) o << "speed_split_mps must be > 0; ";
  if (!(d0_m >= 0 && tau_s >= 0)) o << "d0_m and tau_s must be >= 0; ";
  if (!(max_speed_mps > speed_split_mps && max_accel_mps2 > 0 && max_decel_mps2 > 0 &&
        max_curvature_1pm > 0))
    o << "limits must be positive (max speed above the split); ";
  if (!(collision_margin_m >= 0)) o << "collision_margin_m must be >= 0; ";
  if (!(collision_margin_growth_mps >= 0)) o << "collision_margin_growth_mps must be >= 0; ";
  if (!(stitch_distance_m >= 0 && stitch_speed_mps >= 0)) o << "stitch tolerances must be >= 0; ";
  if (!(dt_s > 0 && horizon_s >= 5.0 && horizon_s / dt_s <= 79.0 + 1e-9))
    o << "the full-rate trajectory needs horizon_s >= 5 and at most 80 points; ";
  if (imagined_points < 1 || imagined_points > 32 || !(imagined_dt_s > 0))
    o << "imagined_points in [1, 32]; ";
  if (obstacle_points < 0 || obstacle_points > 32) o << "obstacle_points in [0, 32] (0: all); ";
  o << vehicle.validate();
  std::string s = o.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

const char* to_string(PlannerConfig::Fallback f) {
  return f == PlannerConfig::Fallback::kLongestSafe ? "longest_safe" : "stop";
}

bool fallback_of(const std::string& name, PlannerConfig::Fallback& out) {
  for (auto f : {PlannerConfig::Fallback::kStop, PlannerConfig::Fallback::kLongestSafe})
    if (name == to_string(f)) {
      out = f;
      return true;
    }
  return false;
}

BehaviourPlanner::BehaviourPlanner(const PlannerConfig& config) : cfg_(config) {}

namespace {

struct Lon {
  // quintic to a position (stop, follow) or quartic to a speed (velocity keeping)
  std::variant<QuinticPolynomial, QuarticPolynomial> p;
  double cost_term;  // k_p * (s1 - s_target)^2 or k_p * (v1 - v_target)^2
  double s(double t) const {
    return std::visit([t](const auto& q) { return q.x(t); }, p);
  }
  double v(double t) const {
    return std::visit([t](const auto& q) { return q.v(t); }, p);
  }
  double a(double t) const {
    return std::visit([t](const auto& q) { return q.a(t); }, p);
  }
  double jerk2() const {
    return std::visit([](const auto& q) { return q.jerk_integral(); }, p);
  }
};

struct Candidate {
  std::size_t lat, lon;
  double cost;
};

// The predicted footprint of every obstacle at every sample time (interpolated, extrapolated at
// constant velocity past the prediction).
struct ObstacleTrack {
  std::vector<driving::Box> boxes;
  std::vector<driving::BoxCorners> corners;  // of each box, for the overlap tests
  double radius = 0;
};

// The points of a prediction the checks read: all, or the first `limit` (> 0).
std::size_t points_used(const Obstacle& o, int64_t limit) {
  const std::size_t n = std::min({o.x.size(), o.y.size(), o.yaw.size()});
  return limit > 0 ? std::min(n, static_cast<std::size_t>(limit)) : n;
}

std::vector<ObstacleTrack> tracks(const std::vector<Obstacle>& obs, std::size_t samples, double dt,
                                  int64_t limit) {
  std::vector<ObstacleTrack> out;
  for (const Obstacle& o : obs) {
    const std::size_t n = points_used(o, limit);
    if (n == 0) continue;
    ObstacleTrack tr;
    tr.radius = 0.5 * std::hypot(o.length, o.width);
    tr.boxes.reserve(samples);
    tr.corners.reserve(samples);
    for (std::size_t k = 0; k < samples; ++k) {
      const double t = dt * static_cast<double>(k);
      const double u = o.dt_s > 0 ? t / o.dt_s : 0.0;
      std::size_t i = std::min(static_cast<std::size_t>(u), n >= 2 ? n - 2 : 0);
      double x, y, yaw;
      if (n == 1) {
        x = o.x[0];
        y = o.y[0];
        yaw = o.yaw[0];
      } else {
        const double f = u - static_cast<double>(i);  // > 1 past the end: extrapolation
        x = o.x[i] + f * (o.x[i + 1] - o.x[i]);
        y = o.y[i] + f * (o.y[i + 1] - o.y[i]);
        yaw = f <= 1 ? o.yaw[i] +
                           std::clamp(f, 0.0, 1.0) * driving::wrap_angle(o.yaw[i + 1] - o.yaw[i])
                     : o.yaw[i + 1];
      }
      tr.boxes.push_back({x, y, yaw, o.length, o.width});
      tr.corners.push_back(driving::corners_of(tr.boxes.back()));
    }
    out.push_back(std::move(tr));
  }
  return out;
}

// The tracks of the last predictions this thread planned against: the n behaviours of a cycle
// share them (same predictions, bit for bit, and the same sampling: the same tracks).
bool same_obstacles(const std::vector<Obstacle>& a, const std::vector<Obstacle>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Obstacle &p = a[i], &q = b[i];
    const auto same = [](const std::vector<double>& u, const std::vector<double>& v) {
      return u.size() == v.size() &&
             (u.empty() || std::memcmp(u.data(), v.data(), u.size() * sizeof(double)) == 0);
    };
    if (std::memcmp(&p.dt_s, &q.dt_s, sizeof(double)) != 0 ||
        std::memcmp(&p.length, &q.length, sizeof(double)) != 0 ||
        std::memcmp(&p.width, &q.width, sizeof(double)) != 0 || !same(p.x, q.x) ||
        !same(p.y, q.y) || !same(p.yaw, q.yaw))
      return false;
  }
  return true;
}

const std::vector<ObstacleTrack>& cached_tracks(const std::vector<Obstacle>& obs,
                                                std::size_t samples, double dt, int64_t limit) {
  struct Cache {
    bool valid = false;
    std::vector<Obstacle> obstacles;
    std::size_t samples = 0;
    double dt = 0;
    int64_t limit = 0;
    std::vector<ObstacleTrack> tracks;
  };
  thread_local Cache cache;
  if (!cache.valid || cache.samples != samples ||
      std::memcmp(&cache.dt, &dt, sizeof(double)) != 0 || cache.limit != limit ||
      !same_obstacles(cache.obstacles, obs)) {
    cache.tracks = tracks(obs, samples, dt, limit);
    cache.obstacles = obs;
    cache.samples = samples;
    cache.dt = dt;
    cache.limit = limit;
    cache.valid = true;
  }
  return cache.tracks;
}

// Bit for bit: the same start gives the same plan.
bool same_state(const FrenetState& a, const FrenetState& b) {
  return std::memcmp(&a, &b, sizeof(FrenetState)) == 0;
}

// Per-polynomial samples of one cycle: [polynomial * samples + sample], computed on first use.
enum : uint8_t { kUnknown, kValid, kInvalid };
struct Table {
  std::vector<double> x, v, a;
  std::vector<uint8_t> have;
  void reset(std::size_t n) {
    if (x.size() < n) {
      x.resize(n);
      v.resize(n);
      a.resize(n);
    }
    have.assign(n, 0);
  }
};
struct Scratch {
  Table lat_tab, lon_tab;
  std::vector<RefPoint> lon_ref;
  std::vector<uint8_t> have_ref, lon_state;
};
// One scratch per thread and nesting depth (a blocked lane change plans the hold inside plan).
class ScratchLease {
 public:
  ScratchLease() : scratch(acquire()) {}
  ~ScratchLease() { --depth(); }
  ScratchLease(const ScratchLease&) = delete;
  ScratchLease& operator=(const ScratchLease&) = delete;
  Scratch& scratch;

 private:
  static std::size_t& depth() {
    thread_local std::size_t d = 0;
    return d;
  }
  static Scratch& acquire() {
    thread_local std::vector<std::unique_ptr<Scratch>> pool;
    std::size_t& d = depth();
    if (pool.size() <= d) pool.push_back(std::make_unique<Scratch>());
    return *pool[d++];
  }
};

}  // namespace

Behaviour BehaviourPlanner::plan(Action action, const PlanInput& in) const {
  const PlannerConfig& c = cfg_;
  const FrenetFrame& frame = *in.frame;
  FrenetState f0 = frame.to_frenet(in.ego);
  bool stitched = false;
  if (in.previous && in.previous->frenet.size() > 1 && in.previous->x.size() > 1) {
    const Behaviour& p = *in.previous;
    if (std::hypot(p.x[1] - in.ego.x, p.y[1] - in.ego.y) <= c.stitch_distance_m &&
        std::abs(p.speed[1] - in.ego.speed) <= c.stitch_speed_mps) {
      f0 = p.frenet[1];
      stitched = true;
    }
  }
  const auto samples = static_cast<std::size_t>(std::llround(c.horizon_s / c.dt_s)) + 1;
  const std::vector<ObstacleTrack>& obstacles =
      cached_tracks(in.obstacles, samples, c.dt_s, c.obstacle_points);

  // Lateral target: the target lane for a lane change; otherwise the lane the ego is in (the
  // route's, or on the lane change task the target lane once the ego is nearer its centre, so
  // keeping the lane after crossing over finishes the change instead of undoing it).
  const double d_keep = std::abs(f0.d - in.target_d_m) < std::abs(f0.d) ? in.target_d_m : 0.0;
  const double d_target = action == Action::kChangeLane ? in.target_d_m : d_keep;

  // The lead vehicle: the nearest predicted vehicle ahead within the lane (|d| < 2 m) now.
  std::optional<double> lead_s, lead_v;
  for (const Obstacle& o : in.obstacles) {
    if (points_used(o, c.obstacle_points) < 2) continue;
    const double s = frame.project(o.x[0], o.y[0]);
    const RefPoint r = frame.at(s);
    const double d = -(o.x[0] - r.x) * std::sin(r.yaw) + (o.y[0] - r.y) * std::cos(r.yaw);
    if (s <= f0.s || std::abs(d - d_target) > 2.0) continue;
    if (!lead_s || s < *lead_s) {
      lead_s = s;
      const double s1 = frame.project(o.x[1], o.y[1]);
      lead_v = std::max(0.0, (s1 - s) / o.dt_s);
    }
  }

  const bool fast =
      action == Action::kGo || action == Action::kChangeLane || action == Action::kKeepFast;
  std::vector<double> durations;
  for (double T = c.t_min_s; T <= c.t_max_s + 1e-9; T += c.t_step_s) durations.push_back(T);

  // Lateral and longitudinal candidates per duration; all pairs of one duration are candidates.
  std::vector<QuinticPolynomial> lats;
  std::vector<double> lat_cost;
  std::vector<std::size_t> lat_T;
  std::vector<Lon> lons;
  std::vector<std::size_t> lon_T;
  for (std::size_t ti = 0; ti < durations.size(); ++ti) {
    const double T = durations[ti];
    for (int64_t k = -c.d_samples; k <= c.d_samples; ++k) {
      const double d1 = d_target + static_cast<double>(k) * c.d_step_m;
      QuinticPolynomial q(f0.d, f0.d_d, f0.d_dd, d1, 0, 0, T);
      lats.push_back(q);
      lat_cost.push_back(c.k_j * q.jerk_integral() + c.k_t * T +
                         c.k_p * (d1 - d_target) * (d1 - d_target));
      lat_T.push_back(ti);
    }
    // velocity keeping in the action's speed band
    const double v_hi =
        fast ? std::max(in.target_speed_mps, c.speed_split_mps + c.v_step_mps) : c.speed_split_mps;
    const double v_lo = fast ? c.speed_split_mps + 1e-6 : 0.0;
    const double v_goal = fast ? in.target_speed_mps : 0.0;
    // Before the stop line the slow behaviour stops at it; past it (or without one) it keeps a
    // speed below the split.
    const bool stop_line = !fast && in.s_stop >= 0 && f0.s < in.s_stop - c.stop_margin_m;
    std::vector<double> speeds;
    const double step =
        fast ? c.v_step_mps : c.v_step_mps / 2;  // a finer grid in the narrow slow band
    for (double v1 = v_hi; v1 >= v_lo - 1e-9; v1 -= step) speeds.push_back(v1);
    if (!fast && speeds.back() > 1e-9) speeds.push_back(0.0);  // standing still is a slow speed
    if (stop_line) speeds.clear();
    for (double v1 : speeds) {
      lons.push_back({QuarticPolynomial(f0.s, f0.s_d, f0.s_dd, std::max(0.0, v1), 0, T),
                      c.k_p * (v1 - v_goal) * (v1 - v_goal)});
      lon_T.push_back(ti);
    }
    if (fast && lead_s) {  // following
      const double s_target = *lead_s + *lead_v * T - (c.d0_m + c.tau_s * *lead_v);
      for (int64_t k = 0; k <= c.s_samples; ++k) {
        const double s1 = s_target - static_cast<double>(k) * c.s_step_m;
        if (s1 <= f0.s) continue;
        lons.push_back({QuinticPolynomial(f0.s, f0.s_d, f0.s_dd, s1, *lead_v, 0, T),
                        c.k_p * (s1 - s_target) * (s1 - s_target)});
        lon_T.push_back(ti);
      }
    }
    if (stop_line) {  // stop before the conflict zone
      const double s_target = in.s_stop - c.stop_margin_m;
      for (int64_t k = 0; k <= c.stop_samples; ++k) {
        const double s1 = s_target - static_cast<double>(k) * c.stop_step_m;
        if (s1 <= f0.s) continue;
        lons.push_back({QuinticPolynomial(f0.s, f0.s_d, f0.s_dd, s1, 0, 0, T),
                        c.k_p * (s1 - s_target) * (s1 - s_target)});
        lon_T.push_back(ti);
      }
    }
  }
  std::vector<double> lon_cost(lons.size());
  for (std::size_t j = 0; j < lons.size(); ++j)
    lon_cost[j] = c.k_j * lons[j].jerk2() + c.k_t * durations[lon_T[j]] + lons[j].cost_term;
  std::vector<Candidate> cands;
  cands.reserve(lats.size() * lons.size() / std::max<std::size_t>(1, durations.size()));
  // The profiles of one duration are contiguous: pair them group by group.
  for (std::size_t i0 = 0, j0 = 0; i0 < lats.size();) {
    std::size_t i1 = i0, j1 = j0;
    while (i1 < lats.size() && lat_T[i1] == lat_T[i0]) ++i1;
    while (j0 < lons.size() && lon_T[j0] < lat_T[i0]) ++j0;
    j1 = j0;
    while (j1 < lons.size() && lon_T[j1] == lat_T[i0]) ++j1;
    for (std::size_t i = i0; i < i1; ++i)
      for (std::size_t j = j0; j < j1; ++j)
        cands.push_back({i, j, c.k_lat * lat_cost[i] + c.k_lon * lon_cost[j]});
    i0 = i1;
    j0 = j1;
  }
  // Cost order (a strict total order, so the order is unique), drawn lazily from a heap: a free
  // road takes the first one or two, and only a blocked behaviour pays for the full order.
  const auto later = [](const Candidate& a, const Candidate& b) {
    return a.cost != b.cost ? a.cost > b.cost : (a.lat != b.lat ? a.lat > b.lat : a.lon > b.lon);
  };
  std::make_heap(cands.begin(), cands.end(), later);

  Behaviour b;
  b.action = action;
  b.dt_s = c.dt_s;
  b.imagined_dt_s = c.imagined_dt_s;
  b.candidates_total = cands.size();
  const double centre_off = c.vehicle.length_m / 2 - c.vehicle.rear_overhang_m;
  // the margin at sample k, and its largest (the broad phase's)
  const auto margin = [&](std::size_t k) {
    return c.collision_margin_m + c.collision_margin_growth_mps * c.dt_s * static_cast<double>(k);
  };
  const double max_margin = margin(samples > 0 ? samples - 1 : 0);
  const double ego_radius =
      0.5 * std::hypot(c.vehicle.length_m + 2 * max_margin, c.vehicle.width_m + 2 * max_margin);
  std::vector<double> x(samples), y(samples), yaw(samples), v(samples), a(samples), kap(samples);
  std::vector<FrenetState> fr(samples);

  // Per-polynomial samples, computed per sample on first use (a pair only combines them; a
  // candidate rejected at its witness sample needs one), with the reference point of each
  // longitudinal sample. A longitudinal profile's limits (no reversing, acceleration) need all
  // its samples and are evaluated once, when a candidate first passes its witnesses.
  // The tables live in this thread's scratch (reused across cycles: no allocation, no page
  // faults per cycle); the have-flags are cleared, the values are written before they are read.
  ScratchLease lease;
  Scratch& w = lease.scratch;
  w.lat_tab.reset(lats.size() * samples);
  w.lon_tab.reset(lons.size() * samples);
  w.lon_ref.resize(lons.size() * samples);
  w.have_ref.assign(lons.size() * samples, 0);
  w.lon_state.assign(lons.size(), kUnknown);
  Table& lat_tab = w.lat_tab;
  Table& lon_tab = w.lon_tab;
  std::vector<RefPoint>& lon_ref = w.lon_ref;
  std::vector<uint8_t>& have_ref = w.have_ref;
  std::vector<uint8_t>& lon_state = w.lon_state;
  auto lat_at = [&](std::size_t i, std::size_t k) -> std::size_t {
    const std::size_t at = i * samples + k;
    if (!lat_tab.have[at]) {
      const QuinticPolynomial& q = lats[i];
      const double T = q.T();
      const double t = std::min(c.dt_s * static_cast<double>(k), T);
      const bool held = c.dt_s * static_cast<double>(k) > T;
      lat_tab.x[at] = q.x(t);
      lat_tab.v[at] = held ? 0.0 : q.v(t);
      lat_tab.a[at] = held ? 0.0 : q.a(t);
      lat_tab.have[at] = 1;
    }
    return at;
  };
  auto lon_at = [&](std::size_t j, std::size_t k) -> std::size_t {
    const std::size_t at = j * samples + k;
    if (!lon_tab.have[at]) {
      const Lon& q = lons[j];
      const double T = durations[lon_T[j]];
      const double t = c.dt_s * static_cast<double>(k);
      if (t <= T) {
        lon_tab.x[at] = q.s(t);
        lon_tab.v[at] = q.v(t);
        lon_tab.a[at] = q.a(t);
      } else {
        const double sT = q.s(T), vT = std::max(0.0, q.v(T));
        lon_tab.x[at] = sT + vT * (t - T);
        lon_tab.v[at] = vT;
        lon_tab.a[at] = 0.0;
      }
      lon_tab.have[at] = 1;
    }
    return at;
  };
  // A profile's longitudinal limits at its samples. Past its duration T a sample holds
  // max(0, v(T)) with no acceleration, within every limit, so only the samples up to T can fail.
  auto lon_valid = [&](std::size_t j) {
    if (lon_state[j] == kUnknown) {
      const Lon& q = lons[j];
      const double T = durations[lon_T[j]];
      bool ok = true;
      for (std::size_t k = 0; k < samples && ok; ++k) {
        const double t = c.dt_s * static_cast<double>(k);
        if (t > T) break;
        const double sd = q.v(t), sdd = q.a(t);
        ok = sd >= -0.05 && sdd <= c.max_accel_mps2 && sdd >= -c.max_decel_mps2;
      }
      lon_state[j] = ok ? kValid : kInvalid;
    }
    return lon_state[j] == kValid;
  };
  // The collision broad phase: an obstacle box can touch the inflated ego box only when their
  // centres are closer than the sum of their circumradii (compared squared: the slack of one
  // margin keeps the rounding of the comparison from ever mattering).
  std::vector<double> reach2(obstacles.size());
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    const double r = ego_radius + obstacles[o].radius + max_margin;
    reach2[o] = r * r;
  }
  auto ref_of = [&](std::size_t lo) -> const RefPoint& {
    if (!have_ref[lo]) {
      lon_ref[lo] = frame.at(lon_tab.x[lo]);
      have_ref[lo] = 1;
    }
    return lon_ref[lo];
  };
  // Whether the ego at cs, sample k, touches a prediction: its footprint inflated by the margin
  // on every side (conservative at the corners) against every predicted footprint at that time.
  auto touches = [&](const CartesianState& cs, std::size_t k) {
    const double cy = std::cos(cs.yaw), sy = std::sin(cs.yaw);
    const double m = margin(k);
    const driving::Box ego{cs.x + centre_off * cy, cs.y + centre_off * sy, cs.yaw,
                           c.vehicle.length_m + 2 * m, c.vehicle.width_m + 2 * m};
    bool have_corners = false;
    driving::BoxCorners ego_corners;
    for (std::size_t o = 0; o < obstacles.size(); ++o) {
      const driving::Box& ob = obstacles[o].boxes[k];
      const double dx = ob.cx - ego.cx, dy = ob.cy - ego.cy;
      if (dx * dx + dy * dy > reach2[o]) continue;
      if (!have_corners) {
        ego_corners = driving::corners_of(ego, cy, sy);
        have_corners = true;
      }
      if (driving::boxes_overlap(ego_corners, obstacles[o].corners[k])) return true;
    }
    return false;
  };
  // One sample of a pair: its state, and whether it keeps the limits and touches no prediction.
  auto sample_ok = [&](const Candidate& cand, std::size_t k, FrenetState& f, CartesianState& cs) {
    ++b.samples_tested;
    const std::size_t la = lat_at(cand.lat, k), lo = lon_at(cand.lon, k);
    f = {lon_tab.x[lo], lon_tab.v[lo], lon_tab.a[lo], lat_tab.x[la], lat_tab.v[la], lat_tab.a[la]};
    cs = FrenetFrame::to_cartesian(f, ref_of(lo));
    if (cs.speed > c.max_speed_mps || (cs.speed > 0.5 && std::abs(cs.kappa) > c.max_curvature_1pm))
      return false;
    return !touches(cs, k);
  };
  // Writes sample k of the behaviour into the output arrays.
  auto store = [&](std::size_t k, const FrenetState& f, const CartesianState& cs) {
    fr[k] = f;
    x[k] = cs.x;
    y[k] = cs.y;
    yaw[k] = cs.yaw;
    v[k] = cs.speed;
    a[k] = f.s_dd;
    kap[k] = cs.kappa;
  };
  // Witnesses: the samples at which the last rejected candidates failed. Candidates close in
  // cost are close in shape, so a blocked behaviour's candidates mostly fail where the previous
  // ones did; testing those samples first rejects them at one sample each. A failure there is a
  // real violation of this candidate, so the candidate chosen is the one the full scan chooses.
  // Most recent first; a sample that rejects again moves to the front.
  constexpr std::size_t kWitnesses = 2;
  std::array<std::size_t, kWitnesses> witness{};
  std::size_t witnesses = 0;
  auto remember = [&](std::size_t k) {
    std::size_t p = 0;
    while (p < witnesses && witness[p] != k) ++p;
    if (p == witnesses) {
      if (witnesses < kWitnesses) ++witnesses;
      p = witnesses - 1;
    }
    for (; p > 0; --p) witness[p] = witness[p - 1];
    witness[0] = k;
  };
  // Samples one pair into the output arrays, checking limits and collisions sample by sample;
  // false at the first violation. The longitudinal limits first (cached per profile), then with
  // fast rejection the witness samples, then every sample coarse to fine.
  auto check = [&](const Candidate& cand) {
    FrenetState f;
    CartesianState cs;
    if (!lon_valid(cand.lon)) return false;
    if (c.fast_rejection) {
      for (std::size_t w = 0; w < witnesses; ++w) {
        if (sample_ok(cand, witness[w], f, cs)) continue;
        remember(witness[w]);
        return false;
      }
    }
    // Coarse to fine: every fourth sample first (most rejected candidates fail there), then all.
    for (int pass = 0; pass < 2; ++pass) {
      const std::size_t stride = pass == 0 ? 4 : 1;
      for (std::size_t k = pass == 0 ? 3 : 0; k < samples; k += stride) {
        if (!sample_ok(cand, k, f, cs)) {
          if (c.fast_rejection) remember(k);
          return false;
        }
        store(k, f, cs);
      }
    }
    return true;
  };

  // The fallback safe the longest, over the emergency stop already in the output arrays: the
  // stop when it touches no prediction over the horizon; else the candidate within the
  // longitudinal limits whose first violation (limits or contact) comes latest, taken in cost
  // order so that a tie keeps the cheaper one, and the stop on a tie with it. Only the samples
  // before a candidate's first violation are tested: a candidate that fails at the latest first
  // violation found so far cannot come later, and is dropped at that one sample.
  auto longest_safe = [&]() {
    std::size_t latest = samples;
    for (std::size_t k = 0; k < samples; ++k) {
      ++b.samples_tested;
      CartesianState cs;
      cs.x = x[k];
      cs.y = y[k];
      cs.yaw = yaw[k];
      if (touches(cs, k)) {
        latest = k;
        break;
      }
    }
    if (latest == samples) return;  // the stop is safe
    std::sort(cands.begin(), cands.end(),
              [&](const Candidate& p, const Candidate& q) { return later(q, p); });
    const Candidate* chosen = nullptr;
    FrenetState f;
    CartesianState cs;
    for (const Candidate& cand : cands) {
      if (!lon_valid(cand.lon)) continue;
      if (!sample_ok(cand, latest, f, cs)) continue;  // its first violation is no later
      std::size_t k = 0;
      while (k < samples && (k == latest || sample_ok(cand, k, f, cs))) ++k;
      if (k <= latest) continue;
      latest = k;
      chosen = &cand;
      if (latest == samples) break;  // valid throughout: not reached (the search found none)
    }
    if (!chosen) return;
    for (std::size_t k = 0; k < samples; ++k) {
      const std::size_t la = lat_at(chosen->lat, k), lo = lon_at(chosen->lon, k);
      f = {lon_tab.x[lo], lon_tab.v[lo], lon_tab.a[lo],
           lat_tab.x[la], lat_tab.v[la], lat_tab.a[la]};
      store(k, f, FrenetFrame::to_cartesian(f, ref_of(lo)));
    }
  };

  // The first few from the heap. A behaviour still without a valid candidate then (with fast
  // rejection) drops, in any order, every remaining candidate that fails its profile's limits or
  // a witness sample (each a real violation), sorts only the rest (cheaper than popping them one
  // by one) and checks those in cost order: the first valid one is the first valid one of the
  // full order.
  constexpr std::size_t kPopped = 8;
  auto end = cands.end();
  for (std::size_t popped = 0; end != cands.begin() && popped < kPopped; ++popped, --end) {
    std::pop_heap(cands.begin(), end, later);
    ++b.candidates_checked;
    if (check(*(end - 1))) {
      b.feasible = true;
      b.cost = (end - 1)->cost;
      break;
    }
  }
  if (!b.feasible && end != cands.begin()) {
    auto live = end;
    if (c.fast_rejection) {
      live = std::partition(cands.begin(), end, [&](const Candidate& cand) {
        if (!lon_valid(cand.lon)) return false;
        FrenetState f;
        CartesianState cs;
        for (std::size_t w = 0; w < witnesses; ++w) {
          if (sample_ok(cand, witness[w], f, cs)) continue;
          remember(witness[w]);
          return false;
        }
        return true;
      });
    }
    std::sort(cands.begin(), live,
              [&](const Candidate& p, const Candidate& q) { return later(q, p); });
    const Candidate* chosen = nullptr;
    for (auto it = cands.begin(); it != live; ++it) {
      if (!check(*it)) continue;
      chosen = &*it;
      break;
    }
    if (chosen) {
      b.feasible = true;
      b.cost = chosen->cost;
      // visited in cost order: every remaining candidate up to the chosen one
      for (auto it = cands.begin(); it != end; ++it)
        if (!later(*it, *chosen)) ++b.candidates_checked;
    } else {
      b.candidates_checked += static_cast<uint64_t>(end - cands.begin());
    }
  }
  if (!b.feasible && action == Action::kChangeLane) {
    // No safe way into the target lane now: hold the current lane in the fast band instead of
    // braking in front of the traffic behind (seen with the emergency stop as the fallback: the
    // change infeasible from the first step, full braking to a stop in the lane, rear-ended after
    // 115 steps). Flagged infeasible with an infinite cost, so the high level and the logs can
    // tell.
    const Behaviour* kf = in.keep_fast;
    const bool reuse = c.fast_rejection && kf && kf->action == Action::kKeepFast &&
                       kf->stitched == stitched && same_state(kf->start, f0);
    Behaviour hold = reuse ? *kf : plan(Action::kKeepFast, in);
    if (reuse) hold.samples_tested = 0;  // no work done here for it
    hold.action = action;
    hold.feasible = false;
    hold.cost = std::numeric_limits<double>::infinity();
    hold.candidates_total += b.candidates_total;
    hold.candidates_checked += b.candidates_checked;
    hold.samples_tested += b.samples_tested;
    return hold;
  }
  if (!b.feasible) {  // emergency stop: full braking, holding the lateral offset
    b.cost = std::numeric_limits<double>::infinity();
    const double v0 = std::max(0.0, f0.s_d);
    const double t_stop = v0 / c.max_decel_mps2;
    for (std::size_t k = 0; k < samples; ++k) {
      const double t = c.dt_s * static_cast<double>(k), tt = std::min(t, t_stop);
      const FrenetState f{f0.s + v0 * tt - 0.5 * c.max_decel_mps2 * tt * tt,
                          std::max(0.0, v0 - c.max_decel_mps2 * tt),
                          t < t_stop ? -c.max_decel_mps2 : 0.0,
                          f0.d,
                          0.0,
                          0.0};
      const CartesianState cs = frame.to_cartesian(f);
      fr[k] = f;
      x[k] = cs.x;
      y[k] = cs.y;
      yaw[k] = cs.yaw;
      v[k] = cs.speed;
      a[k] = f.s_dd;
      kap[k] = 0.0;
    }
    if (c.fallback == PlannerConfig::Fallback::kLongestSafe) longest_safe();
  }
  b.frenet = std::move(fr);
  b.stitched = stitched;
  b.start = f0;
  b.x = std::move(x);
  b.y = std::move(y);
  b.yaw = std::move(yaw);
  b.speed = std::move(v);
  b.accel = std::move(a);
  b.curvature = std::move(kap);
  for (int64_t k = 0; k < c.imagined_points; ++k) {
    const double t = c.imagined_dt_s * static_cast<double>(k);
    const double u = t / c.dt_s;
    const std::size_t i = std::min(static_cast<std::size_t>(u), samples - 2);
    const double f = std::clamp(u - static_cast<double>(i), 0.0, 1.0);
    b.zeta_x.push_back(b.x[i] + f * (b.x[i + 1] - b.x[i]));
    b.zeta_y.push_back(b.y[i] + f * (b.y[i + 1] - b.y[i]));
    b.zeta_yaw.push_back(b.yaw[i] + f * driving::wrap_angle(b.yaw[i + 1] - b.yaw[i]));
    b.zeta_speed.push_back(b.speed[i] + f * (b.speed[i + 1] - b.speed[i]));
  }
  return b;
}

double stop_station(const FrenetFrame& frame, const std::vector<driving::LaneInfo>& lanes,
                    const std::vector<int64_t>& route_lanes) {
  for (int64_t li : route_lanes) {
    if (li < 0 || static_cast<std::size_t>(li) >= lanes.size()) continue;
    const auto& lane = lanes[static_cast<std::size_t>(li)];
    if (!lane.internal || lane.centre.x.empty()) continue;
    return frame.project(lane.centre.x.front(), lane.centre.y.front());
  }
  return -1;
}

double target_offset(const FrenetFrame& frame, const Reference& target, const CartesianState& ego) {
  const double s = frame.project(ego.x, ego.y);
  const RefPoint r = frame.at(s);
  double best = std::numeric_limits<double>::infinity(), d = 0;
  for (std::size_t i = 0; i < target.x.size(); ++i) {
    const double dist = std::hypot(target.x[i] - r.x, target.y[i] - r.y);
    if (dist < best) {
      best = dist;
      d = -(target.x[i] - r.x) * std::sin(r.yaw) + (target.y[i] - r.y) * std::cos(r.yaw);
    }
  }
  return d;
}

Behaviour standstill(const PlannerConfig& c, Action action, const CartesianState& ego) {
  Behaviour b;
  b.action = action;
  b.cost = std::numeric_limits<double>::infinity();
  const auto samples = static_cast<std::size_t>(std::llround(c.horizon_s / c.dt_s)) + 1;
  const double t_stop = ego.speed / c.max_decel_mps2;
  for (std::size_t k = 0; k < samples; ++k) {
    const double t = std::min(c.dt_s * static_cast<double>(k), t_stop);
    const double d = ego.speed * t - 0.5 * c.max_decel_mps2 * t * t;
    b.x.push_back(ego.x + d * std::cos(ego.yaw));
    b.y.push_back(ego.y + d * std::sin(ego.yaw));
    b.yaw.push_back(ego.yaw);
    b.speed.push_back(std::max(0.0, ego.speed - c.max_decel_mps2 * t));
    b.accel.push_back(t < t_stop ? -c.max_decel_mps2 : 0.0);
    b.curvature.push_back(0);
  }
  for (int64_t k = 0; k < c.imagined_points; ++k) {
    const auto i =
        std::min(samples - 1, static_cast<std::size_t>(std::llround(c.imagined_dt_s * k / c.dt_s)));
    b.zeta_x.push_back(b.x[i]);
    b.zeta_y.push_back(b.y[i]);
    b.zeta_yaw.push_back(b.yaw[i]);
    b.zeta_speed.push_back(b.speed[i]);
  }
  b.dt_s = c.dt_s;
  b.imagined_dt_s = c.imagined_dt_s;
  return b;
}

}  // namespace iahrl::imagination
