#include "sumo_env.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace iahrl::sim {

namespace fs = std::filesystem;
using SteadyClock = std::chrono::steady_clock;

std::string EnvConfig::validate() const {
  std::ostringstream o;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) o << what << "; ";
  };
  need(!task.name.empty(), "task must be set");
  need(task.spawn_count >= 0,
       "spawn_count must be >= 0 (got " + std::to_string(task.spawn_count) + ")");
  need(task.spawn_count <= 63, "spawn_count must be <= 63 (ObjectArray holds 64)");
  need(task.spawn_radius_m > 0, "spawn_radius_m must be > 0");
  need(task.spawn_speed_min_mps >= 0 && task.spawn_speed_max_mps >= task.spawn_speed_min_mps,
       "spawn speeds must satisfy 0 <= min <= max");
  need(task.action_count >= 1 && task.action_count <= 4, "action_count must be in [1, 4]");
  need(step_s > 0 && step_s <= 1, "step_s must be in (0, 1]");
  need(max_steps > 0, "max_steps must be > 0");
  need(safe_distance_m >= 0, "safe_distance_m must be >= 0");
  need(off_route_m > 0, "off_route_m must be > 0");
  need(lane_change_duration_s >= 0, "lane_change_duration_s must be >= 0");
  need(goal_lateral_m > 0 && goal_heading_rad > 0, "goal tolerances must be > 0");
  need(task.min_spawn_gap_m > 0, "min_spawn_gap_m must be > 0");
  need(ignore_foe_prob >= 0 && ignore_foe_prob <= 1, "ignore_foe_prob must be in [0, 1]");
  need(impatience >= 0 && impatience <= 1, "impatience must be in [0, 1]");
  need(task.inflow_vph >= 0 && task.inflow_vph <= 3600, "inflow_vph must be in [0, 3600]");
  need(driver_sigma >= 0 && driver_sigma <= 1, "driver_sigma must be in [0, 1]");
  need(reward.v_max_mps > 0, "v_max_mps must be > 0");
  need(connection.backend == "libsumo" || connection.backend == "libtraci",
       "backend must be libsumo or libtraci (got '" + connection.backend + "')");
  const std::string v = vehicle.validate();
  if (!v.empty()) o << v;
  std::string s = o.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

namespace {

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string join(const std::vector<std::string>& v) {
  std::string o;
  for (const auto& e : v) o += (o.empty() ? "" : " ") + e;
  return o;
}

// The arm of an edge id ("S_in" -> "S"), to skip routes that come back where they started.
std::string arm_of(const std::string& edge) { return edge.substr(0, edge.rfind('_')); }

double uniform(std::mt19937_64& rng, double lo, double hi) {
  // Our own mapping from the 64-bit engine, identical on every standard library.
  const double u = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}
std::size_t pick(std::mt19937_64& rng, std::size_t n) {
  return static_cast<std::size_t>(rng() % n);
}

// A connection's turn from SUMO's link direction letter (libsumo's getLinks): s, l, L (partly
// left), r, R (partly right), t (a turnaround; T in left-hand networks); anything else unknown.
driving::Turn turn_of(char direction) {
  switch (direction) {
    case 's':
      return driving::Turn::kStraight;
    case 'l':
      return driving::Turn::kLeft;
    case 'L':
      return driving::Turn::kPartLeft;
    case 'r':
      return driving::Turn::kRight;
    case 'R':
      return driving::Turn::kPartRight;
    case 't':
    case 'T':
      return driving::Turn::kTurnaround;
    default:
      return driving::Turn::kUnknown;
  }
}

}  // namespace

struct SumoEnv::Clock {
  std::chrono::nanoseconds& acc;
  SteadyClock::time_point t0 = SteadyClock::now();
  ~Clock() { acc += SteadyClock::now() - t0; }
};

SumoEnv::SumoEnv(EnvConfig config) : cfg_(std::move(config)), model_(cfg_.vehicle) {
  if (std::string problems = cfg_.validate(); !problems.empty()) throw ConfigError(problems);
  if (!find_task(cfg_.task.name)) throw ConfigError("unknown task '" + cfg_.task.name + "'");
  if (cfg_.network_file.empty()) {
    const std::string dir = cfg_.network_dir.empty() ? default_network_dir() : cfg_.network_dir;
    net_file_ = (fs::path(dir) / (cfg_.task.name + ".net.xml")).string();
  } else {
    net_file_ = cfg_.network_file;
  }
  std::error_code ec;
  if (!fs::is_regular_file(net_file_, ec))
    throw ConfigError("network file " + net_file_ +
                      " does not exist (network_file / network_dir;"
                      " the build converts components/sim/networks into build/sumo)");
  std::string tmpl = (fs::temp_directory_path() / "iahrl-sim-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a temporary directory");
  work_dir_ = tmpl;
  api_ = make_sumo_api(cfg_.connection);
}

