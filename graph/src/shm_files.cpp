#include "iahrl/graph/shm_files.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string_view>

namespace iahrl::graph {
namespace {

bool is_dds_file(std::string_view name) {
  return name.starts_with("fastrtps_") || name.starts_with("fast_datasharing_") ||
         name.starts_with("sem.fastrtps_");
}

// The file a name belongs to: a lock file's (<name>_el, <name>_sl) or a port semaphore's
// (sem.<port>_mutex) owner, else the name itself.
std::string owner_of(std::string_view n) {
  if (n.ends_with("_el") || n.ends_with("_sl")) n.remove_suffix(3);
  if (n.starts_with("sem.") && n.ends_with("_mutex")) n = n.substr(4, n.size() - 4 - 6);
  return std::string(n);
}

// Fast DDS's own liveness test (`fastdds shm clean` uses it): a segment's owner holds an flock on
// <segment>_el, a port's listeners on <port>_el or <port>_sl, while they live. Unlike /proc it
// also sees processes in other PID namespaces that share /dev/shm (a container run with
// --ipc=host).
bool lock_held(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  close(fd);  // and with it the lock, if this took it
  return held;
}

// A participant's segment name: fastrtps_ and 16 hexadecimal digits.
bool is_segment_name(std::string_view n) {
  constexpr std::string_view kPrefix = "fastrtps_";
  if (!n.starts_with(kPrefix) || n.size() != kPrefix.size() + 16) return false;
  return std::all_of(n.begin() + kPrefix.size(), n.end(),
                     [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; });
}

// See ShmFile::abandoned: a segment too small to hold anything and with no lock file.
bool is_abandoned_segment(const ShmFile& f, const std::set<std::string>& names) {
  constexpr uint64_t kMaxBytes = 64;
  return f.bytes <= kMaxBytes && is_segment_name(f.name) && !names.count(f.name + "_el");
}

// The names under `dir` that some live process maps or holds open.
std::set<std::string> used_names(const std::string& dir) {
  const std::string prefix = dir + "/";
  std::set<std::string> used;
  auto note = [&](std::string_view path) {
    if (!path.starts_with(prefix)) return;
    path.remove_prefix(prefix.size());
    constexpr std::string_view kDeleted = " (deleted)";
    if (path.ends_with(kDeleted)) path.remove_suffix(kDeleted.size());
    used.emplace(path);
  };
  DIR* proc = opendir("/proc");
  if (!proc) return used;
  while (const dirent* e = readdir(proc)) {
    if (!std::isdigit(static_cast<unsigned char>(e->d_name[0]))) continue;
    const std::string base = std::string("/proc/") + e->d_name;
    std::ifstream maps(base + "/maps");
    for (std::string line; std::getline(maps, line);) {
      const auto slash = line.find(prefix);
      if (slash != std::string::npos) note(std::string_view(line).substr(slash));
    }
    if (DIR* fds = opendir((base + "/fd").c_str())) {
      while (const dirent* f = readdir(fds)) {
        if (f->d_name[0] == '.') continue;
        char target[4096];
        const ssize_t n = readlink((base + "/fd/" + f->d_name).c_str(), target, sizeof(target) - 1);
        if (n > 0) note(std::string_view(target, static_cast<std::size_t>(n)));
      }
      closedir(fds);
    }
  }
  closedir(proc);
  return used;
}

}  // namespace

std::vector<ShmFile> list_dds_shm_files(const std::string& where) {
  std::vector<ShmFile> out;
  // /proc names files by their real path: /dev/shm may be reached through a link.
  char* real = realpath(where.c_str(), nullptr);
  const std::string dir = real ? real : where;
  std::free(real);
  DIR* d = opendir(dir.c_str());
  if (!d) return out;
  const uid_t me = geteuid();
  const auto now = std::chrono::system_clock::now();
  while (const dirent* e = readdir(d)) {
    if (!is_dds_file(e->d_name)) continue;
    struct stat st {};
    if (stat((dir + "/" + e->d_name).c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    if (me != 0 && st.st_uid != me) continue;
    ShmFile f;
    f.name = e->d_name;
    f.bytes = static_cast<uint64_t>(st.st_size);
    const auto changed = std::chrono::system_clock::time_point(
        std::chrono::seconds(st.st_ctim.tv_sec) + std::chrono::nanoseconds(st.st_ctim.tv_nsec));
    f.age_s = std::chrono::duration<double>(now - changed).count();
    out.push_back(std::move(f));
  }
  closedir(d);
  if (out.empty()) return out;
  // Scanned after listing: a file created in between is young, and the age rule keeps it.
  const std::set<std::string> used = used_names(dir);
  std::set<std::string> locked;  // owners whose lock file a live process holds
  for (const ShmFile& f : out)
    if ((f.name.ends_with("_el") || f.name.ends_with("_sl")) && lock_held(dir + "/" + f.name))
      locked.insert(owner_of(f.name));
  for (ShmFile& f : out) f.in_use = used.count(f.name) > 0 || locked.count(owner_of(f.name)) > 0;
  // A port's named mutex (sem.fastrtps_port<N>_mutex) is opened only while the port is opened:
  // it belongs to the port, in use while the port's file is (and while the port is being
  // created, before its file exists).
  std::set<std::string> ports;
  for (const ShmFile& f : out)
    if (f.name.starts_with("fastrtps_port") && !f.in_use) ports.insert(f.name);
  for (ShmFile& f : out) {
    constexpr std::string_view kSem = "sem.", kMutex = "_mutex";
    const std::string_view n = f.name;
    if (f.in_use || !n.starts_with(kSem) || !n.ends_with(kMutex)) continue;
    const std::string port(n.substr(kSem.size(), n.size() - kSem.size() - kMutex.size()));
    f.in_use = !ports.count(port);  // left only with its port
  }
  std::set<std::string> names;
  for (const ShmFile& f : out) names.insert(f.name);
  for (ShmFile& f : out) f.abandoned = !f.in_use && is_abandoned_segment(f, names);
  return out;
}

ShmSweep sweep_dds_shm_files(double min_age_s, const std::string& dir, bool data_sharing) {
  ShmSweep s;
  for (const ShmFile& f : list_dds_shm_files(dir)) {
    if (f.in_use) {
      ++s.in_use;
      continue;
    }
    if (f.age_s < min_age_s) continue;
    if (!data_sharing && f.name.starts_with("fast_datasharing_")) continue;
    if (unlink((dir + "/" + f.name).c_str()) == 0 || errno == ENOENT) {
      s.removed.push_back(f.name);
      s.bytes += f.bytes;
    }
  }
  return s;
}

}  // namespace iahrl::graph
