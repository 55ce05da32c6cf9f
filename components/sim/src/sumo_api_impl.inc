// The SumoApi implementation, compiled once per backend: the including file defines
// IAHRL_SUMO_NS (libsumo or libtraci) and IAHRL_SUMO_BACKEND, and includes the matching header.
// NOLINTBEGIN

#include <cstdio>
#include <stdexcept>

#include "sumo_api.hpp"

namespace {

namespace api = IAHRL_SUMO_NS;
using iahrl::sim::CollisionEvent;
using iahrl::sim::LaneLink;
using iahrl::sim::SumoConnection;
using iahrl::sim::VehicleReading;
using iahrl::sim::XY;

template <class F>
auto guard(const char* what, const std::string& id, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(IAHRL_SUMO_BACKEND) + " " + what +
                             (id.empty() ? std::string() : "(" + id + ")") + ": " + e.what());
  }
}

class Impl final : public iahrl::sim::SumoApi {
 public:
  explicit Impl(SumoConnection c) : c_(std::move(c)) {}
  ~Impl() override { close(); }

  std::string backend() const override { return IAHRL_SUMO_BACKEND; }

  void load(const std::vector<std::string>& args) override {
    guard("load", "", [&] {
      if (!started_) {
#ifdef LIBTRACI
        if (c_.port > 0) {
          api::Simulation::init(c_.port, 60, c_.host);
          api::Simulation::load(args);
          started_ = true;
          return;
        }
#endif
        std::vector<std::string> cmd{c_.binary};
        cmd.insert(cmd.end(), args.begin(), args.end());
        api::Simulation::start(cmd);
        started_ = true;
        return;
      }
      api::Simulation::load(args);
    });
  }
  void close() override {
    if (!started_) return;
    started_ = false;
    try {
      api::Simulation::close();
    } catch (const std::exception&) {
      // closing a connection that already went away
    }
  }
  void step() override { guard("step", "", [] { api::Simulation::step(); }); }
  double time() override { return api::Simulation::getTime(); }

  std::vector<std::string> lane_ids() override {
    return guard("lane ids", "", [] { return api::Lane::getIDList(); });
  }
  std::vector<XY> lane_shape(const std::string& lane) override {
    return guard("lane shape", lane, [&] {
      std::vector<XY> out;
      for (const auto& p : api::Lane::getShape(lane).value) out.push_back({p.x, p.y});
      return out;
    });
  }
  double lane_width(const std::string& lane) override {
    return guard("lane width", lane, [&] { return api::Lane::getWidth(lane); });
  }
  double lane_length(const std::string& lane) override {
    return guard("lane length", lane, [&] { return api::Lane::getLength(lane); });
  }
  double lane_speed(const std::string& lane) override {
    return guard("lane speed", lane, [&] { return api::Lane::getMaxSpeed(lane); });
  }
  std::string lane_edge(const std::string& lane) override {
    return guard("lane edge", lane, [&] { return api::Lane::getEdgeID(lane); });
  }
  std::vector<LaneLink> lane_links(const std::string& lane) override {
    return guard("lane links", lane, [&] {
      std::vector<LaneLink> out;
      for (const auto& l : api::Lane::getLinks(lane))
        out.push_back({l.approachedLane, l.approachedInternal,
                       l.direction.empty() ? '?' : l.direction[0]});
      return out;
    });
  }
  int edge_lane_count(const std::string& edge) override {
    return guard("edge lanes", edge, [&] { return api::Edge::getLaneNumber(edge); });
  }
  std::vector<std::string> find_route(const std::string& from, const std::string& to) override {
    return guard("find route", from + "->" + to,
                 [&] { return api::Simulation::findRoute(from, to).edges; });
  }
  XY position_on(const std::string& edge, double pos, int lane) override {
    return guard("position", edge, [&] {
      const auto p = api::Simulation::convert2D(edge, pos, lane);
      return XY{p.x, p.y};
    });
  }

  void add_route(const std::string& id, const std::vector<std::string>& edges) override {
    guard("add route", id, [&] { api::Route::add(id, edges); });
  }
  void add_vehicle(const std::string& id, const std::string& route, const std::string& type,
                   int lane, double pos, double speed) override {
    guard("add vehicle", id, [&] {
      char p[64], v[64];
      std::snprintf(p, sizeof p, "%.17g", pos);
      std::snprintf(v, sizeof v, "%.17g", speed);
      api::Vehicle::add(id, route, type, "now", std::to_string(lane), p, v);
    });
  }
  void remove_vehicle(const std::string& id) override {
    guard("remove", id, [&] { api::Vehicle::remove(id); });
  }
  std::vector<std::string> vehicle_ids() override {
    return guard("vehicle ids", "", [] { return api::Vehicle::getIDList(); });
  }
  std::vector<std::string> vehicle_route(const std::string& id) override {
    return guard("route", id, [&] { return api::Vehicle::getRoute(id); });
  }
  int vehicle_route_index(const std::string& id) override {
    return guard("route index", id, [&] { return api::Vehicle::getRouteIndex(id); });
  }
  VehicleReading read(const std::string& id) override {
    return guard("read", id, [&] {
      VehicleReading r;
      const auto p = api::Vehicle::getPosition(id);
      r.front = {p.x, p.y};
      r.angle_deg = api::Vehicle::getAngle(id);
      r.speed = api::Vehicle::getSpeed(id);
      r.accel = api::Vehicle::getAcceleration(id);
      r.length = api::Vehicle::getLength(id);
      r.width = api::Vehicle::getWidth(id);
      r.lane = api::Vehicle::getLaneID(id);
      r.lane_pos = api::Vehicle::getLanePosition(id);
      r.signals = api::Vehicle::getSignals(id);
      return r;
    });
  }
  void move_to_xy(const std::string& id, double x, double y, double angle_deg) override {
    // keepRoute 1: mapped onto the vehicle's route, so vehicles on conflicting lanes see it
    guard("moveToXY", id, [&] { api::Vehicle::moveToXY(id, "", 0, x, y, angle_deg, 1); });
  }
  void set_speed(const std::string& id, double speed) override {
    guard("setSpeed", id, [&] { api::Vehicle::setSpeed(id, speed); });
  }
  void set_speed_mode(const std::string& id, int mode) override {
    guard("setSpeedMode", id, [&] { api::Vehicle::setSpeedMode(id, mode); });
  }
  void set_lane_change_mode(const std::string& id, int mode) override {
    guard("setLaneChangeMode", id, [&] { api::Vehicle::setLaneChangeMode(id, mode); });
  }
  void change_lane(const std::string& id, int lane, double duration_s) override {
    guard("changeLane", id, [&] { api::Vehicle::changeLane(id, lane, duration_s); });
  }
  void set_imperfection(const std::string& id, double sigma) override {
    guard("setImperfection", id, [&] { api::Vehicle::setImperfection(id, sigma); });
  }
  std::vector<std::string> arrived() override {
    return guard("arrived", "", [] { return api::Simulation::getArrivedIDList(); });
  }
  std::vector<CollisionEvent> collisions() override {
    return guard("collisions", "", [] {
      std::vector<CollisionEvent> out;
      for (const auto& c : api::Simulation::getCollisions())
        out.push_back({c.collider, c.victim, c.type});
      return out;
    });
  }

 private:
  SumoConnection c_;
  bool started_ = false;
};

}  // namespace

extern "C" __attribute__((visibility("default"))) iahrl::sim::SumoApi* iahrl_make_sumo_api(
    const iahrl::sim::SumoConnection* connection) {
  return new Impl(*connection);
}
// NOLINTEND