SumoEnv::~SumoEnv() {
  if (api_) api_->close();
  std::error_code ec;
  if (!work_dir_.empty()) fs::remove_all(work_dir_, ec);
}

std::vector<std::string> SumoEnv::load_args(uint64_t seed) const {
  std::vector<std::string> a{"--net-file",
                             net_file_,
                             "--step-length",
                             fmt(cfg_.step_s),
                             "--seed",
                             std::to_string(seed % 2147483647ULL),
                             "--begin",
                             "0",
                             "--collision.check-junctions",
                             "true",
                             "--collision.action",
                             "warn",
                             "--collision.mingap-factor",
                             "0",
                             "--time-to-teleport",
                             "-1",
                             "--no-step-log",
                             "true",
                             "--no-warnings",
                             "true",
                             "--duration-log.disable",
                             "true",
                             "--xml-validation",
                             "never",
                             "--lanechange.duration",
                             fmt(cfg_.lane_change_duration_s)};
  if (!vtypes_file_.empty()) {
    a.push_back("--route-files");
    a.push_back(vtypes_file_);
  }
  return a;
}

int64_t SumoEnv::lane_index(const std::string& id) const {
  auto it = lane_of_.find(id);
  return it == lane_of_.end() ? -1 : it->second;
}

bool SumoEnv::leads_to(int64_t lane, const std::string& edge, int depth) const {
  const LaneInfo& l = lanes_[static_cast<std::size_t>(lane)];
  if (!l.internal) return l.edge == edge;
  if (depth > 4) return false;  // a junction has at most a few internal lanes in a row
  for (int64_t s : l.successors)
    if (leads_to(s, edge, depth + 1)) return true;
  return false;
}

driving::NextLanes SumoEnv::next_lanes(const std::string& id, int64_t lane) {
  driving::NextLanes out = driving::unknown_next_lanes();
  if (lane < 0) return out;
  auto it = routes_.find(id);
  if (it == routes_.end()) it = routes_.emplace(id, api_->vehicle_route(id)).first;
  const std::vector<std::string>& route = it->second;
  const int index = api_->vehicle_route_index(id);
  if (index < 0 || static_cast<std::size_t>(index) >= route.size()) return out;
  // From the lane it is on, the successor that leads to the route's next edge, and so on.
  std::size_t pos = static_cast<std::size_t>(index);
  int64_t current = lane;
  for (std::size_t k = 0; k < out.size() && pos + 1 < route.size(); ++k) {
    int64_t next = -1;
    for (int64_t s : lanes_[static_cast<std::size_t>(current)].successors) {
      if (leads_to(s, route[pos + 1])) {
        next = s;
        break;
      }
    }
    if (next < 0) break;
    out[k] = next;
    current = next;
    if (!lanes_[static_cast<std::size_t>(next)].internal) ++pos;
  }
  return out;
}

void SumoEnv::read_map() {
  std::vector<std::string> ids = api_->lane_ids();
  std::sort(ids.begin(), ids.end());
  lanes_.clear();
  lane_of_.clear();
  for (const auto& id : ids) {
    LaneInfo l;
    l.id = id;
    l.edge = api_->lane_edge(id);
    l.internal = !id.empty() && id[0] == ':';
    l.width = api_->lane_width(id);
    l.speed_limit = api_->lane_speed(id);
    std::vector<double> x, y;
    for (const XY& p : api_->lane_shape(id)) {
      x.push_back(p.x);
      y.push_back(p.y);
    }
    l.centre = Polyline::from_points(x, y);
    lane_of_[id] = static_cast<int64_t>(lanes_.size());
    lanes_.push_back(std::move(l));
  }
  for (auto& l : lanes_) {
    for (const LaneLink& k : api_->lane_links(l.id)) {
      const int64_t next = lane_index(k.internal.empty() ? k.to_lane : k.internal);
      if (next >= 0 &&
          std::find(l.successors.begin(), l.successors.end(), next) == l.successors.end()) {
        l.successors.push_back(next);
        l.turns.push_back(turn_of(k.direction));
      }
    }
  }
}

