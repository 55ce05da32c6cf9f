// AR/AS/SR/CR and the result files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "metrics_core.hpp"

namespace iahrl::eval {
namespace {

using driving::EndReason;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(Metrics, ThePapersDefinitions) {
  std::vector<EpisodeRecord> e{{0, 10.0, 100, EndReason::kSuccess},
                               {1, -2.0, 50, EndReason::kCollision},
                               {2, 4.0, 600, EndReason::kTimeout},
                               {3, 8.0, 250, EndReason::kSuccess}};
  const Summary s = summarize("four_way", "sumo", e);
  EXPECT_EQ(s.episodes, 4u);
  EXPECT_DOUBLE_EQ(s.ar, 5.0);
  EXPECT_DOUBLE_EQ(s.as, 250.0);
  EXPECT_DOUBLE_EQ(s.sr, 0.5);
  EXPECT_DOUBLE_EQ(s.cr, 0.25);
  EXPECT_NEAR(s.ar_std, std::sqrt((25 + 49 + 1 + 9) / 3.0), 1e-12);
  EXPECT_EQ(to_csv_row(s), "sumo,5.000,250.0,0.500,0.250,4\n");
  EXPECT_EQ(to_markdown_row(s), "| sumo | 5.0 | 250.0 | 0.50 | 0.25 |\n");
}

// An episode the bridge aborted (a peer stopped answering) counts as an episode, never as a
// success or a collision, and the summary says how many there were.
TEST(Metrics, AbortedEpisodesCountAgainstSuccess) {
  std::vector<EpisodeRecord> e{{0, 10.0, 100, EndReason::kSuccess},
                               {1, 3.0, 40, EndReason::kAborted}};
  const Summary s = summarize("four_way", "iahrl", e);
  EXPECT_EQ(s.episodes, 2u);
  EXPECT_EQ(s.aborted, 1u);
  EXPECT_DOUBLE_EQ(s.sr, 0.5);
  EXPECT_DOUBLE_EQ(s.cr, 0.0);
  EXPECT_NE(to_json(s, e).find("\"aborted\": 1,"), std::string::npos) << to_json(s, e);
  EXPECT_EQ(summarize("four_way", "iahrl", {e[0]}).aborted, 0u);
}

TEST(Metrics, WritesJsonCsvAndMarkdown) {
  const auto dir = std::filesystem::temp_directory_path() / "iahrl_metrics_test";
  std::filesystem::remove_all(dir);
  std::vector<EpisodeRecord> e{{0, 1.5, 10, EndReason::kSuccess}};
  write_results(dir.string(), "t_m", summarize("t", "m", e), e);
  EXPECT_EQ(slurp(dir / "t_m.csv"), "method,AR,AS,SR,CR,episodes\nm,1.500,10.0,1.000,0.000,1\n");
  const std::string json = slurp(dir / "t_m.json");
  EXPECT_NE(json.find("\"SR\": 1.000000"), std::string::npos) << json;
  EXPECT_NE(json.find("\"reason\": \"success\""), std::string::npos);
  EXPECT_NE(slurp(dir / "t_m.md").find("| m | 1.5 | 10.0 | 1.00 | 0.00 |"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "t_m.csv.tmp"));
  EXPECT_THROW(write_results("/proc/iahrl_cannot", "x", summarize("t", "m", e), e),
               std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace iahrl::eval
