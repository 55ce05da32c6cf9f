// The learning stack's speed: the time of one discrete-SAC update (batch 128) of the IAHRL
// attention network and of the H-CtRL MLP, ours (Eigen, hand-written backward) against the same
// update in PyTorch measured in the same run (tools/bench/train/torch_update.py, one thread,
// double precision like ours, and float32; the best of three runs of each); and the end-to-end
// environment steps per second of the whole graph while training (SUMO, route, prediction,
// imagination, SAC, controller in one container, through `iahrl launch`).
// --security: instead, the training graph in two containers (SUMO | the rest), without and with
// DDS Security (a keystore made for the run; Enforce, everything encrypted and signed), and the
// ratio: what security costs where samples cross processes.
//
//   iahrl_bench_train [--updates N] [--steps N] [--task T] [--security]   (--steps 0: no graph)

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "../bench_launch.hpp"
#include "nets.hpp"
#include "sac.hpp"

using namespace iahrl::decision;

namespace {

double median_update_ms(bool attention, int updates, Precision precision) {
  SacConfig c;
  c.batch = 128;
  c.replay = 4096;
  c.warmup = 0;
  AttentionShape s;
  std::unique_ptr<Net> pi =
      attention ? make_attention_net(s, 1, precision) : make_mlp_net(26, 64, 2, 1, precision);
  std::unique_ptr<Net> q =
      attention ? make_attention_net(s, 2, precision) : make_mlp_net(26, 64, 2, 2, precision);
  DiscreteSac sac(c, std::move(pi), std::move(q), 2);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  for (int k = 0; k < 2048; ++k) {
    Transition t;
    for (int i = 0; i < 2 * 12; ++i) t.ego.push_back(g(rng)), t.ego2.push_back(g(rng));
    for (int i = 0; i < 5 * 12; ++i) t.veh.push_back(g(rng)), t.veh2.push_back(g(rng));
    for (int i = 0; i < 5; ++i) t.mask.push_back(g(rng) > -0.5), t.mask2.push_back(1.0);
    for (int i = 0; i < 26; ++i) t.flat.push_back(g(rng)), t.flat2.push_back(g(rng));
    t.action = k % 2;
    t.reward = g(rng);
    t.steps = 30;
    sac.add(std::move(t));
  }
  std::vector<double> ms;
  for (int k = 0; k < updates + 3; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    sac.update();
    if (k >= 3)
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

double torch_ms(const char* kind, int updates, const char* dtype) {
  const std::string script = std::string(IAHRL_SOURCE_DIR) + "/tools/bench/train/torch_update.py";
  const std::string cmd =
      "GLIBC_TUNABLES=glibc.malloc.trim_threshold=4294967295:glibc.malloc.mmap_threshold=33554432 "
      "/usr/bin/python3 " +
      script + " " + kind + " " + std::to_string(updates + 3) + " " + dtype + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[128] = {0};
  const bool ok = std::fgets(buf, sizeof buf, p) != nullptr;
  const int rc = pclose(p);
  return ok && rc == 0 ? std::atof(buf) : -1;
}

// The training graph for `steps` environment steps, in one container or two (SUMO alone, the
// rest in the other); seconds with start-up, negative when the launch failed.
double train_graph(const std::filesystem::path& dir, const std::string& task, long steps,
                   bool two_containers) {
  const auto bringup = dir / "train.yaml";
  std::filesystem::remove(dir / "p.ckpt");
  std::ofstream y(bringup);
  y << "containers:\n  - name: " << (two_containers ? "simulation" : "train")
    << "\n    threads: 2\n    components:\n"
    << "      - {plugin: sim::SumoBridge, name: sim, params: {task: " << task
    << (two_containers ? ", wait_for_ego_readers: 4" : "") << "}}\n";  // the stack's 4
  if (two_containers) y << "  - name: stack\n    threads: 2\n    components:\n";
  y << "      - {plugin: route::OmplRoutePlanner, name: route}\n"
    << "      - {plugin: perception::Predictor, name: predictor}\n"
    << "      - {plugin: imagination::FrenetImagination, name: imagination}\n"
    << "      - plugin: decision::AttentionSac\n        name: decision\n"
    << "        params: {policy: iahrl, mode: train, actions: " << (task == "lane_change" ? 3 : 2)
    << ", train_steps: " << steps << ", resume: false, checkpoint: " << (dir / "p.ckpt").string()
    << ", sac: {warmup: 128}}\n"
    << "      - plugin: control::PidController\n        name: controller\n"
    << "        params: {speed: {kp: 1.5, ki: 0.3, kd: 0.0}, lookahead_min_m: "
       "3.0, lookahead_time_s: 0.6}\n";
  y.close();
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = bench::launch(bringup, dir / "train.log", 1200);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc != 0)
    std::fprintf(stderr, "launch failed (exit %d): see %s\n", rc, (dir / "train.log").c_str());
  return rc == 0 ? s : -1;
}

// End to end: the training graph's steps per second (one container), or with `security` the
// two-container graph without and with DDS Security and their ratio.
int train_table(const std::string& task, long steps, bool security) {
  bench::isolate("97");
  const auto dir = std::filesystem::temp_directory_path() / "iahrl_bench_train";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::printf(
      "\n| graph | task | environment steps | seconds (with start-up) | steps/s "
      "|\n|---|---|---:|---:|---:|\n");
  auto row = [&](const char* name, double s) {
    if (s < 0) {
      std::printf("| %s | %s | %ld | failed | - |\n", name, task.c_str(), steps);
    } else {
      std::printf("| %s | %s | %ld | %.1f | %.0f |\n", name, task.c_str(), steps, s,
                  static_cast<double>(steps) / s);
    }
    std::fflush(stdout);
  };
  if (!security) {
    const double s = train_graph(dir, task, steps, false);
    row("training IAHRL, one container", s);
    return s < 0 ? 1 : 0;
  }
  const auto keystore = dir / "keystore";
  if (!bench::make_keystore(keystore)) return 1;
  bench::use_security({});
  const double off = train_graph(dir, task, steps, true);
  row("training IAHRL, two containers, security off", off);
  bench::use_security(keystore);
  const double on = train_graph(dir, task, steps, true);
  bench::use_security({});
  row("training IAHRL, two containers, security on", on);
  if (off > 0 && on > 0) std::printf("\nsteps/s with security / without: %.2f\n", off / on);
  return off > 0 && on > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  int updates = 30;
  long steps = 6000;
  std::string task = "four_way";
  bool security = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--updates") && i + 1 < argc) {
      updates = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) {
      steps = std::atol(argv[++i]);
    } else if (!std::strcmp(argv[i], "--task") && i + 1 < argc) {
      task = argv[++i];
    } else if (!std::strcmp(argv[i], "--security")) {
      security = true;
    } else {
      std::fprintf(stderr, "usage: %s [--updates N] [--steps N] [--task T] [--security]\n",
                   argv[0]);
      return 2;
    }
  }
  if (security) return train_table(task, steps, true);
  std::printf(
      "| network | ours, float64 (ms / update) | ours, float32 | PyTorch float64 | PyTorch "
      "float32 | ours float64 / float32 | PyTorch float64 / ours float64 | PyTorch float32 / "
      "ours float32 |\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const bool attention : {true, false}) {
    const char* name = attention ? "IAHRL attention" : "H-CtRL MLP";
    // the best of three runs of each (DESIGN.md: the run-to-run noise of this machine)
    double o64 = 1e18, o32 = 1e18, r64 = 1e18, r32 = 1e18;
    for (int run = 0; run < 3; ++run) {
      o64 = std::min(o64, median_update_ms(attention, updates, Precision::kFloat64));
      o32 = std::min(o32, median_update_ms(attention, updates, Precision::kFloat32));
      r64 = std::min(r64, torch_ms(attention ? "attention" : "mlp", updates, "float64"));
      r32 = std::min(r32, torch_ms(attention ? "attention" : "mlp", updates, "float32"));
    }
    if (r64 > 0 && r32 > 0) {
      std::printf("| %s | %.2f | %.2f | %.2f | %.2f | %.2fx | %.1fx | %.1fx |\n", name, o64, o32,
                  r64, r32, o64 / o32, r64 / o64, r32 / o32);
    } else {
      std::printf(
          "| %s | %.2f | %.2f | (python3-torch missing: tools/quickstart.sh extras) | | %.2fx | | "
          "|\n",
          name, o64, o32, o64 / o32);
    }
    std::fflush(stdout);
  }

  if (steps <= 0) return 0;  // --steps 0: the updates alone
  return train_table(task, steps, false);
}