void SumoEnv::plan_routes() {
  const TaskSpec& t = cfg_.task;
  // Background routes: from every edge that leads somewhere to every exit edge.
  std::set<std::string> entries, exits;
  for (const auto& l : lanes_) {
    if (l.internal) continue;
    (l.successors.empty() ? exits : entries).insert(l.edge);
  }
  for (const auto& e : entries) exits.erase(e);
  bg_routes_.clear();
  if (t.lane_change) {
    bg_routes_.push_back({t.ego_from});
  } else {
    for (const auto& from : entries) {
      for (const auto& to : exits) {
        if (arm_of(from) == arm_of(to)) continue;
        std::vector<std::string> r = api_->find_route(from, to);
        if (!r.empty()) bg_routes_.push_back(std::move(r));
      }
    }
  }
  if (bg_routes_.empty())
    throw std::runtime_error(net_file_ + ": no route for background vehicles");

  // The ego's route, its lanes and its centreline.
  task_.route_edges =
      t.lane_change ? std::vector<std::string>{t.ego_from} : api_->find_route(t.ego_from, t.ego_to);
  if (task_.route_edges.empty())
    throw std::runtime_error(net_file_ + ": no route from " + t.ego_from + " to " + t.ego_to);
  task_.route_lanes.clear();
  std::string lane = t.ego_from + "_" + std::to_string(t.ego_lane);
  if (lane_index(lane) < 0) throw ConfigError("task " + t.name + ": no lane " + lane);
  task_.route_lanes.push_back(lane_index(lane));
  for (std::size_t i = 1; i < task_.route_edges.size(); ++i) {
    const std::string& next_edge = task_.route_edges[i];
    bool found = false;
    for (const LaneLink& k : api_->lane_links(lane)) {
      if (api_->lane_edge(k.to_lane) != next_edge) continue;
      std::string via = k.internal;
      while (!via.empty() && via[0] == ':') {
        task_.route_lanes.push_back(lane_index(via));
        std::string after;
        for (const LaneLink& v : api_->lane_links(via))
          after = v.internal.empty() ? v.to_lane : v.internal;
        via = after;
      }
      lane = k.to_lane;
      task_.route_lanes.push_back(lane_index(lane));
      found = true;
      break;
    }
    if (!found) throw std::runtime_error("no connection from " + lane + " to " + next_edge);
  }
  std::vector<double> x, y;
  for (int64_t li : task_.route_lanes) {
    const Polyline& c = lanes_[static_cast<std::size_t>(li)].centre;
    x.insert(x.end(), c.x.begin(), c.x.end());
    y.insert(y.end(), c.y.begin(), c.y.end());
  }
  route_line_ = Polyline::from_points(x, y);
  drivable_ = task_.route_lanes;
  if (t.lane_change) {
    drivable_.clear();
    for (int i = 0; i < api_->edge_lane_count(t.ego_from); ++i)
      drivable_.push_back(lane_index(t.ego_from + "_" + std::to_string(i)));
    const std::string target = t.ego_from + "_" + std::to_string(t.target_lane);
    task_.target_lane = lane_index(target);
    if (task_.target_lane < 0) throw ConfigError("task " + t.name + ": no target lane " + target);
  } else {
    task_.target_lane = -1;
  }

  // Goal.
  const std::string goal_edge = t.lane_change ? t.ego_from : t.ego_to;
  const int goal_lane = t.lane_change ? t.target_lane : 0;
  const XY g = api_->position_on(goal_edge, t.goal_after_m, goal_lane);
  const XY g2 = api_->position_on(goal_edge, t.goal_after_m + 1.0, goal_lane);
  task_.goal = {g.x, g.y, std::atan2(g2.y - g.y, g2.x - g.x)};
  task_.goal_radius_m = t.lane_change ? cfg_.goal_lateral_m : 3.0;
  goal_s_ = project(route_line_, g.x, g.y).s;
}

Box SumoEnv::ego_box(const EgoKinematics& k) const {
  const double off = model_.centre_offset();
  return Box{k.x + off * std::cos(k.yaw), k.y + off * std::sin(k.yaw), k.yaw, cfg_.vehicle.length_m,
             cfg_.vehicle.width_m};
}

