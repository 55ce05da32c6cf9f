// Steps per second of the SUMO environment alone (no DDS), per task, on libsumo, and the share
// of the step time spent inside SUMO calls vs our code (ego model, boxes, reward, bookkeeping).
//
//   iahrl_bench_sim_steps [--steps N] [--driver model|sumo|both] [--task NAME] [--memory K]
//
// The model driver follows the task's route centreline at 6 m/s with the tracking controller
// (what control::PidController does in the graph); the sumo driver is the SUMO baseline.
// --memory K prints, every K episodes, the process's resident memory and the bytes the C heap
// holds for live allocations (mallinfo2): where the first grows and the second does not, memory
// is kept by the allocator, not leaked.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <malloc.h>
#include <unistd.h>
#include <string>
#include <vector>

#include "sumo_env.hpp"
#include "tracking_controller.hpp"

using namespace iahrl;

namespace {

uint64_t memory_every = 0;

double resident_mib() {
  std::ifstream f("/proc/self/statm");
  unsigned long long size = 0, resident = 0;
  f >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1048576.0;
}

void print_memory(uint64_t episodes, uint64_t steps) {
  const struct mallinfo2 m = mallinfo2();
  std::fprintf(stderr, "memory: episodes %llu steps %llu resident %.1f MiB heap in use %.1f MiB\n",
               static_cast<unsigned long long>(episodes), static_cast<unsigned long long>(steps),
               resident_mib(), static_cast<double>(m.uordblks + m.hblkhd) / 1048576.0);
}

struct Row {
  std::string task, driver;
  uint64_t steps = 0, episodes = 0;
  double step_s = 0, reset_s = 0, in_sumo_s = 0;
};

Row run(const std::string& task, sim::EgoDriver driver, uint64_t target_steps) {
  sim::EnvConfig cfg;
  cfg.task = sim::find_task(task).value();
  cfg.reward = sim::reward_for(cfg.task);
  cfg.ego_driver = driver;
  sim::SumoEnv env(cfg);
  control::ControllerConfig ccfg;
  control::TrackingController ctl(ccfg);
  Row row{task, driver == sim::EgoDriver::kModel ? "model" : "sumo"};
  using clock = std::chrono::steady_clock;
  uint64_t seed = 0;
  while (row.steps < target_steps) {
    const auto r0 = clock::now();
    env.reset(seed++);
    row.reset_s += std::chrono::duration<double>(clock::now() - r0).count();
    ++row.episodes;
    if (memory_every && row.episodes % memory_every == 0) print_memory(row.episodes, row.steps);
    ctl.reset();
    // the route's centreline as the trajectory to follow
    control::Trajectory path;
    for (int64_t li : env.task().route_lanes) {
      const auto& c = env.lanes()[static_cast<std::size_t>(li)].centre;
      for (std::size_t i = 0; i < c.x.size(); ++i) {
        path.x.push_back(c.x[i]);
        path.y.push_back(c.y[i]);
        path.speed.push_back(6.0);
        path.accel.push_back(0.0);
      }
    }
    const auto before = env.timing();
    sim::StepOutcome out;
    const auto t0 = clock::now();
    while (!out.done && row.steps < target_steps) {
      const driving::Actuation u = ctl.update(env.ego().kin, path, cfg.step_s).command;
      out = env.step(u);
      ++row.steps;
    }
    row.step_s += std::chrono::duration<double>(clock::now() - t0).count();
    row.in_sumo_s += std::chrono::duration<double>(env.timing().in_sumo - before.in_sumo).count();
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  uint64_t steps = 20000;
  std::string drivers = "both";
  std::string only_task;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) {
      steps = std::strtoull(argv[++i], nullptr, 10);
    } else if (!std::strcmp(argv[i], "--driver") && i + 1 < argc) {
      drivers = argv[++i];
    } else if (!std::strcmp(argv[i], "--task") && i + 1 < argc) {
      only_task = argv[++i];
      if (!sim::find_task(only_task)) {
        std::fprintf(stderr, "no task %s\n", only_task.c_str());
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--memory") && i + 1 < argc) {
      memory_every = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--steps N] [--driver model|sumo|both] [--task NAME] [--memory K]\n",
                   argv[0]);
      return 2;
    }
  }
  std::printf(
      "| task | ego driver | vehicles | steps | episodes | steps/s (step only) | steps/s (with "
      "resets) | in SUMO | our code |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& task : sim::task_names()) {
    if (!only_task.empty() && task != only_task) continue;
    for (const char* d : {"model", "sumo"}) {
      if (drivers != "both" && drivers != d) continue;
      const Row r =
          run(task, std::strcmp(d, "sumo") ? sim::EgoDriver::kModel : sim::EgoDriver::kSumo, steps);
      const double sumo_share = r.in_sumo_s / r.step_s;
      std::printf("| %s | %s | %d | %llu | %llu | %.0f | %.0f | %.0f%% | %.0f%% |\n",
                  r.task.c_str(), r.driver.c_str(), sim::find_task(task)->spawn_count,
                  static_cast<unsigned long long>(r.steps),
                  static_cast<unsigned long long>(r.episodes), r.steps / r.step_s,
                  r.steps / (r.step_s + r.reset_s), 100 * sumo_share, 100 * (1 - sumo_share));
      std::fflush(stdout);
    }
  }
  return 0;
}
