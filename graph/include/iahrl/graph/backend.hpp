#pragma once
// What a Context asks of whoever hosts the component: the container (real entities) or the
// bringup describer (records declarations, creates nothing). Not for component code.

#include <chrono>
#include <functional>
#include <memory>

#include "iahrl/graph/component.hpp"

namespace iahrl::graph {

class Backend {
 public:
  virtual ~Backend() = default;
  virtual bool describing() const = 0;
  virtual WriterPort* create_writer(Context& ctx, const EndpointRequest& request) = 0;
  virtual void create_reader(Context& ctx, const EndpointRequest& request,
                             SampleHandler handler) = 0;
  virtual void create_serialized_reader(Context& ctx, const SerializedRequest& request,
                                        SerializedHandler handler) = 0;
  virtual SerializedWriterPort& create_serialized_writer(Context& ctx,
                                                         const SerializedRequest& request) = 0;
  virtual void watch_topics(Context& ctx, std::function<void(const TopicInfo&)> callback) = 0;
  virtual void create_timer(Context& ctx, std::chrono::nanoseconds period, ClockKind clock,
                            std::function<void()> callback) = 0;
  virtual Time now(ClockKind clock) const = 0;
  virtual void request_shutdown(Context& ctx, int exit_code) = 0;
  // Lets idle executor threads take queued work now (see Context::wake_idle_threads).
  virtual void wake_idle_threads() {}
  // A parameter that is missing or malformed ("file:line:col: component 'x' (P): ..."): the
  // container throws ParameterError, the describer records it and construction goes on.
  virtual void parameter_problem(Context& ctx, const std::string& message) = 0;
  // The accumulator of stage `name` of the component, or null when nothing is profiled.
  virtual ProfileStat* profile_stat(Context&, const std::string&) { return nullptr; }
  // Where a component's log lines go besides stderr (the container: /rosout), or null.
  virtual std::shared_ptr<const LogSink> log_sink() { return nullptr; }
};

}  // namespace iahrl::graph
