// Per-edge latency of plain samples, 1 KiB to 4 MiB, between components in one container and
// in two containers (processes), with loans and with copies, reliable and best effort; and a
// three-component chain. Every run is a real bringup started with `iahrl launch`, loopback only.
// Prints Markdown tables of the median one-way latency (µs) and the 4 MiB / 1 KiB ratio.
// --security: instead, every placement and reliability with loans, without and with DDS Security
// (a keystore made for the run; Enforce, discovery, liveliness, metadata and data encrypted,
// every message signed), alternating, and the ratio of the two per size.
//
// usage: iahrl_bench_hop_latency [--samples N] [--period-us P] [--sizes 1K,4M,...] [--security]

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../bench_launch.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  double median = 0, p90 = 0, p99 = 0;
  int arrived = 0, sent = 0;  // samples measured of those sent (after the warm-up)
  bool ok = false;
};

struct Config {
  bool two_containers;
  bool reliable;
  bool loan;
};

std::string yes(bool b) { return b ? "true" : "false"; }

// Writes the bringup of one measurement and runs it; returns the sink's statistics.
Result run(const fs::path& dir, const std::string& size, const Config& c, int samples,
           int period_us, bool chain) {
  const fs::path result = dir / "result.txt";
  fs::remove(result);
  const std::string common = "reliable: " + yes(c.reliable);
  std::ostringstream y;
  y << "localhost_only: true\ncontainers:\n  - name: " << (c.two_containers ? "source" : "bench")
    << "\n    components:\n"
    << "      - plugin: bench::Source" << size << "\n        name: source\n"
    << "        params: {period_us: " << period_us << ", count: " << samples
    << ", loan: " << yes(c.loan) << ", " << common << "}\n"
    << "        remap: {~/out: /hop0}\n";
  std::string sink_in = "/hop0";
  if (chain) {
    y << "      - plugin: bench::Relay" << size << "\n        name: relay\n"
      << "        params: {" << common << "}\n        remap: {~/in: /hop0, ~/out: /hop1}\n";
    sink_in = "/hop1";
  }
  if (c.two_containers) y << "  - name: sink\n    components:\n";
  y << "      - plugin: bench::Sink" << size << "\n        name: sink\n"
    << "        params: {count: " << samples << ", copy: " << yes(!c.loan) << ", " << common
    << ", result_file: " << result.string() << "}\n"
    << "        remap: {~/in: " << sink_in << "}\n";
  const fs::path bringup = dir / "bench.yaml";
  std::ofstream(bringup) << y.str();
  const int rc = bench::launch(bringup, dir / "launch.log", 120);
  Result r;
  std::ifstream in(result);
  double mn = 0, mx = 0, n = 0;
  if (rc == 0 && (in >> r.median >> r.p90 >> r.p99 >> mn >> mx >> n)) r.ok = true;
  r.arrived = static_cast<int>(n);
  r.sent = samples;
  if (!r.ok) {
    std::fprintf(stderr, "run failed (size %s, exit %d); log:\n", size.c_str(), rc);
    std::ifstream log(dir / "launch.log");
    std::string line;
    while (std::getline(log, line)) std::fprintf(stderr, "  %s\n", line.c_str());
  }
  return r;
}

std::string cell(const Result& r) {
  if (!r.ok) return "failed";
  char buf[96];
  if (r.arrived < r.sent) {  // some never arrived: the statistics are of those that did
    std::snprintf(buf, sizeof(buf), "%.1f (%.0f), %d of %d arrived", r.median, r.p99, r.arrived,
                  r.sent);
  } else {
    std::snprintf(buf, sizeof(buf), "%.1f (%.0f)", r.median, r.p99);
  }
  return buf;
}

