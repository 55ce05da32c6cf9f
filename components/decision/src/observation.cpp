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
  const auto D = static_cast<std::size_t>(2 * layout.points);
  const int n = layout.actions, m = layout.vehicles;
  // every token's points first (zeros for a behaviour without points and for padding)
  std::vector<std::vector<double>> ego_pts(static_cast<std::size_t>(n)),
      veh_pts(static_cast<std::size_t>(m));
  std::vector<bool> ego_have(static_cast<std::size_t>(n), false);
  for (int i = 0; i < n; ++i) {
    auto& out = ego_pts[static_cast<std::size_t>(i)];
    if (i < static_cast<int>(behaviours.size())) {
      const Track& b = behaviours[static_cast<std::size_t>(i)];
      ego_have[static_cast<std::size_t>(i)] = !b.x.empty() && !b.y.empty();
      points(b, out);
    } else {
      out.assign(D, 0.0);
    }
  }
  for (int j = 0; j < m; ++j) {
    const Track* v =
        j < static_cast<int>(vehicles.size()) ? &vehicles[static_cast<std::size_t>(j)] : nullptr;
    const bool have = v && v->valid;
    t.mask.push_back(have ? 1.0 : 0.0);
    auto& out = veh_pts[static_cast<std::size_t>(j)];
    if (have)
      points(*v, out);
    else
      out.assign(D, 0.0);
  }
  // the clearance of every pair: the least distance at the same k and that k
  const double cap = ObservationLayout::kClearanceCapM / layout.scale_m;
  const double last = std::max(1, layout.points - 1);
  struct Near {
    double d, k;
  };
  std::vector<Near> ego_near(static_cast<std::size_t>(n), {cap, 1.0}),
      veh_near(static_cast<std::size_t>(m), {cap, 1.0});
  if (layout.clearance) {
    for (int i = 0; i < n; ++i) {
      if (!ego_have[static_cast<std::size_t>(i)]) continue;
      const auto& e = ego_pts[static_cast<std::size_t>(i)];
      for (int j = 0; j < m; ++j) {
        if (t.mask[static_cast<std::size_t>(j)] == 0.0) continue;
        const auto& v = veh_pts[static_cast<std::size_t>(j)];
        for (int k = 0; k < layout.points; ++k) {
          const auto x = static_cast<std::size_t>(2 * k);
          const double d = std::min(cap, std::hypot(e[x] - v[x], e[x + 1] - v[x + 1]));
          auto closer = [&](Near& a) {
            if (d < a.d) a = {d, k / last};
          };
          closer(ego_near[static_cast<std::size_t>(i)]);
          closer(veh_near[static_cast<std::size_t>(j)]);
        }
      }
    }
  }
  const auto token_size = static_cast<std::size_t>(layout.token_size());
  t.ego.reserve(static_cast<std::size_t>(n) * token_size);
  for (int i = 0; i < n; ++i) {
    const auto& e = ego_pts[static_cast<std::size_t>(i)];
    t.ego.insert(t.ego.end(), e.begin(), e.end());
    if (!layout.clearance) continue;
    const Near c = ego_have[static_cast<std::size_t>(i)] ? ego_near[static_cast<std::size_t>(i)]
                                                         : Near{0.0, 0.0};
    t.ego.insert(t.ego.end(), {c.d, c.k});
  }
  t.veh.reserve(static_cast<std::size_t>(m) * token_size);
  for (int j = 0; j < m; ++j) {
    const auto& v = veh_pts[static_cast<std::size_t>(j)];
    t.veh.insert(t.veh.end(), v.begin(), v.end());
    const bool have = t.mask[static_cast<std::size_t>(j)] != 0.0;
    if (layout.clearance) {
      const Near c = have ? veh_near[static_cast<std::size_t>(j)] : Near{0.0, 0.0};
      t.veh.insert(t.veh.end(), {c.d, c.k});
    }
    const Track* v_track =
        j < static_cast<int>(vehicles.size()) ? &vehicles[static_cast<std::size_t>(j)] : nullptr;
    // H-CtRL's current state: position, speed, heading (relative), validity
    double lx = 0, ly = 0, speed = 0, dyaw = 0;
    if (have && !v_track->x.empty() && !v_track->y.empty()) {
      local(v_track->x[0], v_track->y[0], lx, ly);
      if (!v_track->speed.empty()) speed = v_track->speed[0] / layout.scale_m;
      if (!v_track->yaw.empty()) dyaw = std::remainder(v_track->yaw[0] - ego.yaw, 2 * M_PI) / M_PI;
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
