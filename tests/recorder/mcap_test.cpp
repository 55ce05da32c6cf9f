// The MCAP writer and reader: round trips, truncation, corruption, bad files, write errors.

#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "iahrl/graph/mcap.hpp"

namespace {

namespace fs = std::filesystem;
namespace mcap = iahrl::graph::mcap;

std::string temp(const std::string& name) {
  return (fs::path(::testing::TempDir()) / ("iahrl_mcap_" + std::to_string(getpid()) + name))
      .string();
}

// Writes `n` messages on two channels; payload i is i repeated (i % 50 + 1) times.
void write_file(const std::string& path, mcap::Compression c, int n, std::size_t chunk) {
  mcap::Writer w(path, {"ros2", c, chunk});
  const uint16_t s = w.add_schema("std_msgs/msg/String", "ros2msg", "string data\n");
  const uint16_t a = w.add_channel(s, "/a", "cdr", {{"offered_qos_profiles", "- history: 3"}});
  const uint16_t b = w.add_channel(s, "/b", "cdr", {});
  w.add_metadata("note", {{"k", "v"}});
  for (int i = 0; i < n; ++i) {
    std::vector<uint8_t> payload(static_cast<std::size_t>(i % 50 + 1), static_cast<uint8_t>(i));
    w.write({i % 3 ? a : b, static_cast<uint32_t>(i), 1000u + static_cast<uint64_t>(i), 7,
             payload.data(), payload.size()});
  }
  w.close();
}

class McapRoundTrip : public ::testing::TestWithParam<mcap::Compression> {};

TEST_P(McapRoundTrip, EveryMessageComesBackWithItsSummary) {
  const std::string path = temp("round.mcap");
  write_file(path, GetParam(), 1000, 4096);
  mcap::Reader r(path);
  EXPECT_EQ(r.profile(), "ros2");
  const mcap::Summary s = r.summary();
  EXPECT_TRUE(s.has_summary);
  EXPECT_FALSE(s.truncated);
  EXPECT_EQ(s.statistics.message_count, 1000u);
  EXPECT_EQ(s.statistics.message_start_time, 1000u);
  EXPECT_EQ(s.statistics.message_end_time, 1999u);
  EXPECT_GT(s.statistics.chunk_count, 3u);
  ASSERT_EQ(s.channels.size(), 2u);
  EXPECT_EQ(s.channels[0].metadata.at("offered_qos_profiles"), "- history: 3");
  ASSERT_EQ(s.schemas.size(), 1u);
  EXPECT_EQ(s.schemas[0].data, "string data\n");
  EXPECT_EQ(s.metadata.at("note").at("k"), "v");
  int i = 0;
  r.for_each_message([&](const mcap::Channel& ch, const mcap::Message& m) {
    EXPECT_EQ(ch.topic, i % 3 ? "/a" : "/b");
    EXPECT_EQ(m.size, static_cast<std::size_t>(i % 50 + 1));
    EXPECT_EQ(m.data[0], static_cast<uint8_t>(i));
    EXPECT_EQ(m.log_time, 1000u + static_cast<uint64_t>(i));
    ++i;
  });
  EXPECT_EQ(i, 1000);
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(mcap::Compression::kZstd, mcap::Compression::kLz4,
                                           mcap::Compression::kNone));

TEST(Mcap, ACutFileYieldsItsCompleteChunksAndReindexRestoresIt) {
  const std::string path = temp("cut.mcap");
  write_file(path, mcap::Compression::kZstd, 1000, 4096);
  const auto full = fs::file_size(path);
  uint64_t last = 0;
  for (std::uintmax_t size = 600; size < full; size += full / 7) {
    fs::copy_file(path, path + ".cut", fs::copy_options::overwrite_existing);
    fs::resize_file(path + ".cut", size);
    mcap::Reader r(path + ".cut");
    const mcap::Summary s = r.summary();
    EXPECT_FALSE(s.has_summary) << size;
    EXPECT_GE(s.statistics.message_count, last) << "more file, no fewer messages";
    last = s.statistics.message_count;
    uint64_t n = 0;
    r.for_each_message([&](const mcap::Channel&, const mcap::Message& m) {
      EXPECT_EQ(m.sequence, n);  // in order, no gap: whole chunks only
      ++n;
    });
    EXPECT_EQ(n, s.statistics.message_count);
  }
  EXPECT_GT(last, 500u);
  const uint64_t kept = mcap::reindex(path + ".cut");
  EXPECT_EQ(kept, last);
  const mcap::Summary again = mcap::Reader(path + ".cut").summary();
  EXPECT_TRUE(again.has_summary);
  EXPECT_EQ(again.statistics.message_count, kept);
  fs::remove(path);
  fs::remove(path + ".cut");
}

TEST(Mcap, CorruptChunksAndBadFilesAreClearErrors) {
  const std::string path = temp("bad.mcap");
  std::ofstream(path) << "definitely not mcap";
  try {
    mcap::Reader r(path);
    FAIL();
  } catch (const mcap::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("not an MCAP file (bad magic)"), std::string::npos);
  }
  EXPECT_THROW(mcap::Reader(temp("missing.mcap")), mcap::McapError);

  write_file(path, mcap::Compression::kNone, 200, 1 << 20);
  {  // flip one byte inside the single chunk's records
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(400);
    f.put('\x7f');
  }
  mcap::Reader r(path);
  EXPECT_THROW(r.for_each_message([](const mcap::Channel&, const mcap::Message&) {}),
               mcap::McapError);
  fs::remove(path);
}

TEST(Mcap, WriteErrorsNameThePathAndTheReason) {
  try {
    mcap::Writer w("/proc/iahrl_no_such_dir/x.mcap", {});
    FAIL();
  } catch (const mcap::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/iahrl_no_such_dir/x.mcap: cannot create"),
              std::string::npos)
        << e.what();
  }
  try {
    mcap::Writer w("/dev/full", {});
    FAIL();
  } catch (const mcap::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
}

TEST(Mcap, AFullDiskMidRecordingKeepsTheCompletedChunks) {
  const std::string path = temp("limited.mcap");
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  getrlimit(RLIMIT_FSIZE, &old);
  rlimit small = old;
  small.rlim_cur = 20000;  // bytes: the disk is "full" after ~20 KB
  setrlimit(RLIMIT_FSIZE, &small);
  uint64_t written = 0;
  bool failed = false;
  {
    mcap::Writer w(path, {"ros2", mcap::Compression::kNone, 2048});
    const uint16_t s = w.add_schema("x/msg/Y", "ros2msg", "");
    const uint16_t c = w.add_channel(s, "/y", "cdr", {});
    std::vector<uint8_t> payload(100, 1);
    try {
      for (uint32_t i = 0; i < 100000; ++i) {
        w.write({c, i, i, i, payload.data(), payload.size()});
        ++written;
      }
    } catch (const mcap::McapError& e) {
      failed = true;
      EXPECT_NE(std::string(e.what()).find("File too large"), std::string::npos) << e.what();
    }
  }
  setrlimit(RLIMIT_FSIZE, &old);
  ASSERT_TRUE(failed);
  const mcap::Summary s = mcap::Reader(path).summary();
  EXPECT_GT(s.statistics.message_count, 50u);
  EXPECT_LE(s.statistics.message_count, written);
  fs::remove(path);
}

}  // namespace
