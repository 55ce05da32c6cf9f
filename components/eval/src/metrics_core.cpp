#include "metrics_core.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "iahrl/driving/core.hpp"
#include "iahrl/graph/atomic_file.hpp"

namespace iahrl::eval {

namespace {

std::string num(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace

Summary summarize(const std::string& task, const std::string& method,
                  const std::vector<EpisodeRecord>& episodes) {
  Summary s;
  s.task = task;
  s.method = method;
  s.episodes = episodes.size();
  if (episodes.empty()) return s;
  const double n = static_cast<double>(episodes.size());
  for (const auto& e : episodes) {
    s.ar += e.episode_return / n;
    s.as += static_cast<double>(e.steps) / n;
    s.sr += e.success() ? 1.0 / n : 0.0;
    s.cr += e.collision() ? 1.0 / n : 0.0;
    if (e.reason == driving::EndReason::kAborted) ++s.aborted;
  }
  if (episodes.size() > 1) {
    for (const auto& e : episodes) {
      s.ar_std += (e.episode_return - s.ar) * (e.episode_return - s.ar) / (n - 1);
      s.as_std +=
          (static_cast<double>(e.steps) - s.as) * (static_cast<double>(e.steps) - s.as) / (n - 1);
    }
    s.ar_std = std::sqrt(s.ar_std);
    s.as_std = std::sqrt(s.as_std);
  }
  return s;
}

std::string to_json(const Summary& s, const std::vector<EpisodeRecord>& episodes) {
  std::ostringstream o;
  o << "{\n  \"task\": " << quoted(s.task) << ",\n  \"method\": " << quoted(s.method)
    << ",\n  \"episodes\": " << s.episodes << ",\n  \"AR\": " << num(s.ar, 6)
    << ",\n  \"AR_std\": " << num(s.ar_std, 6) << ",\n  \"AS\": " << num(s.as, 6)
    << ",\n  \"AS_std\": " << num(s.as_std, 6) << ",\n  \"SR\": " << num(s.sr, 6)
    << ",\n  \"CR\": " << num(s.cr, 6) << ",\n  \"aborted\": " << s.aborted
    << ",\n  \"per_episode\": [";
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    const auto& e = episodes[i];
    o << (i ? "," : "") << "\n    {\"episode\": " << e.episode
      << ", \"return\": " << num(e.episode_return, 6) << ", \"steps\": " << e.steps
      << ", \"success\": " << (e.success() ? "true" : "false")
      << ", \"collision\": " << (e.collision() ? "true" : "false")
      << ", \"reason\": " << quoted(driving::to_string(e.reason)) << "}";
  }
  o << "\n  ]\n}\n";
  return o.str();
}

std::string csv_header() { return "method,AR,AS,SR,CR,episodes\n"; }
std::string to_csv_row(const Summary& s) {
  return s.method + "," + num(s.ar, 3) + "," + num(s.as, 1) + "," + num(s.sr, 3) + "," +
         num(s.cr, 3) + "," + std::to_string(s.episodes) + "\n";
}
std::string markdown_header() {
  return "| method | AR | AS | SR | CR |\n|---|---:|---:|---:|---:|\n";
}
std::string to_markdown_row(const Summary& s) {
  return "| " + s.method + " | " + num(s.ar, 1) + " | " + num(s.as, 1) + " | " + num(s.sr, 2) +
         " | " + num(s.cr, 2) + " |\n";
}

void write_results(const std::string& dir, const std::string& stem, const Summary& s,
                   const std::vector<EpisodeRecord>& episodes) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir + ": " + ec.message());
  const std::filesystem::path base = std::filesystem::path(dir) / stem;
  iahrl::graph::write_file_atomic(base.string() + ".json", to_json(s, episodes));
  iahrl::graph::write_file_atomic(base.string() + ".csv", csv_header() + to_csv_row(s));
  iahrl::graph::write_file_atomic(base.string() + ".md", markdown_header() + to_markdown_row(s));
}

}  // namespace iahrl::eval
