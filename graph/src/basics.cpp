// Small pieces of the framework: errors, names, QoS mapping, logging, the environment.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <mutex>
#include <sstream>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/logger.hpp"
#include "iahrl/graph/naming.hpp"
#include "iahrl/graph/qos.hpp"
#include "iahrl/graph/transport.hpp"
#include "suggest.hpp"

namespace iahrl::graph {

namespace {
std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : "\n") + l;
  return out;
}
}  // namespace

BringupError::BringupError(std::vector<std::string> problems)
    : GraphError(join(problems)), problems_(std::move(problems)) {}

// --- suggestions ---------------------------------------------------------------------------

namespace detail {

std::string closest(const std::string& word, const std::vector<std::string>& candidates,
                    std::size_t max_distance) {
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
      }
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  std::string best;
  std::size_t best_d = max_distance + 1;
  for (const auto& c : candidates) {
    const std::size_t d = distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

}  // namespace detail

// --- names ---------------------------------------------------------------------------------

namespace {
bool token_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
}  // namespace

std::string topic_name_problem(std::string_view name) {
  if (name.empty()) return "topic name is empty";
  std::string_view body = name;
  if (body.starts_with("~/")) {
    body.remove_prefix(2);
  } else if (body == "~") {
    return {};
  } else if (body.starts_with('/')) {
    body.remove_prefix(1);
  }
  if (body.empty()) return "topic name '" + std::string(name) + "' has no tokens";
  if (body.ends_with('/')) return "topic name '" + std::string(name) + "' ends with '/'";
  bool token_start = true;
  for (char c : body) {
    if (c == '/') {
      if (token_start) return "topic name '" + std::string(name) + "' has an empty token";
      token_start = true;
      continue;
    }
    if (!token_char(c)) {
      return "topic name '" + std::string(name) + "' has the character '" + std::string(1, c) +
             "' (allowed: letters, digits, '_', '/')";
    }
    if (token_start && std::isdigit(static_cast<unsigned char>(c))) {
      return "topic name '" + std::string(name) + "' has a token starting with a digit";
    }
    token_start = false;
  }
  return {};
}

std::string namespace_problem(std::string_view ns) {
  if (ns == "/") return {};
  if (!ns.starts_with('/')) return "namespace '" + std::string(ns) + "' must start with '/'";
  std::string p = topic_name_problem(ns);
  return p.empty() ? p : "namespace '" + std::string(ns) + "' is invalid: " + p;
}

std::string node_name_problem(std::string_view node) {
  if (node.empty()) return "node name is empty";
  if (std::isdigit(static_cast<unsigned char>(node[0]))) {
    return "node name '" + std::string(node) + "' starts with a digit";
  }
  for (char c : node) {
    if (!token_char(c)) {
      return "node name '" + std::string(node) + "' has the character '" + std::string(1, c) +
             "' (allowed: letters, digits, '_')";
    }
  }
  return {};
}

std::string node_fqn(std::string_view ns, std::string_view node) {
  std::string out(ns);
  if (out.empty() || out.back() != '/') out += '/';
  return out + std::string(node);
}

std::string resolve_topic(std::string_view name, std::string_view ns, std::string_view node,
                          const Remaps& remaps) {
  if (std::string p = topic_name_problem(name); !p.empty()) throw GraphError(p);
  std::string resolved;
  if (name.starts_with('/')) {
    resolved = std::string(name);
  } else if (name.starts_with('~')) {
    resolved = node_fqn(ns, node) + std::string(name.substr(1));
  } else {
    resolved = node_fqn(ns, name);
  }
  if (auto it = remaps.find(resolved); it != remaps.end()) return it->second;
  return resolved;
}

std::string dds_topic(std::string_view ros) { return "rt" + std::string(ros); }

std::string ros_topic(std::string_view dds) {
  if (!dds.starts_with("rt/")) return {};
  return std::string(dds.substr(2));
}

std::string dds_type(std::string_view ros) {
  const auto a = ros.find('/');
  const auto b = ros.rfind('/');
  if (a == std::string_view::npos || a == b || ros.find("::") != std::string_view::npos) {
    return std::string(ros);
  }
  std::string out(ros.substr(0, a));
  out += "::" + std::string(ros.substr(a + 1, b - a - 1)) +
         "::dds_::" + std::string(ros.substr(b + 1)) + "_";
  return out;
}

std::string ros_type(std::string_view dds) {
  const auto marker = dds.find("::dds_::");
  if (marker == std::string_view::npos || !dds.ends_with('_')) return std::string(dds);
  std::string scope(dds.substr(0, marker));
  std::string name(dds.substr(marker + 8, dds.size() - marker - 9));
  std::string out;
  for (std::size_t i = 0; i < scope.size(); ++i) {
    if (scope.compare(i, 2, "::") == 0) {
      out += '/';
      ++i;
    } else {
      out += scope[i];
    }
  }
  return out + "/" + name;
}

// --- QoS -----------------------------------------------------------------------------------

std::string Qos::to_string() const {
  std::string s = reliability == Reliability::kReliable ? "reliable" : "best_effort";
  s += durability == Durability::kVolatile ? ", volatile" : ", transient_local";
  s += history == History::kKeepLast ? ", keep_last(" + std::to_string(depth) + ")" : ", keep_all";
  return s;
}

namespace {
namespace dds = eprosima::fastdds::dds;

template <class Q>
void apply_common(const Qos& qos, DataSharing ds, Q& out) {
  out.reliability().kind = qos.reliability == Qos::Reliability::kReliable
                               ? dds::RELIABLE_RELIABILITY_QOS
                               : dds::BEST_EFFORT_RELIABILITY_QOS;
  out.durability().kind = qos.durability == Qos::Durability::kVolatile
                              ? dds::VOLATILE_DURABILITY_QOS
                              : dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  out.history().kind = qos.history == Qos::History::kKeepLast ? dds::KEEP_LAST_HISTORY_QOS
                                                              : dds::KEEP_ALL_HISTORY_QOS;
  out.history().depth = static_cast<int32_t>(std::max<uint32_t>(qos.depth, 1));
  // One memory policy for writers and readers: in-process they then share a payload pool.
  out.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  if (ds == DataSharing::kOff) {
    out.data_sharing().off();
  } else {
    out.data_sharing().automatic();
  }
}
}  // namespace

void apply(const Qos& qos, DataSharing ds, bool loans, dds::DataWriterQos& out) {
  apply_common(qos, ds, out);
  out.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  if (loans) out.resource_limits().extra_samples = 8;
  // Fast DDS heartbeats every 3 s by default; a keep-all writer whose history is full then waits
  // up to that long for acknowledgements. 50 ms keeps a fast reliable stream flowing.
  out.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 50000000);
}