void SumoEnv::reset(uint64_t seed) {
  const TaskSpec& t = cfg_.task;
  if (!map_read_) {
    vtypes_file_.clear();
    api_->load(load_args(seed));
    read_map();
    plan_routes();
    map_read_ = true;
  }
  task_.seed = seed;
  std::mt19937_64 rng(seed);

  // The ego's start.
  const std::string ego_lane_id = t.ego_from + "_" + std::to_string(t.ego_lane);
  const double from_len = lanes_[static_cast<std::size_t>(lane_index(ego_lane_id))].centre.length();
  const double ego_pos = t.lane_change ? t.ego_start_pos_m : from_len - t.ego_start_before_end_m;
  const double ego_speed = uniform(rng, t.spawn_speed_min_mps, t.spawn_speed_max_mps);
  const XY ego_front = api_->position_on(t.ego_from, ego_pos, t.ego_lane);

  // Background vehicles: random routes and places within the spawn radius, spaced apart.
  struct Spawn {
    std::size_t route;
    int lane;
    double pos;
    XY xy;
    double speed;
  };
  std::vector<Spawn> spawns;
  const double cx = t.lane_change ? ego_front.x : t.centre_x;
  const double cy = t.lane_change ? ego_front.y : t.centre_y;
  // Random sequential placement; when a vehicle finds no free place, start over (the draws go
  // on, so this stays deterministic for the seed).
  int tries = 0, restarts = 0;
  while (static_cast<int>(spawns.size()) < t.spawn_count) {
    if (++tries > 2000) {
      spawns.clear();
      tries = 0;
      ++restarts;
    }
    if (restarts > 100)
      throw std::runtime_error("task " + t.name + ": cannot place " +
                               std::to_string(t.spawn_count) + " vehicles " +
                               fmt(t.min_spawn_gap_m) + " m apart within " + fmt(t.spawn_radius_m) +
                               " m (100 attempts)");
    Spawn s;
    s.route = pick(rng, bg_routes_.size());
    const std::string& edge = bg_routes_[s.route].front();
    const int lanes_here = api_->edge_lane_count(edge);
    s.lane = static_cast<int>(pick(rng, static_cast<std::size_t>(lanes_here)));
    const std::string lane_id = edge + "_" + std::to_string(s.lane);
    const double len = lanes_[static_cast<std::size_t>(lane_index(lane_id))].centre.length();
    const double vlen = cfg_.vehicle.length_m;
    if (len < vlen + 2) continue;
    s.pos = uniform(rng, vlen + 1.0, len - 1.0);
    s.speed = uniform(rng, t.spawn_speed_min_mps, t.spawn_speed_max_mps);
    s.xy = api_->position_on(edge, s.pos, s.lane);
    if (std::hypot(s.xy.x - cx, s.xy.y - cy) > t.spawn_radius_m) continue;
    auto clear = [&](const std::string& other_edge, int other_lane, double other_pos, XY other) {
      if (other_edge == edge && other_lane == s.lane)
        return std::abs(other_pos - s.pos) >= t.min_spawn_gap_m;
      // another lane: enough room for the footprints (lane change), or the full gap elsewhere
      const double need = t.lane_change ? cfg_.vehicle.length_m + 1.0 : t.min_spawn_gap_m;
      return std::hypot(other.x - s.xy.x, other.y - s.xy.y) >= need;
    };
    if (!clear(t.ego_from, t.ego_lane, ego_pos, ego_front)) continue;
    bool ok = true;
    for (const Spawn& o : spawns)
      ok = ok && clear(bg_routes_[o.route].front(), o.lane, o.pos, o.xy);
    if (ok) {
      spawns.push_back(s);
      tries = 0;
    }
  }

  // The episode as a SUMO route file: vehicle types, routes, vehicles, all departing at 0.
  vtypes_file_ = (work_dir_ / "episode.rou.xml").string();
  {
    std::ofstream f(vtypes_file_);
    const VehicleLimits& v = cfg_.vehicle;
    f << "<routes>\n";
    auto background_type = [&](const std::string& id, double max_speed) {
      f << "  <vType id=\"" << id << "\" length=\"" << fmt(v.length_m) << "\" width=\""
        << fmt(v.width_m) << "\" sigma=\"" << fmt(cfg_.driver_sigma) << "\" jmIgnoreFoeProb=\""
        << fmt(cfg_.ignore_foe_prob) << "\" jmIgnoreFoeSpeed=\"100\" jmIgnoreJunctionFoeProb=\""
        << fmt(cfg_.ignore_foe_prob) << "\" impatience=\"" << fmt(cfg_.impatience)
        << "\" lcAssertive=\"" << fmt(cfg_.lc_assertive) << "\"";
      if (max_speed > 0) f << " maxSpeed=\"" << fmt(max_speed) << "\" speedFactor=\"1\"";
      f << " color=\"1,1,0\"/>\n";
    };
    background_type("background", 0);
    if (t.background_keeps_speed)
      for (std::size_t i = 0; i < spawns.size(); ++i)
        background_type("background_" + std::to_string(i), std::max(spawns[i].speed, 0.5));
    const bool sumo_ego = cfg_.ego_driver == EgoDriver::kSumo;
    f << "  <vType id=\"ego\" length=\"" << fmt(v.length_m) << "\" width=\"" << fmt(v.width_m)
      << "\" accel=\"" << fmt(v.max_accel_mps2) << "\" decel=\"" << fmt(v.max_brake_mps2)
      << "\" maxSpeed=\"" << fmt(v.max_speed_mps) << "\" speedFactor=\"1\""
      << (sumo_ego ? "" : " sigma=\"0\"") << " color=\"1,0,0\"/>\n";
    for (std::size_t i = 0; i < bg_routes_.size(); ++i)
      f << "  <route id=\"r" << i << "\" edges=\"" << xml_escape(join(bg_routes_[i])) << "\"/>\n";
    f << "  <route id=\"ego_route\" edges=\"" << xml_escape(join(task_.route_edges)) << "\"/>\n";
    f << "  <vehicle id=\"ego\" type=\"ego\" route=\"ego_route\" depart=\"0\" departLane=\""
      << t.ego_lane << "\" departPos=\"" << fmt(ego_pos) << "\" departSpeed=\"" << fmt(ego_speed)
      << "\" insertionChecks=\"none\"/>\n";
    for (std::size_t i = 0; i < spawns.size(); ++i) {
      const Spawn& s = spawns[i];
      const std::string type =
          t.background_keeps_speed ? "background_" + std::to_string(i) : "background";
      f << "  <vehicle id=\"bg_" << i << "\" type=\"" << type << "\" route=\"r" << s.route
        << "\" depart=\"0\" departLane=\"" << s.lane << "\" departPos=\"" << fmt(s.pos)
        << "\" departSpeed=\"" << fmt(s.speed) << "\" insertionChecks=\"none\"/>\n";
    }
    if (cfg_.task.inflow_vph > 0) {
      // one flow per background route, the entry's rate shared among the routes leaving it
      std::unordered_map<std::string, int> routes_from;
      for (const auto& r : bg_routes_) ++routes_from[r.front()];
      for (std::size_t i = 0; i < bg_routes_.size(); ++i) {
        const double per_s = cfg_.task.inflow_vph / 3600.0 / routes_from[bg_routes_[i].front()];
        const std::string type = t.background_keeps_speed ? "background_0" : "background";
        f << "  <flow id=\"in" << i << "\" type=\"" << type << "\" route=\"r" << i << "\" begin=\""
          << fmt(cfg_.step_s) << "\" end=\"1000000\" probability=\"" << fmt(std::min(1.0, per_s))
          << "\" departLane=\"best\" departSpeed=\"max\"/>\n";
      }
    }
    f << "</routes>\n";
    if (!f) throw std::runtime_error("cannot write " + vtypes_file_);
  }
  api_->load(load_args(seed));
  api_->step();  // inserts everyone
  const std::vector<std::string> present = api_->vehicle_ids();
  const auto expected = static_cast<std::size_t>(t.spawn_count) + 1;
  if (present.size() != expected)
    throw std::runtime_error("task " + t.name + ": SUMO inserted " +
                             std::to_string(present.size()) + " of " + std::to_string(expected) +
                             " vehicles");

  const VehicleReading r = api_->read("ego");
  ego_ = {};
  ego_.kin.yaw = nav_deg_to_yaw(r.angle_deg);
  ego_.kin.x = r.front.x - model_.front_offset() * std::cos(ego_.kin.yaw);
  ego_.kin.y = r.front.y - model_.front_offset() * std::sin(ego_.kin.yaw);
  ego_.kin.speed = r.speed;
  if (cfg_.ego_driver == EgoDriver::kSumo) {
    if (t.lane_change) api_->change_lane("ego", t.target_lane, 1e6);
  } else {
    api_->set_speed_mode("ego", 0);
    api_->set_lane_change_mode("ego", 0);
  }
  task_.start = {ego_.kin.x, ego_.kin.y, ego_.kin.yaw};
  episode_steps_ = 0;
  episode_return_ = 0;
  bg_collisions_ = 0;
  flow_ids_.clear();
  frozen_ids_.clear();
  routes_.clear();
  sim_time_ = api_->time();
  episode_live_ = true;
  observe();
}

