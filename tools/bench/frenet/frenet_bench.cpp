// Planning-cycle time of the Frenet imagination: all n behaviours (n = 2: go, yield; n = 3:
// change lane, keep fast, keep slow) against 5 predicted vehicles, over random scenes, and the
// candidates available and checked per cycle. One core, no DDS.
//
//   iahrl_bench_frenet [--scenes N] [--seed S]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "planner.hpp"

using namespace iahrl::imagination;

namespace {

Reference straight() {
  Reference r;
  for (double s = 0; s <= 300; s += 0.5) {
    r.s.push_back(s);
    r.x.push_back(s);
    r.y.push_back(0);
    r.yaw.push_back(0);
    r.curvature.push_back(0);
  }
  return r;
}

double pct(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  int scenes = 2000;
  uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scenes") && i + 1 < argc) {
      scenes = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: %s [--scenes N] [--seed S]\n", argv[0]);
      return 2;
    }
  }
  const FrenetFrame frame(straight());
  const BehaviourPlanner planner(PlannerConfig{});
  std::printf(
      "| n | scenes | cycle median (ms) | cycle p99 (ms) | candidates per action (min) | checked "
      "per cycle (median) | checked per cycle (p99) | infeasible behaviours |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (uint32_t n : {2u, 3u}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> ms, checked;
    uint64_t min_total = ~0ULL, infeasible = 0;
    for (int k = 0; k < scenes; ++k) {
      PlanInput in;
      in.frame = &frame;
      in.ego = {20, 0, 0, 8 * u(rng), 0, 0};
      in.target_speed_mps = 8.33;
      in.s_stop = 60;
      in.target_d_m = 3.2;
      while (in.obstacles.size() <
             5) {  // 5 vehicles within 40 m, any heading, 0-10 m/s, not touching the ego
        const double x = 20 + 80 * u(rng) - 40, y = 16 * u(rng) - 8,
                     yaw = 2 * iahrl::driving::kPi * u(rng);
        if (std::hypot(x - 21.45, y) < 7.0) continue;
        const double speed = 10 * u(rng);
        Obstacle o;
        o.dt_s = 0.5;
        for (int p = 0; p < 6; ++p) {
          o.x.push_back(x + speed * std::cos(yaw) * 0.5 * p);
          o.y.push_back(y + speed * std::sin(yaw) * 0.5 * p);
          o.yaw.push_back(yaw);
        }
        in.obstacles.push_back(o);
      }
      uint64_t c = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (uint32_t a = 0; a < n; ++a) {
        const Behaviour b = planner.plan(action_of(a, n), in);
        c += b.candidates_checked;
        min_total = std::min<uint64_t>(min_total, b.candidates_total);
        infeasible += b.feasible ? 0 : 1;
      }
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      checked.push_back(static_cast<double>(c));
    }
    std::printf("| %u | %d | %.3f | %.3f | %llu | %.0f | %.0f | %.1f%% |\n", n, scenes,
                pct(ms, 0.5), pct(ms, 0.99), static_cast<unsigned long long>(min_total),
                pct(checked, 0.5), pct(checked, 0.99),
                100.0 * static_cast<double>(infeasible) / (static_cast<double>(scenes) * n));
  }
  return 0;
}
