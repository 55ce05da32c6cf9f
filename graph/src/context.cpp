#include <chrono>
#include <cstdio>

#include "iahrl/graph/backend.hpp"
#include "iahrl/graph/component.hpp"
#include "iahrl/graph/naming.hpp"
#include "iahrl/graph/params.hpp"

namespace iahrl::graph {

std::string gid_string(const std::array<uint8_t, 16>& gid) {
  std::string out;
  char b[4];
  for (std::size_t i = 0; i < gid.size(); ++i) {
    std::snprintf(b, sizeof b, i ? ".%02x" : "%02x", gid[i]);
    out += b;
  }
  return out;
}

void RejectionLog::reject(const Logger& log, const std::string& problem, const SampleMeta& meta) {
  const auto now = std::chrono::steady_clock::now();
  std::unique_lock lock(mutex_);
  const bool first = ++total_ == 1;  // the first rejection is always reported
  if (!first && now - last_line_ < period_) {
    ++unreported_;
    return;
  }
  const uint64_t more = unreported_;
  unreported_ = 0;
  last_line_ = now;
  lock.unlock();
  if (first) {
    log.warn("rejected a sample on ", topic_, " from publisher ", gid_string(meta.publisher_gid),
             ": ", problem, " (further rejections on this topic: one line per ",
             std::chrono::duration<double>(period_).count(), " s)");
  } else {
    log.warn("rejected ", more + 1, " samples on ", topic_,
             " since the last report; the last from ", gid_string(meta.publisher_gid), ": ",
             problem);
  }
}

uint64_t RejectionLog::rejected() const {
  std::lock_guard lock(mutex_);
  return total_;
}

Context::Context(Backend& backend, std::string name, std::string ns, std::string plugin,
                 Parameters& params, std::string location)
    : backend_(backend),
      name_(std::move(name)),
      ns_(std::move(ns)),
      plugin_(std::move(plugin)),
      params_(params),
      location_(std::move(location)),
      logger_(node_fqn(ns_, name_), backend.log_sink()) {
  // Sets the threshold to the level `v` names, or says what is wrong with it.
  const auto apply = [this](const std::string& v) -> std::optional<std::string> {
    const auto level = parse_log_level(v);
    if (!level) return "log_level must be debug, info, warn or error (got '" + v + "')";
    logger_.set_threshold(*level);
    return std::nullopt;
  };
  const std::string level = param<std::string>("log_level", log_level_name(log_level_from_env()));
  if (const auto problem = apply(level)) {
    backend_.parameter_problem(*this, params_.location("log_level") + ": component '" + name_ +
                                          "' (" + plugin_ + "): " + *problem);
  }
  live<std::string>("log_level", apply);
}

std::string Context::fully_qualified_name() const { return node_fqn(ns_, name_); }

bool Context::describing() const { return backend_.describing(); }

template <class T>
T Context::param(const std::string& name) {
  try {
    return params_.require<T>(name);
  } catch (const ParameterError& e) {
    const std::string where = params_.has(name) ? params_.location(name) : location_;
    backend_.parameter_problem(
        *this, where + ": component '" + name_ + "' (" + plugin_ + "): " + e.what());
    return T{};
  }
}

template <class T>
T Context::param(const std::string& name, const T& default_value) {
  try {
    return params_.get_or<T>(name, default_value);
  } catch (const ParameterError& e) {
    backend_.parameter_problem(*this, params_.location(name) + ": component '" + name_ + "' (" +
                                          plugin_ + "): " + e.what());
    return default_value;
  }
}

template <class T>
void Context::live(const std::string& name, OnChange<T> on_change) {
  if (!on_change)
    throw GraphError("component '" + name_ + "': param_live('" + name + "') needs a callback");
  params_.make_live(name,
                    [cb = std::move(on_change)](const ParamValue& v) -> std::optional<std::string> {
                      if constexpr (std::is_same_v<T, int>) {
                        return cb(static_cast<int>(std::get<int64_t>(v)));
                      } else {
                        return cb(std::get<T>(v));
                      }
                    });
}

template <class T>
T Context::param_live(const std::string& name, OnChange<T> on_change) {
  T value = param<T>(name);
  live<T>(name, std::move(on_change));
  return value;
}

template <class T>
T Context::param_live(const std::string& name, const T& default_value, OnChange<T> on_change) {
  T value = param<T>(name, default_value);
  live<T>(name, std::move(on_change));
  return value;
}

#define IAHRL_CONTEXT_PARAM(T)                                                  \
  template T Context::param<T>(const std::string&);                             \
  template T Context::param<T>(const std::string&, const T&);                   \
  template T Context::param_live<T>(const std::string&, OnChange<T>);           \
  template T Context::param_live<T>(const std::string&, const T&, OnChange<T>); \
  template void Context::live<T>(const std::string&, OnChange<T>);
IAHRL_CONTEXT_PARAM(bool)
IAHRL_CONTEXT_PARAM(int64_t)
IAHRL_CONTEXT_PARAM(int)
IAHRL_CONTEXT_PARAM(double)
IAHRL_CONTEXT_PARAM(std::string)
IAHRL_CONTEXT_PARAM(std::vector<int64_t>)
IAHRL_CONTEXT_PARAM(std::vector<double>)
IAHRL_CONTEXT_PARAM(std::vector<std::string>)
#undef IAHRL_CONTEXT_PARAM

void Context::timer(std::chrono::nanoseconds period, std::function<void()> callback,
                    ClockKind clock) {
  if (period.count() <= 0) {
    throw GraphError("component '" + name_ + "': timer period must be positive");
  }
  backend_.create_timer(*this, period, clock, std::move(callback));
}

void Context::subscribe_serialized(const std::string& topic, const std::string& type,
                                   const Qos& qos, SerializedHandler callback) {
  backend_.create_serialized_reader(*this, {topic, type, qos}, std::move(callback));
}

SerializedWriterPort& Context::publisher_serialized(const std::string& topic,
                                                    const std::string& type, const Qos& qos) {
  return backend_.create_serialized_writer(*this, {topic, type, qos});
}

void Context::watch_topics(std::function<void(const TopicInfo&)> callback) {
  backend_.watch_topics(*this, std::move(callback));
}

Time Context::now(ClockKind clock) const { return backend_.now(clock); }

void Context::request_shutdown(int exit_code) { backend_.request_shutdown(*this, exit_code); }

void Context::wake_idle_threads() { backend_.wake_idle_threads(); }

ProfileStage Context::profile_stage(const std::string& name) {
  return ProfileStage(backend_.profile_stat(*this, name));
}

WriterPort* Context::create_writer(const EndpointRequest& request) {
  return backend_.create_writer(*this, request);
}

void Context::create_reader(const EndpointRequest& request, SampleHandler handler) {
  backend_.create_reader(*this, request, std::move(handler));
}

}  // namespace iahrl::graph
