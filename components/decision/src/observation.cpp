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
  // point k of a track, the last one standing in for the missing (zeros when it has none)
  auto points = [&](const Track& tr, std::vector<double>& out) {
    const int count = static_cast<int>(std::min(tr.x.size(), tr.y.size()));
    for (int k = 0; k < layout.points; ++k) {
      const int kk = std::min(k, count - 1);
      double lx = 0, ly = 0;
      if (kk >= 0)
        local(tr.x[static_cast<std::size_t>(kk)], tr.y[static_cast<std::size_t>(kk)], lx, ly);
      out.push_back(lx);
      out.push_back(ly);
    }
  };
  t.ego.reserve(static_cast<std::size_t>(layout.actions * layout.points * 2));
  for (int i = 0; i < layout.actions; ++i) {
    if (i < static_cast<int>(behaviours.size()))
      points(behaviours[static_cast<std::size_t>(i)], t.ego);
    else
      t.ego.insert(t.ego.end(), static_cast<std::size_t>(layout.points * 2), 0.0);
  }
  for (int j = 0; j < layout.vehicles; ++j) {
    const Track* v =
        j < static_cast<int>(vehicles.size()) ? &vehicles[static_cast<std::size_t>(j)] : nullptr;
    const bool have = v && v->valid;
    t.mask.push_back(have ? 1.0 : 0.0);
    if (have)
      points(*v, t.veh);
    else
      t.veh.insert(t.veh.end(), static_cast<std::size_t>(layout.points * 2), 0.0);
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
    s.D = 2 * layout.points;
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
