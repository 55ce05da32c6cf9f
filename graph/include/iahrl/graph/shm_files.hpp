#pragma once
// Fast DDS's shared-memory files (/dev/shm) and the ones left behind by processes that are gone.
//
// Fast DDS 2.9 keeps a participant's shared-memory segment (fastrtps_<id>, its lock
// fastrtps_<id>_el), each listening port (fastrtps_port<N>, its _el/_sl locks and the named
// semaphore sem.fastrtps_port<N>_mutex) and each data-sharing writer's pool
// (fast_datasharing_<guid>_<entity>) as files under /dev/shm. A process that ends normally
// removes most of them; one killed (SIGKILL, a crash) leaves all of its own behind, and the next
// process to use the same port number takes the port over, but a segment or a pool is never
// reused. A file is in use while a live process maps it or holds it open (/proc/<pid>/maps and
// /proc/<pid>/fd), which covers every kind above, lock files included, or while a live process
// holds the flock of its segment's or port's lock file (Fast DDS's own test, which also sees
// processes of other PID namespaces); a port's semaphore, opened only while the port is being
// opened, goes with its port.
//
// `iahrl shm list` and `iahrl shm clean` show and remove the leftovers (as `fastdds shm clean`
// does for segments and ports); `iahrl launch` removes the segments and ports left behind when
// it ends.

#include <cstdint>
#include <string>
#include <vector>

namespace iahrl::graph {

struct ShmFile {
  std::string name;  // under dir
  uint64_t bytes = 0;
  double age_s = 0;  // since its inode last changed (creation, or the resize right after)
  bool in_use = false;
  // Left behind half made: Fast DDS 2.9 sometimes abandons a participant's segment it was
  // creating when its process exits right after making the participant (a tool that fails at
  // once). Such a segment (fastrtps_<16 hex digits>) is a byte or so, with no lock file.
  bool abandoned = false;
};

// Fast DDS's files under `dir`, each with whether a live process uses it. Files of other users
// are left out (their processes cannot be inspected).
std::vector<ShmFile> list_dds_shm_files(const std::string& dir = "/dev/shm");

struct ShmSweep {
  std::vector<std::string> removed;
  uint64_t bytes = 0;  // of the files removed
  std::size_t in_use = 0;
};

// Removes the files of list_dds_shm_files() that no live process uses and that are at least
// `min_age_s` old (a file another process has just created may not be mapped yet).
// `data_sharing: false` keeps the data-sharing pools, which have no lock file: only /proc says
// whether they are used, and /proc does not show processes of other PID namespaces.
ShmSweep sweep_dds_shm_files(double min_age_s = 2.0, const std::string& dir = "/dev/shm",
                             bool data_sharing = true);

}  // namespace iahrl::graph