void apply(const Qos& qos, DataSharing ds, dds::DataReaderQos& out) { apply_common(qos, ds, out); }

// --- logging -------------------------------------------------------------------------------

namespace {
constexpr const char* kLevelNames[] = {"debug", "info", "warn", "error"};
}  // namespace

std::optional<LogLevel> parse_log_level(std::string_view name) noexcept {
  for (int i = 0; i < 4; ++i)
    if (name == kLevelNames[i]) return static_cast<LogLevel>(i);
  return std::nullopt;
}

const char* log_level_name(LogLevel level) noexcept { return kLevelNames[static_cast<int>(level)]; }

LogLevel log_level_from_env() noexcept {
  const char* env = std::getenv("IAHRL_LOG_LEVEL");
  return parse_log_level(env ? env : "").value_or(LogLevel::kInfo);
}

namespace {
std::mutex& log_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

Logger::Logger(std::string tag, std::shared_ptr<const LogSink> sink)
    : tag_(std::move(tag)),
      threshold_(std::make_shared<std::atomic<LogLevel>>(log_level_from_env())),
      sink_(std::move(sink)) {}

bool Logger::enabled(LogLevel level) const noexcept {
  return level >= threshold_->load(std::memory_order_relaxed);
}

LogLevel Logger::threshold() const noexcept { return threshold_->load(std::memory_order_relaxed); }

void Logger::set_threshold(LogLevel level) noexcept {
  threshold_->store(level, std::memory_order_relaxed);
}

void Logger::write(LogLevel level, const std::string& message,
                   const std::source_location& where) const {
  static const char* const kNames[] = {"DEBUG", "INFO", "WARN", "ERROR"};
  {
    std::lock_guard lock(log_mutex());
    std::fprintf(stderr, "[%s] [%s]: %s\n", kNames[static_cast<int>(level)], tag_.c_str(),
                 message.c_str());
  }
  if (sink_ && *sink_) {
    try {
      (*sink_)(tag_, level, message, where);
    } catch (...) {  // a log call never throws; the stderr line above is the record
    }
  }
}

// --- environment ---------------------------------------------------------------------------

Discovery discovery_from_env() {
  Discovery d;
  const char* humble = std::getenv("ROS_LOCALHOST_ONLY");
  const char* range = std::getenv("ROS_AUTOMATIC_DISCOVERY_RANGE");
  const std::string r = range ? range : "";
  if (humble && std::string(humble) == "1") {  // first, whatever the range says (as rcl)
    d.range = DiscoveryRange::kLoopback;
  } else if (r == "LOCALHOST") {
    d.range = DiscoveryRange::kLocalhost;
  } else if (r == "OFF") {
    d.range = DiscoveryRange::kOff;
  } else if (!r.empty() && r != "SUBNET" && r != "SYSTEM_DEFAULT") {
    throw GraphError("ROS_AUTOMATIC_DISCOVERY_RANGE='" + r +
                     "' is not SUBNET, LOCALHOST, OFF or SYSTEM_DEFAULT");
  }
  if (const char* peers = std::getenv("ROS_STATIC_PEERS")) {
    std::stringstream list(peers);
    for (std::string p; std::getline(list, p, ';');) {
      const auto first = p.find_first_not_of(" \t");
      if (first == std::string::npos) continue;
      d.static_peers.push_back(p.substr(first, p.find_last_not_of(" \t") - first + 1));
    }
  }
  return d;
}

Discovery discovery_for(bool loopback_only) {
  Discovery d = discovery_from_env();
  if (loopback_only && d.range != DiscoveryRange::kOff) d.range = DiscoveryRange::kLoopback;
  return d;
}

unsigned domain_id_from_env() {
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (!env || !*env) return 0;
  char* end = nullptr;
  const long d = std::strtol(env, &end, 10);
  if (*end != '\0' || d < 0 || d > 232) {
    throw GraphError(std::string("ROS_DOMAIN_ID='") + env + "' is not a domain id in [0, 232]");
  }
  return static_cast<unsigned>(d);
}

}  // namespace iahrl::graph
