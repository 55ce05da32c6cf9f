// Sustained recording throughput: a flood container publishes N samples as fast as a reliable
// keep-all writer takes them and recorder::McapRecorder writes them to a bag, either in a
// container of its own (placement "separate": the path of `iahrl bag record` and of a recorder
// container) or in the flood's container (placement "same": the path of `iahrl launch --record`).
// Every run is a real bringup through `iahrl launch`, loopback only. The bag is then read back:
// "lost" counts samples published but not recorded; "received" is the span of the messages'
// reception times, "closed" runs from the first reception to the bag file's last write (the
// recorder closing it after writing everything: what recording took, shutdown included); the
// rates are over "closed".
//
// usage: iahrl_bench_record [--small N] [--large N] [--compression zstd|lz4|none]...
//                           [--placement separate|same|both]   (default separate)

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../bench_launch.hpp"

#include "iahrl/graph/bag.hpp"
#include "iahrl/graph/mcap.hpp"

namespace {

namespace fs = std::filesystem;
namespace mcap = iahrl::graph::mcap;

struct Run {
  uint64_t recorded = 0;
  uint64_t bytes = 0;
  double seconds = 0;         // first to last reception
  double closed_seconds = 0;  // first reception to the file's last write
  uint64_t first_seq = 0;     // a late start shows here
  bool ok = false;
};

Run run(const fs::path& dir, const std::string& plugin, int64_t count, const std::string& comp,
        bool same) {
  const fs::path bag = dir / ("bag_" + plugin.substr(plugin.find("::") + 2) + "_" + comp);
  fs::remove_all(bag);
  std::ostringstream y;
  y << "localhost_only: true\ncontainers:\n"
    // in one container the recorder reads on the executor's second thread while the flood's
    // callback publishes on the first
    << "  - name: flood\n"
    << (same ? "    threads: 2\n" : "") << "    components:\n"
    << "      - {plugin: " << plugin << ", name: flood, params: {count: " << count
    << ", drain_s: 120.0}, remap: {~/out: /flood}}\n"
    << (same ? "" : "  - name: rec\n    components:\n")
    << "      - {plugin: recorder::McapRecorder, name: recorder, params: {output: " << bag.string()
    << ", compression: " << comp << ", topics: [/flood]}}\n";
  const fs::path file = dir / "record.yaml";
  std::ofstream(file) << y.str();
  Run r;
  if (bench::launch(file, dir / "launch.log", 300) != 0) {
    std::fprintf(stderr, "launch failed; see %s\n", (dir / "launch.log").c_str());
    return r;
  }
  const std::string mcap_file = iahrl::graph::bag::mcap_file(bag.string());
  const auto written = std::chrono::file_clock::to_sys(fs::last_write_time(mcap_file));
  mcap::Reader reader(mcap_file);
  uint64_t first = 0, last = 0;
  reader.for_each_message([&](const mcap::Channel&, const mcap::Message& m) {
    uint64_t seq = 0;  // after the 4-byte header and the int64 send time
    if (m.size >= 20) std::memcpy(&seq, m.data + 12, 8);
    if (r.recorded == 0) r.first_seq = seq;
    if (r.recorded == 0) first = m.log_time;
    last = m.log_time;
    ++r.recorded;
    r.bytes += m.size;
  });
  r.seconds = static_cast<double>(last - first) * 1e-9;
  r.closed_seconds =
      static_cast<double>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(written.time_since_epoch()).count() -
          static_cast<int64_t>(first)) *
      1e-9;
  r.ok = r.recorded > 1;
  fs::remove_all(bag);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int64_t small = 200000, large = 1500;
  std::vector<std::string> compressions;
  std::string placement = "separate";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--placement") {
      placement = argv[i + 1];
      if (placement != "separate" && placement != "same" && placement != "both") {
        std::fprintf(stderr, "--placement: separate, same or both\n");
        return 2;
      }
    } else if (a == "--small") {
      small = std::atoll(argv[i + 1]);
    } else if (a == "--large") {
      large = std::atoll(argv[i + 1]);
    } else if (a == "--compression") {
      compressions.push_back(argv[i + 1]);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--small N] [--large N] [--compression C]... [--placement "
                   "separate|same|both]\n",
                   argv[0]);
      return 2;
    }
  }
  if (compressions.empty()) compressions = {"zstd", "lz4", "none"};
  bench::isolate("202");
  const fs::path dir = fs::temp_directory_path() / ("iahrl_record_" + std::to_string(getpid()));
  fs::create_directories(dir);

  std::printf(
      "recording throughput (flood -> recorder::McapRecorder, loopback only)\n\n"
      "| sample | recorder | compression | published | recorded | lost | received s | closed s | "
      "msgs/s | MB/s |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
  std::vector<bool> placements;
  if (placement != "same") placements.push_back(false);
  if (placement != "separate") placements.push_back(true);
  int failures = 0;
  const std::pair<const char*, int64_t> cases[] = {{"bench::FloodPing", small},
                                                   {"bench::Flood1M", large}};
  for (const auto& [plugin, count] : cases) {
    for (const bool same : placements)
      for (const auto& comp : compressions) {
        const Run r = run(dir, plugin, count, comp, same);
        failures += !r.ok;
        const char* name =
            std::string(plugin) == "bench::FloodPing" ? "Ping (40 B)" : "Payload1M (1 MiB)";
        const double t = r.closed_seconds;
        std::printf("| %s | %s | %s | %lld | %llu | %lld | %.2f | %.2f | %.0f | %.1f |\n", name,
                    same ? "in the flood's container" : "a container of its own", comp.c_str(),
                    static_cast<long long>(count), static_cast<unsigned long long>(r.recorded),
                    static_cast<long long>(count) - static_cast<long long>(r.recorded), r.seconds,
                    t, t > 0 ? static_cast<double>(r.recorded) / t : 0.0,
                    t > 0 ? static_cast<double>(r.bytes) / t / 1e6 : 0.0);
        std::fflush(stdout);
      }
  }
  fs::remove_all(dir);
  return failures == 0 ? 0 : 1;
}
