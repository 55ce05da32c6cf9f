#include "predictor.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <sstream>

namespace iahrl::perception {

std::string PredictorConfig::validate() const {
  std::ostringstream o;
  if (max_vehicles < 1 || max_vehicles > 16) o << "max_vehicles must be in [1, 16]; ";
  if (points < 1 || points > 32) o << "points must be in [1, 32]; ";
  if (!(dt_s > 0)) o << "dt_s must be > 0; ";
  if (!(noise_sigma_m >= 0)) o << "noise_sigma_m must be >= 0; ";
  if (!(range_m > 0)) o << "range_m must be > 0; ";
  if (!(accel_mps2 > 0)) o << "accel_mps2 must be > 0; ";
  if (!(decel_mps2 > 0)) o << "decel_mps2 must be > 0; ";
  // (0 would divide by zero in the safe speed of two vehicles at a standstill)
  if (!(headway_s > 0)) o << "headway_s must be > 0; ";
  if (!(min_gap_m >= 0)) o << "min_gap_m must be >= 0; ";
  std::string s = o.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

const char* to_string(PredictorConfig::Paths p) {
  switch (p) {
    case PredictorConfig::Paths::kLanes:
      return "lanes";
    case PredictorConfig::Paths::kRoutes:
      return "routes";
    case PredictorConfig::Paths::kSignals:
      return "signals";
  }
  return "?";
}

bool paths_of(const std::string& name, PredictorConfig::Paths& out) {
  for (auto p : {PredictorConfig::Paths::kLanes, PredictorConfig::Paths::kRoutes,
                 PredictorConfig::Paths::kSignals}) {
    if (name == to_string(p)) {
      out = p;
      return true;
    }
  }
  return false;
}

const char* to_string(PredictorConfig::Model m) {
  switch (m) {
    case PredictorConfig::Model::kConstantSpeed:
      return "constant_speed";
    case PredictorConfig::Model::kConstantAccel:
      return "constant_accel";
    case PredictorConfig::Model::kCarFollowing:
      return "car_following";
  }
  return "?";
}

bool model_of(const std::string& name, PredictorConfig::Model& out) {
  for (auto m : {PredictorConfig::Model::kConstantSpeed, PredictorConfig::Model::kConstantAccel,
                 PredictorConfig::Model::kCarFollowing}) {
    if (name == to_string(m)) {
      out = m;
      return true;
    }
  }
  return false;
}

Predictor::Predictor(const PredictorConfig& config) : cfg_(config) {}

std::string Predictor::set_noise_sigma(double sigma_m) {
  if (!(sigma_m >= 0)) return "noise_sigma_m must be >= 0";
  cfg_.noise_sigma_m = sigma_m;
  return "";
}

void Predictor::set_map(std::vector<driving::LaneInfo> lanes) {
  const bool same_network = lanes.size() == lanes_.size();
  lanes_ = std::move(lanes);
  // The same network again keeps the route (its lane indices), another drops it until the next
  // set_route(); set_route() clears the route before it reads its argument, so pass copies.
  if (same_network && !route_.empty())
    set_route(std::vector<int64_t>(route_), target_lane_);
  else
    set_route({});
}

namespace {

// Smallest distance between two lane centrelines (points of `a` every metre against `b`).
double centreline_distance(const driving::Polyline& a, const driving::Polyline& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  for (double s = 0; s <= a.length() + 1e-9; s += 1.0) {
    double x, y, h;
    driving::point_at(a, std::min(s, a.length()), x, y, h);
    const driving::Projection p = driving::project(b, x, y);
    const double inside =
        (p.s >= 0 && p.s <= b.length()) ? p.distance : std::numeric_limits<double>::infinity();
    best = std::min(best, inside);
  }
  return best;
}

}  // namespace

void Predictor::set_route(const std::vector<int64_t>& route_lanes, int64_t target_lane) {
  route_.clear();
  target_lane_ = target_lane;
  for (int64_t li : route_lanes)
    if (li >= 0 && static_cast<std::size_t>(li) < lanes_.size()) route_.push_back(li);
  const std::size_t n = lanes_.size();
  on_route_.assign(n, 0);
  near_.assign(n, 0);
  conflicting_.assign(n, 0);
  if (route_.empty()) return;
  for (int64_t li : route_) on_route_[static_cast<std::size_t>(li)] = 1;
  std::vector<int64_t> reference = route_;
  if (target_lane >= 0 && static_cast<std::size_t>(target_lane) < n)
    reference.push_back(target_lane);
  // lanes whose centreline comes close to a route lane's
  for (std::size_t i = 0; i < n; ++i) {
    if (on_route_[i]) continue;
    for (int64_t r : reference) {
      if (static_cast<std::size_t>(r) == i) {
        near_[i] = 1;
        break;
      }
      const auto& a = lanes_[i];
      const auto& b = lanes_[static_cast<std::size_t>(r)];
      if (centreline_distance(a.centre, b.centre) < (a.width + b.width) / 2 + 0.1) {
        near_[i] = 1;
        break;
      }
    }
  }
  // a lane conflicts if it, or a lane it leads to within three lanes, is near the route
  for (std::size_t i = 0; i < n; ++i) {
    if (on_route_[i]) continue;
    std::vector<int64_t> frontier{static_cast<int64_t>(i)};
    for (int depth = 0; depth <= 3 && !conflicting_[i] && !frontier.empty(); ++depth) {
      std::vector<int64_t> next;
      for (int64_t l : frontier) {
        if (near_[static_cast<std::size_t>(l)] ||
            (depth > 0 && on_route_[static_cast<std::size_t>(l)])) {
          conflicting_[i] = 1;
          break;
        }
        for (int64_t s : lanes_[static_cast<std::size_t>(l)].successors) next.push_back(s);
      }
      frontier = std::move(next);
    }
  }
  std::vector<double> x, y;
  for (int64_t li : route_) {
    const auto& c = lanes_[static_cast<std::size_t>(li)].centre;
    x.insert(x.end(), c.x.begin(), c.x.end());
    y.insert(y.end(), c.y.begin(), c.y.end());
  }
  route_line_ = driving::Polyline::from_points(x, y);
}

bool Predictor::relevant_lane(int64_t lane) const {
  return lane >= 0 && static_cast<std::size_t>(lane) < conflicting_.size() &&
         conflicting_[static_cast<std::size_t>(lane)];
}

bool Predictor::follows(int64_t from, int64_t to) const {
  if (from < 0 || to < 0 || static_cast<std::size_t>(from) >= lanes_.size() ||
      static_cast<std::size_t>(to) >= lanes_.size())
    return false;
  const auto& s = lanes_[static_cast<std::size_t>(from)].successors;
  return std::find(s.begin(), s.end(), to) != s.end();
}

int64_t Predictor::successor(int64_t lane, int side) const {
  const auto& l = lanes_[static_cast<std::size_t>(lane)];
  if (l.centre.empty()) return -1;
  const double end_heading = std::atan2(l.centre.y.back() - l.centre.y[l.centre.y.size() - 2],
                                        l.centre.x.back() - l.centre.x[l.centre.x.size() - 2]);
  int64_t best = -1;
  double best_score = 1e9;
  for (int64_t s : l.successors) {
    const auto& c = lanes_[static_cast<std::size_t>(s)].centre;
    if (c.empty()) continue;
    const double h = std::atan2(c.y.back() - c.y.front(), c.x.back() - c.x.front());
    const double turn = driving::wrap_angle(h - end_heading);         // positive: to the left
    if (side != 0 && std::abs(turn) > 0.75 * driving::kPi) continue;  // turning round
    const double score = side == 0 ? std::abs(turn) : -side * turn;
    if (score < best_score - 1e-12) {
      best_score = score;
      best = s;
    }
  }
  return best;
}

int64_t Predictor::signalled_successor(int64_t lane, driving::TurnSignal signal) const {
  using driving::TurnSignal;
  const auto& l = lanes_[static_cast<std::size_t>(lane)];
  const int side = signal == TurnSignal::kLeft ? 1 : signal == TurnSignal::kRight ? -1 : 0;
  if (l.turns.size() != l.successors.size()) return successor(lane, side);  // by the geometry
  int64_t first = -1;
  for (std::size_t i = 0; i < l.successors.size(); ++i) {
    if (!driving::signal_allows(signal, l.turns[i])) continue;
    const auto s = static_cast<std::size_t>(l.successors[i]);
    // Of several (a five-way's right and partly right turns), the indicator does not tell which:
    // the one that meets the ego's route, so that the vehicle stays in the imagination's checks.
    if (s < conflicting_.size() && (conflicting_[s] || on_route_[s])) return l.successors[i];
    if (first < 0) first = l.successors[i];
  }
  return first >= 0 ? first : successor(lane, side);  // none signalled: by the geometry
}

driving::NextLanes Predictor::signalled_lanes(const Vehicle& v) const {
  driving::NextLanes out = driving::unknown_next_lanes();
  if (v.lane_index < 0 || static_cast<std::size_t>(v.lane_index) >= lanes_.size()) return out;
  // The signal names the turn at the junction the vehicle's lane ends at (a normal lane's
  // successors all lie across one). Inside a junction it shows the choice already made there.
  const bool at_junction = !lanes_[static_cast<std::size_t>(v.lane_index)].internal;
  int64_t lane = v.lane_index;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const int64_t next =
        k == 0 && at_junction ? signalled_successor(lane, v.turn_signal) : successor(lane, 0);
    if (next < 0) break;
    out[k] = next;
    lane = next;
  }
  return out;
}

Vehicle Predictor::with_path(const Vehicle& v) const {
  if (cfg_.paths != PredictorConfig::Paths::kSignals) return v;
  Vehicle w = v;
  w.next_lanes = signalled_lanes(v);
  return w;
}

bool Predictor::relevant(const Vehicle& v) const {
  if (!following() || near_.size() != lanes_.size() || !follows(v.lane_index, v.next_lanes[0]))
    return relevant_lane(v.lane_index);
  // on a route lane: relevant when ahead of the ego (predict()), as without routes
  if (on_route_[static_cast<std::size_t>(v.lane_index)]) return false;
  auto close = [&](int64_t l, bool route_counts) {
    const auto i = static_cast<std::size_t>(l);
    return !on_route_[i] ? near_[i] != 0 : route_counts;
  };
  if (close(v.lane_index, false)) return true;
  int64_t previous = v.lane_index;
  for (std::size_t k = 0; k < 4 && follows(previous, v.next_lanes[k]); ++k) {
    if (close(v.next_lanes[k], true)) return true;
    previous = v.next_lanes[k];
  }
  return false;
}

Prediction Predictor::predict_one(const Vehicle& v) const { return predict_path(with_path(v)); }

double Predictor::Path::limit_at(double s) const {
  double limit = lane_limit.empty() ? 0.0 : lane_limit.front();
  for (std::size_t i = 0; i < lane_start.size() && lane_start[i] <= s; ++i) limit = lane_limit[i];
  return limit;
}

double Predictor::reach_m(const Vehicle& v) const {
  const double horizon = cfg_.dt_s * static_cast<double>(cfg_.points);
  switch (cfg_.model) {
    case PredictorConfig::Model::kCarFollowing:
      return (v.speed + cfg_.accel_mps2 * horizon) * horizon;
    case PredictorConfig::Model::kConstantAccel:
      return v.speed * horizon + std::max(0.0, v.accel) * horizon * horizon;
    case PredictorConfig::Model::kConstantSpeed:
      break;
  }
  return v.speed * horizon;
}

Predictor::Path Predictor::path_of(const Vehicle& v) const {
  // the centreline ahead: the vehicle's lane, then its next lanes or the straightest successors
  Path path;
  if (v.lane_index < 0 || static_cast<std::size_t>(v.lane_index) >= lanes_.size()) return path;
  std::vector<double> cx, cy;
  int64_t lane = v.lane_index;
  double covered = 0, start = 0;
  const double needed = reach_m(v) + 10;
  bool on_its_route = following();  // until a next lane is missing or not a successor
  for (int hops = 0; hops < 8 && lane >= 0; ++hops) {
    const auto& l = lanes_[static_cast<std::size_t>(lane)];
    cx.insert(cx.end(), l.centre.x.begin(), l.centre.x.end());
    cy.insert(cy.end(), l.centre.y.begin(), l.centre.y.end());
    path.lane_start.push_back(start);
    path.lane_limit.push_back(l.speed_limit);
    start += l.centre.length();
    if (hops == 0) path.s0 = std::max(0.0, driving::project(l.centre, v.x, v.y).s);
    covered += l.centre.length() - (hops == 0 ? path.s0 : 0.0);
    if (covered > needed || l.successors.empty() || l.centre.empty()) break;
    if (on_its_route && static_cast<std::size_t>(hops) < v.next_lanes.size() &&
        follows(lane, v.next_lanes[static_cast<std::size_t>(hops)])) {
      lane = v.next_lanes[static_cast<std::size_t>(hops)];
      continue;
    }
    on_its_route = false;
    lane = successor(lane, 0);
  }
  path.chain = driving::Polyline::from_points(cx, cy);
  return path;
}

void Predictor::constant_motion(const Vehicle& v, std::vector<double>& d,
                                std::vector<double>& speed) const {
  const auto k = static_cast<std::size_t>(cfg_.points);
  d.assign(k, 0.0);
  speed.assign(k, v.speed);
  for (std::size_t i = 0; i < k; ++i) {
    const double t = cfg_.dt_s * static_cast<double>(i);
    d[i] = v.speed * t;
    if (cfg_.model != PredictorConfig::Model::kConstantAccel) continue;
    if (v.accel < 0 && v.speed + v.accel * t < 0) {
      d[i] = v.speed * v.speed / (-2 * v.accel);  // stopped before t
      speed[i] = 0;
    } else {
      d[i] = v.speed * t + 0.5 * v.accel * t * t;
      speed[i] = v.speed + v.accel * t;
    }
  }
}

namespace {
constexpr double kCruiseAccel = 1.0;  // m/s^2: below it (either way) a vehicle is cruising
constexpr double kStandstill = 0.5;   // m/s
constexpr double kMinFactor = 0.0, kMaxFactor = 1.3;  // its speed against the road's
}  // namespace

void Predictor::follow(const Vehicle& v, const Path& path, const Leader* leader, int sub,
                       std::vector<double>& d, std::vector<double>& speed) const {
  const std::size_t n =
      (static_cast<std::size_t>(cfg_.points) - 1) * static_cast<std::size_t>(sub) + 1;
  const double h = cfg_.dt_s / sub;
  const double a = cfg_.accel_mps2, b = cfg_.decel_mps2, tau = cfg_.headway_s;
  // how much faster than the road it drives: kept through the limits ahead
  const double limit0 = path.limit_at(path.s0);
  // (a moving vehicle neither speeding up nor braking now drives at the speed it wants, below the
  // limit too; one that is, or one at a standstill, heads for the limit at least: what holds a
  // standing vehicle here is the vehicle ahead, which the safe speed below keeps)
  const bool cruising = std::abs(v.accel) < kCruiseAccel && v.speed >= kStandstill;
  const double factor =
      limit0 > 0 ? std::clamp(v.speed / limit0, cruising ? kMinFactor : 1.0, kMaxFactor) : 1.0;
  d.assign(n, 0.0);
  speed.assign(n, v.speed);
  double s = path.s0, u = v.speed;
  for (std::size_t i = 1; i < n; ++i) {
    // a lane without a limit (none in the map), or no map: the speed it drives now
    const double limit = path.limit_at(s);
    double target = limit > 0 ? factor * limit : v.speed;
    for (std::size_t j = 0; j < path.lane_start.size(); ++j) {
      const double ahead = path.lane_start[j] - s;
      if (ahead <= 0 || !(path.lane_limit[j] > 0)) continue;
      target =
          std::min(target, std::sqrt(std::pow(factor * path.lane_limit[j], 2) + 2 * b * ahead));
    }
    double next = std::min(u + a * h, target);
    if (leader) {
      const double lead_u = (*leader->speed)[i - 1];
      const double gap =
          leader->s0 + (*leader->d)[i - 1] - s - (v.length + leader->length) / 2 - cfg_.min_gap_m;
      const double safe = lead_u + (gap - lead_u * tau) / ((u + lead_u) / (2 * b) + tau);
      next = std::min(next, safe);
    }
    next = std::max({next, u - 2 * b * h, 0.0});  // braking at most twice the comfortable rate
    s += 0.5 * (u + next) * h;
    u = next;
    d[i] = s - path.s0;
    speed[i] = u;
  }
}

Prediction Predictor::sample(const Vehicle& v, const Path& path, const std::vector<double>& d,
                             const std::vector<double>& speed, std::size_t stride) const {
  Prediction p;
  p.id = v.id;
  p.valid = true;
  p.length = v.length;
  p.width = v.width;
  const auto k = static_cast<std::size_t>(cfg_.points);
  p.x.resize(k);
  p.y.resize(k);
  p.yaw.resize(k);
  p.speed.resize(k);
  for (std::size_t i = 0; i < k; ++i) {
    const double di = d[i * stride];
    if (!path.chain.empty()) {
      double x, y, h;
      driving::point_at(path.chain, path.s0 + di, x, y, h);
      p.x[i] = x;
      p.y[i] = y;
      p.yaw[i] = h;
    } else {
      p.x[i] = v.x + di * std::cos(v.yaw);
      p.y[i] = v.y + di * std::sin(v.yaw);
      p.yaw[i] = v.yaw;
    }
    p.speed[i] = speed[i * stride];
  }
  if (!path.chain.empty()) {  // the first point is where the vehicle is
    p.x[0] = v.x;
    p.y[0] = v.y;
    p.yaw[0] = v.yaw;
  }
  return p;
}

namespace {
constexpr double kFollowStep = 0.1;  // car_following's integration step, s
int follow_substeps(double dt_s) {
  return std::max(1, static_cast<int>(std::lround(dt_s / kFollowStep)));
}
}  // namespace

Prediction Predictor::predict_path(const Vehicle& v) const {
  const Path path = path_of(v);
  std::vector<double> d, speed;
  if (cfg_.model != PredictorConfig::Model::kCarFollowing) {
    constant_motion(v, d, speed);
    return sample(v, path, d, speed, 1);
  }
  const int sub = follow_substeps(cfg_.dt_s);
  follow(v, path, nullptr, sub, d, speed);
  return sample(v, path, d, speed, static_cast<std::size_t>(sub));
}

std::vector<Prediction> Predictor::predict(double ego_x, double ego_y,
                                           const std::vector<Vehicle>& vehicles,
                                           uint64_t step) const {
  const double ego_s = route_line_.empty() ? 0.0 : driving::project(route_line_, ego_x, ego_y).s;
  // With signals each vehicle is followed along the lanes its indicator names (with_path); the
  // copies live here, reserved up front so that the pointers below stay valid. Other paths read
  // the vehicles as given, with no copy.
  const bool signals = cfg_.paths == PredictorConfig::Paths::kSignals;
  std::vector<Vehicle> signalled;
  if (signals) signalled.reserve(vehicles.size());
  std::vector<const Vehicle*> in_range;                // car_following: the vehicles that may lead
  std::vector<std::pair<double, std::size_t>> chosen;  // (distance, index into in_range)
  for (const Vehicle& given : vehicles) {
    const double dist = std::hypot(given.x - ego_x, given.y - ego_y);
    if (dist > cfg_.range_m) continue;
    if (signals) signalled.push_back(with_path(given));
    const Vehicle& v = signals ? signalled.back() : given;
    in_range.push_back(&v);
    bool relevant = this->relevant(v);
    if (!relevant && v.lane_index >= 0 &&
        static_cast<std::size_t>(v.lane_index) < on_route_.size() &&
        on_route_[static_cast<std::size_t>(v.lane_index)])
      relevant = driving::project(route_line_, v.x, v.y).s > ego_s;  // ahead on the route
    if (relevant) chosen.emplace_back(dist, in_range.size() - 1);
  }
  std::sort(chosen.begin(), chosen.end(), [&](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : in_range[a.second]->id < in_range[b.second]->id;
  });
  std::vector<Prediction> out;
  const auto m = static_cast<std::size_t>(cfg_.max_vehicles);
  std::mt19937_64 rng(cfg_.noise_seed * 0x9E3779B97F4A7C15ULL + step);
  auto uniform = [&] { return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0); };
  auto gaussian = [&] {
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * driving::kPi * u2);
  };
  const bool car_following = cfg_.model == PredictorConfig::Model::kCarFollowing;
  const int sub = follow_substeps(cfg_.dt_s);
  // car_following: every vehicle's path and motion when asked for (a leader's before its
  // follower's; a leader found again while its own motion is being worked out, a cycle, is
  // left out)
  std::vector<std::optional<Path>> paths(car_following ? in_range.size() : 0);
  std::vector<std::vector<double>> dist(paths.size()), speed(paths.size());
  std::vector<char> state(paths.size(), 0);  // 0 not yet, 1 in progress, 2 done
  auto path = [&](std::size_t i) -> const Path& {
    if (!paths[i]) paths[i] = path_of(*in_range[i]);
    return *paths[i];
  };
  std::function<void(std::size_t)> motion = [&](std::size_t i) {
    if (state[i] != 0) return;
    state[i] = 1;
    const Vehicle& v = *in_range[i];
    const Path& pv = path(i);
    const double reach = reach_m(v) + 10;  // a leader farther than this is not reached
    std::optional<std::size_t> lead;
    double lead_s = 0;
    for (std::size_t j = 0; j < in_range.size() && !pv.chain.empty(); ++j) {
      const Vehicle& w = *in_range[j];
      if (j == i || std::hypot(w.x - v.x, w.y - v.y) > reach) continue;
      const driving::Projection q = driving::project(pv.chain, w.x, w.y);
      if (q.s <= pv.s0 || q.distance > 1.5 ||
          std::abs(driving::wrap_angle(w.yaw - q.heading)) > driving::kPi / 6)
        continue;
      if (!lead || q.s < lead_s) {
        lead = j;
        lead_s = q.s;
      }
    }
    Leader l;
    if (lead) {
      motion(*lead);
      if (state[*lead] == 2) {
        l = {lead_s, in_range[*lead]->length, &dist[*lead], &speed[*lead]};
      } else {
        lead.reset();
      }
    }
    follow(v, pv, lead ? &l : nullptr, sub, dist[i], speed[i]);
    state[i] = 2;
  };
  for (std::size_t i = 0; i < chosen.size() && i < m; ++i) {
    Prediction p;
    const std::size_t at = chosen[i].second;
    if (car_following) {
      motion(at);
      p = sample(*in_range[at], path(at), dist[at], speed[at], static_cast<std::size_t>(sub));
    } else {
      p = predict_path(*in_range[at]);
    }
    if (cfg_.noise_sigma_m > 0) {
      for (std::size_t j = 0; j < p.x.size(); ++j) {
        p.x[j] += cfg_.noise_sigma_m * gaussian();
        p.y[j] += cfg_.noise_sigma_m * gaussian();
      }
    }
    out.push_back(std::move(p));
  }
  while (out.size() < m) {
    Prediction pad;
    const auto k = static_cast<std::size_t>(cfg_.points);
    pad.x.assign(k, 0.0);
    pad.y.assign(k, 0.0);
    pad.yaw.assign(k, 0.0);
    pad.speed.assign(k, 0.0);
    out.push_back(std::move(pad));
  }
  return out;
}

}  // namespace iahrl::perception
