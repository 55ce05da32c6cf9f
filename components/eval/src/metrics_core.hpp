#pragma once
// The paper's evaluation metrics over episodes, without DDS: AR (mean return), AS (mean steps),
// SR (success fraction), CR (collision fraction), and the result files.

#include <cstdint>
#include <string>
#include <vector>

#include "iahrl/driving/core.hpp"

namespace iahrl::eval {

struct EpisodeRecord {
  uint64_t episode = 0;
  double episode_return = 0;
  uint64_t steps = 0;
  driving::EndReason reason = driving::EndReason::kNone;
  bool success() const { return reason == driving::EndReason::kSuccess; }
  bool collision() const { return reason == driving::EndReason::kCollision; }
};

struct Summary {
  std::string task, method;
  uint64_t episodes = 0;
  uint64_t aborted = 0;  // episodes cut short by the bridge (counted in episodes, never successes)
  double ar = 0, as = 0, sr = 0, cr = 0;  // SR, CR as fractions
  double ar_std = 0, as_std = 0;          // sample standard deviations over episodes
};

Summary summarize(const std::string& task, const std::string& method,
                  const std::vector<EpisodeRecord>& episodes);

std::string to_json(const Summary& s, const std::vector<EpisodeRecord>& episodes);
std::string csv_header();  // method,AR,AS,SR,CR,episodes
std::string to_csv_row(const Summary& s);
std::string markdown_header();
std::string to_markdown_row(const Summary& s);

// Writes <dir>/<stem>.json, .csv (header + row) and .md (header + row), each atomically
// (temporary file, then rename). Throws std::runtime_error naming the file.
void write_results(const std::string& dir, const std::string& stem, const Summary& s,
                   const std::vector<EpisodeRecord>& episodes);

}  // namespace iahrl::eval
