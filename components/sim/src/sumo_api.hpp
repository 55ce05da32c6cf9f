#pragma once
// The part of SUMO's TraCI API the environment uses, behind one interface so the same code
// runs on libsumo (SUMO inside this process, the default) and on libtraci (a socket to a
// `sumo`/`sumo-gui` process, e.g. to watch an episode). libsumo and libtraci define the same
// classes in two namespaces and share symbols, so each backend is a module of its own
// (libiahrl_sumo_<backend>.so) and a process loads exactly one of them.

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace iahrl::sim {

struct XY {
  double x = 0;
  double y = 0;
};

struct LaneLink {
  std::string to_lane;   // the lane reached after the junction
  std::string internal;  // the first internal lane on the way (empty when none)
  char direction = '?';  // SUMO's: s(traight), l/L (partly) left, r/R, t(urnaround), ...
};

struct CollisionEvent {
  std::string collider;
  std::string victim;
  std::string type;  // "collision", "frontal", "junction", ...
};

struct VehicleReading {
  XY front;              // centre of the front bumper
  double angle_deg = 0;  // navigational: 0 north, clockwise
  double speed = 0;
  double accel = 0;
  double length = 0;
  double width = 0;
  std::string lane;  // empty inside nowhere (not yet inserted)
  double lane_pos = 0;
  int signals = 0;  // TraCI's bit set: kBlinkerRight, kBlinkerLeft, the brake light, ...
};
// TraCI's VEH_SIGNAL_BLINKER_RIGHT, _LEFT and _EMERGENCY (SUMO's own hazard lights set the first
// two, TraCI may set the third).
inline constexpr int kBlinkerRight = 1 << 0;
inline constexpr int kBlinkerLeft = 1 << 1;
inline constexpr int kBlinkerEmergency = 1 << 2;

class SumoApi {
 public:
  virtual ~SumoApi() = default;
  virtual std::string backend() const = 0;

  // The first load starts SUMO (`binary` is used by libtraci only; with a port > 0 libtraci
  // connects to a running `sumo --remote-port`), later ones reload in place.
  virtual void load(const std::vector<std::string>& args) = 0;
  virtual void close() = 0;
  virtual void step() = 0;
  virtual double time() = 0;

  virtual std::vector<std::string> lane_ids() = 0;
  virtual std::vector<XY> lane_shape(const std::string& lane) = 0;
  virtual double lane_width(const std::string& lane) = 0;
  virtual double lane_length(const std::string& lane) = 0;
  virtual double lane_speed(const std::string& lane) = 0;
  virtual std::string lane_edge(const std::string& lane) = 0;
  virtual std::vector<LaneLink> lane_links(const std::string& lane) = 0;
  virtual int edge_lane_count(const std::string& edge) = 0;
  virtual std::vector<std::string> find_route(const std::string& from, const std::string& to) = 0;
  virtual XY position_on(const std::string& edge, double pos, int lane) = 0;

  virtual void add_route(const std::string& id, const std::vector<std::string>& edges) = 0;
  virtual void add_vehicle(const std::string& id, const std::string& route, const std::string& type,
                           int lane, double pos, double speed) = 0;
  virtual void remove_vehicle(const std::string& id) = 0;
  virtual std::vector<std::string> vehicle_ids() = 0;
  virtual std::vector<std::string> vehicle_route(const std::string& id) = 0;  // its edges
  // The index in its route of the edge it is on, or of the last one it left (inside a junction).
  virtual int vehicle_route_index(const std::string& id) = 0;
  virtual VehicleReading read(const std::string& id) = 0;
  virtual void move_to_xy(const std::string& id, double x, double y, double angle_deg) = 0;
  virtual void set_speed(const std::string& id, double speed) = 0;
  virtual void set_speed_mode(const std::string& id, int mode) = 0;
  virtual void set_lane_change_mode(const std::string& id, int mode) = 0;
  virtual void change_lane(const std::string& id, int lane, double duration_s) = 0;
  // The driver's imperfection (the Krauss model's sigma) of one vehicle: 0 drives without noise.
  virtual void set_imperfection(const std::string& id, double sigma) = 0;
  virtual std::vector<std::string> arrived() = 0;
  virtual std::vector<CollisionEvent> collisions() = 0;
};

struct SumoConnection {
  std::string backend = "libsumo";  // libsumo | libtraci
  std::string binary = "sumo";      // libtraci: sumo | sumo-gui (started by libtraci)
  std::string host = "localhost";   // libtraci: with port > 0, attach to a running SUMO
  int port = 0;
};

// Loads the backend module that sits beside libiahrl_sim.so. Throws std::runtime_error naming
// the backend and the module on failure.
std::unique_ptr<SumoApi> make_sumo_api(const SumoConnection& connection);

// Where the build put the task networks (<lib dir>/../sumo), from this library's location.
std::string default_network_dir();

}  // namespace iahrl::sim