void SumoEnv::freeze_traffic() {
  if (!episode_live_) throw std::logic_error("SumoEnv::freeze_traffic() outside an episode");
  Clock c{timing_.in_sumo};
  frozen_ids_.clear();
  for (const std::string& id : api_->vehicle_ids()) {
    frozen_ids_.insert(id);
    if (id != "ego") api_->set_imperfection(id, 0.0);
  }
}

void SumoEnv::observe() {
  objects_.clear();
  std::vector<std::pair<std::string, VehicleReading>> readings;
  {
    Clock c{timing_.in_sumo};
    for (const std::string& id : api_->vehicle_ids())
      if (id != "ego") readings.emplace_back(id, api_->read(id));
  }
  for (const auto& [id, r] : readings) {
    ObjectObservation o;
    o.sumo_id = id;
    if (id.rfind("bg_", 0) == 0) {
      o.id = std::strtoull(id.c_str() + 3, nullptr, 10);
    } else {  // a vehicle that entered during the episode: the next id after the spawned ones
      auto [it, fresh] = flow_ids_.try_emplace(id, 0);
      if (fresh) it->second = static_cast<uint64_t>(cfg_.task.spawn_count) + flow_ids_.size() - 1;
      o.id = it->second;
    }
    o.lane_index = lane_index(r.lane);
    o.lane_s = r.lane_pos;
    {
      Clock c{timing_.in_sumo};
      o.next_lanes = next_lanes(id, o.lane_index);
    }
    const double yaw = nav_deg_to_yaw(r.angle_deg);
    o.box = Box{r.front.x - 0.5 * r.length * std::cos(yaw),
                r.front.y - 0.5 * r.length * std::sin(yaw), yaw, r.length, r.width};
    o.speed = r.speed;
    o.accel = r.accel;
    {
      const bool left = r.signals & (kBlinkerLeft | kBlinkerEmergency);
      const bool right = r.signals & (kBlinkerRight | kBlinkerEmergency);
      o.turn_signal = left && right ? driving::TurnSignal::kBoth
                      : left        ? driving::TurnSignal::kLeft
                      : right       ? driving::TurnSignal::kRight
                                    : driving::TurnSignal::kNone;
    }
    objects_.push_back(std::move(o));
  }
  std::sort(objects_.begin(), objects_.end(),
            [](const ObjectObservation& a, const ObjectObservation& b) { return a.id < b.id; });
  ego_.box = ego_box(ego_.kin);
  // The lane the ego is on: the nearest drivable lane within its half width.
  ego_.lane_index = -1;
  double best = 1e18;
  for (int64_t li : drivable_) {
    const LaneInfo& l = lanes_[static_cast<std::size_t>(li)];
    const Projection p = project(l.centre, ego_.box.cx, ego_.box.cy);
    if (p.distance < best && p.distance <= l.width / 2) {
      best = p.distance;
      ego_.lane_index = li;
    }
  }
}