// --security: per placement and reliability (loans), a row without security, one with, and
// their ratio; each size measured off and then on, back to back.
int security_table(const fs::path& dir, const std::vector<std::string>& sizes, int samples,
                   int period_us) {
  const fs::path keystore = dir / "keystore";
  if (!bench::make_keystore(keystore)) return 1;
  std::printf(
      "hop latency without and with DDS Security (Enforce; discovery, liveliness, metadata and "
      "data encrypted, messages signed): median one-way µs (p99), loans, %d samples every %d µs, "
      "domain %s, loopback only\n\n| placement | reliability | security |",
      samples, period_us, std::getenv("ROS_DOMAIN_ID"));
  for (const auto& s : sizes) std::printf(" %s |", s.c_str());
  std::printf("\n|---|---|---|");
  for (std::size_t i = 0; i < sizes.size(); ++i) std::printf("---:|");
  std::printf("\n");
  std::fflush(stdout);
  int failures = 0;
  for (bool two : {false, true}) {
    for (bool reliable : {true, false}) {
      const Config c{two, reliable, true};
      std::vector<Result> off, on;
      for (const auto& s : sizes) {
        bench::use_security({});
        off.push_back(run(dir, s, c, samples, period_us, false));
        bench::use_security(keystore);
        on.push_back(run(dir, s, c, samples, period_us, false));
        bench::use_security({});
        failures += !off.back().ok + !on.back().ok;
      }
      const char* placement = two ? "two containers" : "one container";
      const char* rel = reliable ? "reliable" : "best effort";
      for (const auto* row : {&off, &on}) {
        std::printf("| %s | %s | %s |", placement, rel, row == &off ? "off" : "on");
        for (const Result& r : *row) std::printf(" %s |", cell(r).c_str());
        std::printf("\n");
      }
      std::printf("| %s | %s | on / off |", placement, rel);
      for (std::size_t i = 0; i < sizes.size(); ++i) {
        if (off[i].ok && on[i].ok) {
          std::printf(" %.2f |", on[i].median / off[i].median);
        } else {
          std::printf(" - |");
        }
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  int samples = 300, period_us = 4000;
  bool security = false;
  std::vector<std::string> sizes = {"1K", "4K", "16K", "64K", "256K", "1M", "4M"};
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--security") {
      security = true;
      --i;
    } else if (i + 1 >= argc) {
      std::fprintf(stderr, "%s: %s needs a value\n", argv[0], a.c_str());
      return 2;
    } else if (a == "--samples") {
      samples = std::atoi(argv[i + 1]);
    } else if (a == "--period-us") {
      period_us = std::atoi(argv[i + 1]);
    } else if (a == "--sizes") {
      sizes.clear();
      std::stringstream s(argv[i + 1]);
      for (std::string x; std::getline(s, x, ',');) sizes.push_back(x);
    } else {
      std::fprintf(stderr, "usage: %s [--samples N] [--period-us P] [--sizes 1K,4M] [--security]\n",
                   argv[0]);
      return 2;
    }
  }
  // Benchmark traffic stays on this machine, on its own domain.
  bench::isolate("201");
  const fs::path dir =
      fs::temp_directory_path() / ("iahrl_hop_latency_" + std::to_string(getpid()));
  fs::create_directories(dir);
  if (security) {
    const int failures = security_table(dir, sizes, samples, period_us);
    fs::remove_all(dir);
    return failures == 0 ? 0 : 1;
  }

  std::printf(
      "hop latency: median one-way µs (p99), %d samples every %d µs, domain %s, "
      "loopback only\n\n",
      samples, period_us, std::getenv("ROS_DOMAIN_ID"));
  std::printf("| placement | reliability | transfer |");
  for (const auto& s : sizes) std::printf(" %s |", s.c_str());
  std::printf(" %s / %s |\n|---|---|---|", sizes.back().c_str(), sizes.front().c_str());
  for (std::size_t i = 0; i <= sizes.size(); ++i) std::printf("---:|");
  std::printf("\n");
  std::fflush(stdout);
  int failures = 0;
  for (bool two : {false, true}) {
    for (bool reliable : {true, false}) {
      for (bool loan : {true, false}) {
        const Config c{two, reliable, loan};
        std::printf("| %s | %s | %s |", two ? "two containers" : "one container",
                    reliable ? "reliable" : "best effort", loan ? "loan" : "copy");
        std::fflush(stdout);
        std::vector<Result> row;
        for (const auto& s : sizes) {
          row.push_back(run(dir, s, c, samples, period_us, false));
          failures += !row.back().ok;
          std::printf(" %s |", cell(row.back()).c_str());
          std::fflush(stdout);
        }
        if (row.front().ok && row.back().ok) {
          std::printf(" %.2f |\n", row.back().median / row.front().median);
        } else {
          std::printf(" - |\n");
        }
      }
    }
  }

  std::printf(
      "\nthree-component chain (source -> relay -> sink, one container, loans): "
      "end-to-end median µs (p99)\n\n| reliability | %s | %s |\n|---|---:|---:|\n",
      sizes.front().c_str(), sizes.back().c_str());
  for (bool reliable : {true, false}) {
    const Config c{false, reliable, true};
    const Result a = run(dir, sizes.front(), c, samples, period_us, true);
    const Result b = run(dir, sizes.back(), c, samples, period_us, true);
    failures += !a.ok + !b.ok;
    std::printf("| %s | %s | %s |\n", reliable ? "reliable" : "best effort", cell(a).c_str(),
                cell(b).c_str());
  }
  fs::remove_all(dir);
  return failures == 0 ? 0 : 1;
}
