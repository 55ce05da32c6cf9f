// iahrl shm list | clean: Fast DDS's shared-memory files and the ones left behind.

#include <cstdio>

#include "cli.hpp"
#include "iahrl/graph/shm_files.hpp"

namespace iahrl::cli {

int shm_list(bool leftover_only) {
  std::size_t used = 0, left = 0;
  uint64_t left_bytes = 0;
  for (const auto& f : graph::list_dds_shm_files()) {
    (f.in_use ? used : left) += 1;
    if (!f.in_use) left_bytes += f.bytes;
    if (leftover_only && f.in_use) continue;
    std::printf("%-9s %10llu B %9.0f s  %s\n",
                f.in_use ? "in use" : (f.abandoned ? "abandoned" : "left"),
                static_cast<unsigned long long>(f.bytes), f.age_s, f.name.c_str());
  }
  std::fprintf(stderr, "%zu in use, %zu left behind (%.1f MiB)\n", used, left,
               static_cast<double>(left_bytes) / (1 << 20));
  return 0;
}

int shm_clean(double min_age_s) {
  const graph::ShmSweep s = graph::sweep_dds_shm_files(min_age_s);
  for (const auto& name : s.removed) std::printf("removed %s\n", name.c_str());
  std::fprintf(stderr, "removed %zu files left behind (%.1f MiB); %zu in use\n", s.removed.size(),
               static_cast<double>(s.bytes) / (1 << 20), s.in_use);
  return 0;
}

}  // namespace iahrl::cli