StepOutcome SumoEnv::step(const Actuation& u) {
  if (!episode_live_) throw std::logic_error("SumoEnv::step() before reset() or after the end");
  const auto t0 = SteadyClock::now();
  StepOutcome out;
  const bool model = cfg_.ego_driver == EgoDriver::kModel;
  bool ego_arrived = false;
  if (model) ego_.kin = model_.step(ego_.kin, u, cfg_.step_s);
  {
    Clock c{timing_.in_sumo};
    if (model) {
      const double fo = model_.front_offset();
      api_->move_to_xy("ego", ego_.kin.x + fo * std::cos(ego_.kin.yaw),
                       ego_.kin.y + fo * std::sin(ego_.kin.yaw), yaw_to_nav_deg(ego_.kin.yaw));
    }
    api_->step();
    for (const std::string& a : api_->arrived()) ego_arrived = ego_arrived || a == "ego";
    if (traffic_frozen())  // SUMO inserts at the end of a step: the newcomer has moved nobody yet
      for (const std::string& id : api_->vehicle_ids())
        if (!frozen_ids_.contains(id)) api_->remove_vehicle(id);
    // SUMO's own check: the ego's collisions count; background pairs are removed. After a
    // freeze a newcomer's (SUMO also checks at insertion) does not count: it was never there.
    for (const CollisionEvent& e : api_->collisions()) {
      if (traffic_frozen() &&
          (!frozen_ids_.contains(e.collider) || !frozen_ids_.contains(e.victim)))
        continue;
      if (e.collider == "ego" || e.victim == "ego") {
        out.overlap = true;
        continue;
      }
      ++bg_collisions_;
      for (const std::string& id : {e.collider, e.victim}) {
        const std::vector<std::string> ids = api_->vehicle_ids();
        if (std::find(ids.begin(), ids.end(), id) != ids.end()) api_->remove_vehicle(id);
      }
    }
    if (!model && !ego_arrived) {
      const VehicleReading r = api_->read("ego");
      const double yaw = nav_deg_to_yaw(r.angle_deg);
      const double prev_yaw = ego_.kin.yaw;
      ego_.kin.yaw = yaw;
      ego_.kin.x = r.front.x - model_.front_offset() * std::cos(yaw);
      ego_.kin.y = r.front.y - model_.front_offset() * std::sin(yaw);
      ego_.kin.accel = (r.speed - ego_.kin.speed) / cfg_.step_s;
      ego_.kin.speed = r.speed;
      ego_.kin.yaw_rate = wrap_angle(yaw - prev_yaw) / cfg_.step_s;
      ego_.kin.steer =
          r.speed > 0.1 ? std::atan(ego_.kin.yaw_rate * cfg_.vehicle.wheelbase_m / r.speed) : 0.0;
    }
  }
  observe();
  sim_time_ = api_->time();
  ++episode_steps_;

  // Our collision test: oriented boxes, and the safe distance.
  out.min_gap_m = 1e9;
  for (const ObjectObservation& o : objects_) {
    const double gap = box_gap(ego_.box, o.box);
    out.min_gap_m = std::min(out.min_gap_m, gap);
    if (gap <= 0) out.overlap = true;
  }
  out.safe_distance_violation = !out.overlap && out.min_gap_m < cfg_.safe_distance_m;
  out.collision = out.overlap || out.safe_distance_violation;

  // Progress, goal, route.
  const Projection on_route = project(route_line_, ego_.box.cx, ego_.box.cy);
  double off = 1e18;
  for (int64_t li : drivable_)
    off = std::min(
        off,
        project(lanes_[static_cast<std::size_t>(li)].centre, ego_.box.cx, ego_.box.cy).distance);
  bool success = false;
  if (cfg_.task.lane_change) {
    const LaneInfo& target = lanes_[static_cast<std::size_t>(task_.target_lane)];
    const Projection p = project(target.centre, ego_.box.cx, ego_.box.cy);
    success = std::abs(p.lateral) <= cfg_.goal_lateral_m &&
              std::abs(wrap_angle(ego_.kin.yaw - p.heading)) <= cfg_.goal_heading_rad;
  } else {
    success = on_route.s >= goal_s_ && on_route.distance <= cfg_.off_route_m;
  }
  const bool road_end =
      cfg_.task.lane_change && on_route.s >= route_line_.length() - cfg_.vehicle.length_m;
  if (out.collision) {
    out.reason = EndReason::kCollision;
  } else if (success) {
    out.reason = EndReason::kSuccess;
  } else if (off > cfg_.off_route_m || road_end || ego_arrived) {
    out.reason = EndReason::kOffRoute;
  } else if (episode_steps_ >= static_cast<uint64_t>(cfg_.max_steps)) {
    out.reason = EndReason::kTimeout;
  }
  out.done = out.reason != EndReason::kNone;
  const bool failed_end = out.reason == EndReason::kTimeout || out.reason == EndReason::kOffRoute;
  out.reward = low_level_reward(cfg_.reward, ego_.kin.speed, out.collision, failed_end);
  episode_return_ += out.reward;
  if (out.done) episode_live_ = false;
  ++timing_.steps;
  timing_.total += SteadyClock::now() - t0;
  return out;
}

}  // namespace iahrl::sim
