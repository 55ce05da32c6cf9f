// Planning-cycle time of the Frenet imagination: all n behaviours (n = 2: go, yield; n = 3:
// change lane, keep fast, keep slow) against 5 predicted vehicles, over random scenes, and the
// candidates available and checked per cycle. The planner with fast rejection (witness samples)
// against the reference scan (every candidate checked sample by sample) on the same scenes in
// the same run; their chosen behaviours must be identical (exit status 1 otherwise). One core,
// no DDS.
//
//   iahrl_bench_frenet [--scenes N] [--seed S] [--only fast|reference]
//                      [--fallback stop|longest_safe]  (both planners' fallback, default stop)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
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

// FNV-1a over the bits of a chosen behaviour: equal digests, equal trajectories.
void digest(uint64_t& h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ULL;
}
void digest(uint64_t& h, const Behaviour& b) {
  digest(h, &b.feasible, sizeof b.feasible);
  digest(h, &b.cost, sizeof b.cost);
  for (const std::vector<double>* v : {&b.x, &b.y, &b.yaw, &b.speed, &b.accel, &b.curvature,
                                       &b.zeta_x, &b.zeta_y, &b.zeta_yaw, &b.zeta_speed})
    digest(h, v->data(), v->size() * sizeof(double));
}

double pct(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  int scenes = 2000;
  uint64_t seed = 1;
  std::string only;  // "fast" or "reference": run one side only (for a profiler)
  PlannerConfig::Fallback fallback = PlannerConfig::Fallback::kStop;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scenes") && i + 1 < argc) {
      scenes = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc &&
               (!std::strcmp(argv[i + 1], "fast") || !std::strcmp(argv[i + 1], "reference"))) {
      only = argv[++i];
    } else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (!std::strcmp(argv[i], "--fallback") && i + 1 < argc &&
               fallback_of(argv[i + 1], fallback)) {
      ++i;
    } else {
      std::fprintf(stderr,
                   "usage: %s [--scenes N] [--seed S] [--only fast|reference] "
                   "[--fallback stop|longest_safe]\n",
                   argv[0]);
      return 2;
    }
  }
  const FrenetFrame frame(straight());
  PlannerConfig fast_config;
  fast_config.fallback = fallback;
  PlannerConfig reference_config = fast_config;
  reference_config.fast_rejection = false;
  const BehaviourPlanner fast(fast_config), reference(reference_config);
  std::printf(
      "| n | scenes | cycle median (ms) | cycle p99 (ms) | reference median (ms) | reference p99 "
      "(ms) | p99 ratio | candidates per action (min) | checked per cycle (median) | checked "
      "per cycle (p99) | samples tested per cycle (p99), reference | infeasible behaviours |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  bool same = true;
  for (uint32_t n : {2u, 3u}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> ms, ref_ms, checked, tested, ref_tested;
    uint64_t min_total = ~0ULL, infeasible = 0, h = 14695981039346656037ULL;
    uint64_t h_ref = h;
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
      // Both planners on the scene, alternating which goes first (the same load on both).
      for (int pass = 0; pass < 2; ++pass) {
        const bool is_ref = (pass == 0) == (k % 2 == 0);
        if (!only.empty() && (only == "reference") != is_ref) continue;
        const BehaviourPlanner& planner = is_ref ? reference : fast;
        uint64_t c = 0, t = 0;
        std::vector<Behaviour> out(n);
        PlanInput cycle = in;
        const auto t0 = std::chrono::steady_clock::now();
        // as the component plans: keep fast first, its plan offered to the lane change's hold
        for (uint32_t a : n == 3 ? std::vector<uint32_t>{1, 0, 2} : std::vector<uint32_t>{0, 1}) {
          out[a] = planner.plan(action_of(a, n), cycle);
          if (n == 3 && a == 1) cycle.keep_fast = &out[1];
        }
        const double dt =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        for (const Behaviour& b : out) {
          c += b.candidates_checked;
          t += b.samples_tested;
          digest(is_ref ? h_ref : h, b);
          if (is_ref) continue;
          min_total = std::min<uint64_t>(min_total, b.candidates_total);
          infeasible += b.feasible ? 0 : 1;
        }
        (is_ref ? ref_ms : ms).push_back(dt);
        (is_ref ? ref_tested : tested).push_back(static_cast<double>(t));
        if (!is_ref) checked.push_back(static_cast<double>(c));
      }
    }
    std::fprintf(stderr, "n = %u: digest of the chosen behaviours %016llx (reference %016llx)\n", n,
                 static_cast<unsigned long long>(h), static_cast<unsigned long long>(h_ref));
    same = same && h == h_ref;
    std::printf(
        "| %u | %d | %.3f | %.3f | %.3f | %.3f | %.1f | %llu | %.0f | %.0f | %.0f, %.0f | %.1f%% "
        "|\n",
        n, scenes, pct(ms, 0.5), pct(ms, 0.99), pct(ref_ms, 0.5), pct(ref_ms, 0.99),
        pct(ref_ms, 0.99) / pct(ms, 0.99), static_cast<unsigned long long>(min_total),
        pct(checked, 0.5), pct(checked, 0.99), pct(tested, 0.99), pct(ref_tested, 0.99),
        100.0 * static_cast<double>(infeasible) / (static_cast<double>(scenes) * n));
  }
  if (!same && only.empty()) {
    std::fprintf(stderr, "error: fast rejection chose other behaviours than the reference scan\n");
    return 1;
  }
  if (only.empty())
    std::printf("\nThe same behaviours chosen with and without fast rejection in every scene.\n");
  return 0;
}
