// Fast DDS's /dev/shm files and the ones left behind (iahrl/graph/shm_files.hpp), on a directory
// of this test's own: a file is in use while this process holds it open or maps it, a port's
// semaphore goes with its port, and the sweep removes only what is unused and old enough.
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "iahrl/graph/shm_files.hpp"

namespace iahrl::graph {
namespace {

namespace fs = std::filesystem;

std::map<std::string, bool> in_use(const std::string& dir) {
  std::map<std::string, bool> out;
  for (const auto& f : list_dds_shm_files(dir)) out[f.name] = f.in_use;
  return out;
}

TEST(ShmFiles, InUseWhileOpenOrMappedAndTheSweepTakesTheRest) {
  const fs::path dir = fs::temp_directory_path() / ("iahrl_shm_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto touch = [&](const std::string& name) { std::ofstream(dir / name) << "0123456789"; };
  for (const char* n :
       {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_port7411",
        "sem.fastrtps_port7411_mutex", "fastrtps_port7413", "sem.fastrtps_port7413_mutex",
        "fast_datasharing_01.0f_0.0.1.3", "unrelated_file"})
    touch(n);
  // The segment mapped, its lock held open, port 7413 open: in use. The rest left behind.
  const int seg = open((dir / "fastrtps_0123456789abcdef").c_str(), O_RDWR);
  ASSERT_GE(seg, 0);
  void* map = mmap(nullptr, 10, PROT_READ, MAP_SHARED, seg, 0);
  ASSERT_NE(map, MAP_FAILED);
  close(seg);  // the mapping alone keeps it in use
  const int lock = open((dir / "fastrtps_0123456789abcdef_el").c_str(), O_RDONLY);
  const int port = open((dir / "fastrtps_port7413").c_str(), O_RDONLY);
  ASSERT_GE(lock, 0);
  ASSERT_GE(port, 0);

  const auto used = in_use(dir.string());
  EXPECT_EQ(used.size(), 7u) << "the unrelated file is not Fast DDS's";
  EXPECT_TRUE(used.at("fastrtps_0123456789abcdef"));
  EXPECT_TRUE(used.at("fastrtps_0123456789abcdef_el"));
  EXPECT_TRUE(used.at("fastrtps_port7413"));
  EXPECT_TRUE(used.at("sem.fastrtps_port7413_mutex")) << "a semaphore goes with its port";
  EXPECT_FALSE(used.at("fastrtps_port7411"));
  EXPECT_FALSE(used.at("sem.fastrtps_port7411_mutex"));
  EXPECT_FALSE(used.at("fast_datasharing_01.0f_0.0.1.3"));

  // Too young for a sweep that wants an hour: nothing goes.
  EXPECT_TRUE(sweep_dds_shm_files(3600, dir.string()).removed.empty());
  const ShmSweep s = sweep_dds_shm_files(0, dir.string());
  std::vector<std::string> removed = s.removed;
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed,
            (std::vector<std::string>{"fast_datasharing_01.0f_0.0.1.3", "fastrtps_port7411",
                                      "sem.fastrtps_port7411_mutex"}));
  EXPECT_EQ(s.bytes, 30u);
  EXPECT_EQ(s.in_use, 4u);
  EXPECT_TRUE(fs::exists(dir / "unrelated_file"));
  EXPECT_TRUE(fs::exists(dir / "fastrtps_port7413"));

  // Once nothing holds them, they are left behind too.
  munmap(map, 10);
  close(lock);
  close(port);
  EXPECT_EQ(sweep_dds_shm_files(0, dir.string()).removed.size(), 4u);
  EXPECT_TRUE(in_use(dir.string()).empty());
  fs::remove_all(dir);
}

TEST(ShmFiles, ASegmentAbandonedHalfMadeIsToldApart) {
  const fs::path dir =
      fs::temp_directory_path() / ("iahrl_shm_abandoned_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "fastrtps_00000000000000aa") << "x";  // 1 byte, no lock file: abandoned
  std::ofstream(dir / "fastrtps_00000000000000bb") << "x";  // 1 byte with its lock: only left
  std::ofstream(dir / "fastrtps_00000000000000bb_el") << "";
  std::ofstream(dir / "fastrtps_00000000000000cc") << std::string(4096, 'x');  // a real size
  std::ofstream(dir / "fastrtps_port7415") << "x";                             // not a segment
  std::map<std::string, bool> abandoned;
  for (const auto& f : list_dds_shm_files(dir.string())) abandoned[f.name] = f.abandoned;
  EXPECT_EQ(abandoned, (std::map<std::string, bool>{{"fastrtps_00000000000000aa", true},
                                                    {"fastrtps_00000000000000bb", false},
                                                    {"fastrtps_00000000000000bb_el", false},
                                                    {"fastrtps_00000000000000cc", false},
                                                    {"fastrtps_port7415", false}}));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace iahrl::graph
