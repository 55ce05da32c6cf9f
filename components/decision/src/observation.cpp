#include "observation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace iahrl::decision {

Transition observe(const ObservationLayout& layout, const EgoPose& ego,
                   std::span<const Track> behaviours, std::span<const Track> vehicles) {
  Transition t;
  const double c = std::cos(ego.yaw), s = std::sin(ego.yaw);
  auto local = [&](double x, double y, double& lx, double& ly) {
    const double dx = x - ego.x, dy = y - ego.y;
    lx = (c * dx + s * dy) / layout.scale_m;
    ly = (-s * dx + c * dy) / layout.scale_m;
  };
  // point k of a track at out[0..2K+1], the last one standing in for the missing (zeros when it
  // has none)
  auto points = [&](const Track& tr, double* out) {
    const int count = static_cast<int>(std::min(tr.x.size(), tr.y.size()));
    for (int k = 0; k < layout.points; ++k) {
      const int kk = std::min(k, count - 1);
      double lx = 0, ly = 0;
      if (kk >= 0)
        local(tr.x[static_cast<std::size_t>(kk)], tr.y[static_cast<std::size_t>(kk)], lx, ly);
      out[2 * k] = lx;
      out[2 * k + 1] = ly;
    }
  };
  const int n = layout.actions, m = layout.vehicles;
  const auto token = static_cast<std::size_t>(layout.token_size());
  // every token in place (zeros for a behaviour without points and for padding)
  t.ego.assign(static_cast<std::size_t>(n) * token, 0.0);
  t.veh.assign(static_cast<std::size_t>(m) * token, 0.0);
  std::vector<bool> ego_have(static_cast<std::size_t>(n), false);
  std::vector<const Track*> slot(static_cast<std::size_t>(m), nullptr);  // valid vehicles
  for (int i = 0; i < n && i < static_cast<int>(behaviours.size()); ++i) {
    const Track& b = behaviours[static_cast<std::size_t>(i)];
    ego_have[static_cast<std::size_t>(i)] = !b.x.empty() && !b.y.empty();
    points(b, &t.ego[static_cast<std::size_t>(i) * token]);
  }
  for (int j = 0; j < m && j < static_cast<int>(vehicles.size()); ++j) {
    const Track& v = vehicles[static_cast<std::size_t>(j)];
    if (!v.valid) continue;
    slot[static_cast<std::size_t>(j)] = &v;
    points(v, &t.veh[static_cast<std::size_t>(j) * token]);
  }
  if (layout.clearance) {
    // the least distance at the same k over every pair, and that k, after each token's points
    const double cap = ObservationLayout::kClearanceCapM / layout.scale_m;
    const double last = std::max(1, layout.points - 1);
    const auto D = static_cast<std::size_t>(2 * layout.points);
    auto start = [&](double* near) { near[0] = cap, near[1] = 1.0; };
    for (int i = 0; i < n; ++i)
      if (ego_have[static_cast<std::size_t>(i)])
        start(&t.ego[static_cast<std::size_t>(i) * token + D]);
    for (int j = 0; j < m; ++j)
      if (slot[static_cast<std::size_t>(j)]) start(&t.veh[static_cast<std::size_t>(j) * token + D]);
    for (int i = 0; i < n; ++i) {
      if (!ego_have[static_cast<std::size_t>(i)]) continue;
      const double* e = &t.ego[static_cast<std::size_t>(i) * token];
      for (int j = 0; j < m; ++j) {
        if (!slot[static_cast<std::size_t>(j)]) continue;
        const double* v = &t.veh[static_cast<std::size_t>(j) * token];
        double* near_e = &t.ego[static_cast<std::size_t>(i) * token + D];
        double* near_v = &t.veh[static_cast<std::size_t>(j) * token + D];
        for (int k = 0; k < layout.points; ++k) {
          const double d =
              std::min(cap, std::hypot(e[2 * k] - v[2 * k], e[2 * k + 1] - v[2 * k + 1]));
          for (double* near : {near_e, near_v})
            if (d < near[0]) near[0] = d, near[1] = k / last;
        }
      }
    }
  }
  for (int j = 0; j < m; ++j) {
    const Track* v = slot[static_cast<std::size_t>(j)];
    const bool have = v != nullptr;
    t.mask.push_back(have ? 1.0 : 0.0);
    // H-CtRL's current state: position, speed, heading (relative), validity
    double lx = 0, ly = 0, speed = 0, dyaw = 0;
    if (have && !v->x.empty() && !v->y.empty()) {
      local(v->x[0], v->y[0], lx, ly);
      if (!v->speed.empty()) speed = v->speed[0] / layout.scale_m;
      if (!v->yaw.empty()) dyaw = std::remainder(v->yaw[0] - ego.yaw, 2 * M_PI) / M_PI;
    }
    t.flat.insert(t.flat.end(), {lx, ly, speed, dyaw, have ? 1.0 : 0.0});
  }
  t.flat.push_back(ego.speed / layout.scale_m);
  return t;
}

ObsBatch batch_of_one(const Transition& t, int actions) {
  const std::vector<const Transition*> v{&t};
  const int m = static_cast<int>(t.mask.size());
  return make_batch(v, false, actions, m, static_cast<int>(t.ego.size()) / actions,
                    static_cast<int>(t.flat.size()));
}

std::unique_ptr<DiscreteSac> make_agent(const std::string& kind, const ObservationLayout& layout,
                                        int hidden, const SacConfig& config) {
  std::unique_ptr<Net> pi, q;
  if (kind == "iahrl") {
    AttentionShape s;
    s.n = layout.actions;
    s.m = layout.vehicles;
    s.D = layout.token_size();
    s.hidden = hidden;
    pi = make_attention_net(s, config.seed * 2 + 1, config.precision);
    q = make_attention_net(s, config.seed * 2 + 2, config.precision);
  } else if (kind == "hctrl") {
    pi = make_mlp_net(layout.flat_size(), hidden, layout.actions, config.seed * 2 + 1,
                      config.precision);
    q = make_mlp_net(layout.flat_size(), hidden, layout.actions, config.seed * 2 + 2,
                     config.precision);
  } else {
    throw std::invalid_argument("policy must be iahrl or hctrl (got '" + kind + "')");
  }
  return std::make_unique<DiscreteSac>(config, std::move(pi), std::move(q), layout.actions);
}

}  // namespace iahrl::decision
