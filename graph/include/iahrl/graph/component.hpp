#pragma once
// The component API.
//
// A component is any class with
//   1. a constructor taking `iahrl::graph::Context&`, and
//   2. `IAHRL_REGISTER_COMPONENT(ns::Class)` on the last lines of its .cpp, after the namespace.
//
//   class Talker {
//    public:
//     explicit Talker(iahrl::graph::Context& ctx)
//         : rate_hz_(ctx.param<double>("rate_hz")),                 // required tunable
//           pub_(ctx.publisher<iahrl_msgs::msg::Ping>("~/output/ping")) {
//       if (ctx.describing()) return;                              // see below
//       timer_ = ctx.timer(std::chrono::duration<double>(1.0 / rate_hz_), [this] { tick(); });
//     }
//    private:
//     void tick() {
//       auto s = pub_.loan();              // plain types: the sample lives in DDS memory
//       s->seq(n_++);                      // (contents are recycled: set every field)
//       pub_.publish(std::move(s));        // no copy in-process (across containers: Loan)
//     }
//     ...
//   };
//   IAHRL_REGISTER_COMPONENT(demo::Talker)
//
// The constructor reads every parameter and declares every publisher, subscription and timer
// through the context, before doing anything else. The bringup validator constructs each
// component once with a *describing* context (`ctx.describing()` is true) to learn what it
// declares without starting it: then parameters return their values (or a zero placeholder
// when missing, recorded as an error), endpoints are recorded but create nothing, timers never
// fire. A constructor returns early when describing if it would otherwise start something
// expensive (a simulator, a file).
//
// Threading: callbacks of one component never run concurrently (the executor serialises them
// per component), so a component needs no locks of its own.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/logger.hpp"
#include "iahrl/graph/qos.hpp"
#include "iahrl/idl/type_info.hpp"

namespace iahrl::graph {

enum class ClockKind : uint8_t { kWall, kSim };

// Nanoseconds on a clock: wall (system clock) or sim (the last /clock sample).
struct Time {
  int64_t ns = 0;
  double seconds() const noexcept { return static_cast<double>(ns) * 1e-9; }
};

// Everything a subscription callback may want to know about a sample besides its content.
struct SampleMeta {
  int64_t source_timestamp_ns = 0;  // writer's clock at write()
  int64_t reception_timestamp_ns = 0;
  // The writer's GUID (its participant's prefix and entity id: rmw's 16-byte gid).
  std::array<uint8_t, 16> publisher_gid{};
};

// "01.0f.…" (16 bytes, as `ros2 topic info -v` prints an endpoint's GID).
std::string gid_string(const std::array<uint8_t, 16>& gid);

// The warnings for the samples one subscription rejects: the first at once, naming the topic,
// the publisher and the problem; then at most one line per `period`, counting what it rejected
// since (a malformed or hostile peer cannot flood the log). Thread-safe.
class RejectionLog {
 public:
  explicit RejectionLog(std::string topic,
                        std::chrono::steady_clock::duration period = std::chrono::seconds(5))
      : topic_(std::move(topic)), period_(period) {}
  void reject(const Logger& log, const std::string& problem, const SampleMeta& meta);
  uint64_t rejected() const;  // every sample rejected so far

 private:
  std::string topic_;
  std::chrono::steady_clock::duration period_;
  mutable std::mutex mutex_;
  uint64_t total_ = 0, unreported_ = 0;
  std::chrono::steady_clock::time_point last_line_{};
};

// --- type-erased ports the container implements --------------------------------------------

class WriterPort {
 public:
  virtual ~WriterPort() = default;
  virtual void* loan(bool zeroed) = 0;  // a sample in DDS memory, or staged (see Loan)
  virtual void publish_loan(void* sample) = 0;
  virtual void discard_loan(void* sample) noexcept = 0;
  virtual void publish_copy(const void* sample) = 0;
  virtual std::size_t matched_readers() const = 0;
  virtual const std::string& topic() const = 0;
  // True once every matched reliable reader acknowledged everything written, false at timeout.
  virtual bool wait_for_all_acked(std::chrono::nanoseconds timeout) = 0;
};

using SampleHandler = std::function<void(const void* sample, const SampleMeta& meta)>;

struct EndpointRequest {
  std::string topic;  // as the component wrote it ("~/output/x", "/sim/ego")
  const idl::TypeInfo* type = nullptr;
  Qos qos;
  bool copy_on_take = false;  // subscriptions: deserialize into a private sample
};

// Serialized samples: the whole CDR payload with its 4-byte encapsulation header.
using SerializedHandler =
    std::function<void(const std::vector<uint8_t>& payload, const SampleMeta& meta)>;

class SerializedWriterPort {
 public:
  virtual ~SerializedWriterPort() = default;
  virtual void publish(const std::vector<uint8_t>& payload) = 0;
  virtual std::size_t matched_readers() const = 0;
};

struct SerializedRequest {
  std::string topic;  // as the component wrote it
  std::string type;   // ROS type "pkg/msg/T", or a DDS type name
  Qos qos;
};

// A topic some writer on the domain offers, as DDS discovery reports it.
struct TopicInfo {
  std::string topic;  // ROS name "/chatter"
  std::string type;   // ROS type "std_msgs/msg/String" (or the DDS name if not ROS-mangled)
  bool reliable = true;
  bool transient_local = false;
  std::string type_hash;  // RIHS01 hash from the writer's USER_DATA (or our type table), or ""
};

class Backend;  // implemented by the container and by the bringup describer

// --- profiling -------------------------------------------------------------------------------

// Time spent in one stage of a component: calls, total and longest (steady clock, ns).
struct ProfileStat {
  uint64_t count = 0;
  int64_t total_ns = 0;
  int64_t max_ns = 0;
  void add(int64_t ns) noexcept {
    ++count;
    total_ns += ns;
    if (ns > max_ns) max_ns = ns;
  }
};

// A named stage inside a component's callbacks (Context::profile_stage), timed only when the
// container profiles (IAHRL_PROFILE_DIR set); otherwise time() costs one branch.
//   stage_ = ctx.profile_stage("sumo.step");   // once, in the constructor
//   { auto t = stage_.time(); env.step(u); }     // per call
class ProfileStage {
 public:
  ProfileStage() = default;
  explicit ProfileStage(ProfileStat* stat) : stat_(stat) {}
  class Timer {
   public:
    explicit Timer(ProfileStat* stat) noexcept
        : stat_(stat),
          t0_(stat ? std::chrono::steady_clock::now().time_since_epoch().count() : 0) {}
    ~Timer() {
      if (stat_) stat_->add(std::chrono::steady_clock::now().time_since_epoch().count() - t0_);
    }
    Timer(const Timer&) = delete;
    Timer& operator=(const Timer&) = delete;

   private:
    ProfileStat* stat_;
    int64_t t0_;
  };
  [[nodiscard]] Timer time() const noexcept { return Timer(stat_); }
  bool enabled() const noexcept { return stat_ != nullptr; }

 private:
  ProfileStat* stat_ = nullptr;
};

// --- typed endpoints -------------------------------------------------------------------------

// A sample loaned from a publisher: fill it, then publish(std::move(loan)). A loan that is never
// published is returned to DDS when destroyed. In one container the sample is DDS's own and no
// byte is copied. On a topic that crosses containers (Fast DDS's data sharing) DDS would place
// it 4 bytes off the type's 8-byte alignment, which no C++ code may read or write: there the
// loan is an aligned buffer of the publisher's, copied into DDS's shared pool when published, and
// each reader in another process gets an aligned copy too (one copy a side, no serialization
// format change; graph/src/container.cpp, Writer).
template <class Msg>
class Loan {
 public:
  Loan(WriterPort* port, Msg* sample) : port_(port), sample_(sample) {}
  Loan(Loan&& o) noexcept : port_(o.port_), sample_(std::exchange(o.sample_, nullptr)) {}
  Loan& operator=(Loan&& o) noexcept {
    if (this != &o) {
      reset();
      port_ = o.port_;
      sample_ = std::exchange(o.sample_, nullptr);
    }
    return *this;
  }
  Loan(const Loan&) = delete;
  Loan& operator=(const Loan&) = delete;
  ~Loan() { reset(); }

  Msg* operator->() noexcept { return sample_; }
  Msg& operator*() noexcept { return *sample_; }
  Msg* get() noexcept { return sample_; }

 private:
  template <class>
  friend class Publisher;
  void reset() noexcept {
    if (sample_) port_->discard_loan(std::exchange(sample_, nullptr));
  }
  Msg* release() noexcept { return std::exchange(sample_, nullptr); }

  WriterPort* port_;
  Msg* sample_;
};

template <class Msg>
class Publisher {
 public:
  Publisher() = default;
  explicit Publisher(WriterPort* port) : port_(port) {}

  // A sample in DDS memory, its contents unspecified (a recycled sample): set every field you
  // publish, counts included. Plain types only (compile-time check). Throws GraphError when the
  // writer's loan pool is exhausted.
  Loan<Msg> loan() { return make_loan(false); }
  // The same, zero-filled first (costs a memset of the sample).
  Loan<Msg> loan_zeroed() { return make_loan(true); }
  // Publishes a loaned sample without copying it.
  void publish(Loan<Msg>&& sample) { port_->publish_loan(sample.release()); }
  // Publishes by serializing a copy of `sample` (any type).
  void publish(const Msg& sample) { port_->publish_copy(&sample); }

  std::size_t matched_readers() const { return port_->matched_readers(); }
  const std::string& topic() const { return port_->topic(); }  // resolved ROS name
  // Blocks until every matched reliable reader acknowledged all samples (rclcpp's
  // wait_for_all_acked); false after `timeout`.
  bool wait_for_all_acked(std::chrono::nanoseconds timeout) {
    return port_->wait_for_all_acked(timeout);
  }
  explicit operator bool() const noexcept { return port_ != nullptr; }

 private:
  Loan<Msg> make_loan(bool zeroed) {
    static_assert(idl::MsgTraits<Msg>::plain,
                  "loan() needs a plain type (no strings or sequences); use publish(const Msg&)");
    return Loan<Msg>(port_, static_cast<Msg*>(port_->loan(zeroed)));
  }

  WriterPort* port_ = nullptr;
};

// Returns an error text for a sample that must not be acted on (NaN, count over capacity), or
// nothing. A rejected sample is logged as a warning and dropped.
template <class Msg>
using Validator = std::function<std::optional<std::string>(const Msg&)>;

template <class Msg>
struct SubscriptionOptions {
  Qos qos = Qos::ros_default();
  Validator<Msg> validate;
  // Deserialize into a private sample instead of reading it in place (the default reads loaned
  // plain samples without a copy). For measurements and for keeping samples.
  bool copy = false;
};

// --- the context ---------------------------------------------------------------------------

class Parameters;

class Context {
 public:
  Context(Backend& backend, std::string name, std::string ns, std::string plugin,
          Parameters& params, std::string location);

  const std::string& name() const noexcept { return name_; }      // instance name
  const std::string& ns() const noexcept { return ns_; }          // namespace, "/" at the root
  const std::string& plugin() const noexcept { return plugin_; }  // "demo::Talker"
  std::string fully_qualified_name() const;                       // "/ns/name"
  const Logger& log() const noexcept { return logger_; }
  bool describing() const;

  // A required parameter (a tunable: no silent default). Throws ParameterError naming the file,
  // line and column when missing or of the wrong type (describing: recorded, returns T{}).
  template <class T>
  T param(const std::string& name);
  // A structural option with a default.
  template <class T>
  T param(const std::string& name, const T& default_value);

  // A parameter that may change while the component runs (a gain, a noise level): read like
  // param() above, and then `on_change(value)` runs on the component's executor (never
  // concurrently with its callbacks) for every value a ROS 2 client sets through the parameter
  // services (`ros2 param set`, `iahrl param set`). It returns why it refuses the value, or
  // nothing to accept it. Every other parameter is read-only once the component is constructed.
  template <class T>
  using OnChange = std::function<std::optional<std::string>(const T&)>;
  template <class T>
  T param_live(const std::string& name, OnChange<T> on_change);
  template <class T>
  T param_live(const std::string& name, const T& default_value, OnChange<T> on_change);
  // Makes a parameter already read with param() live (a config read in one place, some of its
  // fields live): the declaration (required or with its default) stays as param() made it.
  template <class T>
  void live(const std::string& name, OnChange<T> on_change);

  // Every component also has a live `log_level` (debug|info|warn|error; default
  // IAHRL_LOG_LEVEL's, else info), the threshold of log() and of its /rosout lines.

  // A publisher on `topic` (resolved against the namespace, node name and the bringup's
  // remaps). The topic's type is Msg's ROS 2 type; a second publisher or subscription on the
  // same topic with another type is a bringup error.
  template <class Msg>
  Publisher<Msg> publisher(const std::string& topic, const Qos& qos = Qos::ros_default()) {
    return Publisher<Msg>(create_writer({topic, &idl::MsgTraits<Msg>::info(), qos, false}));
  }

  // A subscription; `callback(const Msg&)` or `callback(const Msg&, const SampleMeta&)` runs on
  // the executor. The sample is valid during the callback only.
  template <class Msg, class F>
  void subscribe(const std::string& topic, F&& callback, SubscriptionOptions<Msg> options = {}) {
    SampleHandler handler = [this, cb = std::forward<F>(callback),
                             validate = std::move(options.validate),
                             rejections = std::make_shared<RejectionLog>(topic)](
                                const void* p, const SampleMeta& meta) mutable {
      const Msg& msg = *static_cast<const Msg*>(p);
      if (validate) {
        if (std::optional<std::string> problem = validate(msg)) {
          rejections->reject(logger_, *problem, meta);
          return;
        }
      }
      if constexpr (std::is_invocable_v<F&, const Msg&, const SampleMeta&>) {
        cb(msg, meta);
      } else {
        cb(msg);
      }
    };
    create_reader({topic, &idl::MsgTraits<Msg>::info(), options.qos, options.copy},
                  std::move(handler));
  }

  // Subscribes to a topic of any type, known to this build or not, delivering serialized
  // payloads (as rclcpp's GenericSubscription): for recorders and bridges.
  void subscribe_serialized(const std::string& topic, const std::string& type, const Qos& qos,
                            SerializedHandler callback);
  // Publishes serialized payloads of any type (bag playback).
  SerializedWriterPort& publisher_serialized(const std::string& topic, const std::string& type,
                                             const Qos& qos);
  // Calls `callback` on the executor for every ROS topic a writer on the domain offers: those
  // already discovered at once, later ones as they appear (one call per topic and type).
  void watch_topics(std::function<void(const TopicInfo&)> callback);

  // Calls `callback` every `period` of wall time or of sim time (/clock).
  void timer(std::chrono::nanoseconds period, std::function<void()> callback,
             ClockKind clock = ClockKind::kWall);

  // Now on the wall clock or on the sim clock (0 until the first /clock sample).
  Time now(ClockKind clock = ClockKind::kWall) const;

  // Asks the container to stop after the current callback with this exit code (0: done).
  void request_shutdown(int exit_code = 0);

  // Before long work in a callback after publishing (a SAC update): lets idle executor threads
  // take what this callback queued instead of waiting for it to return. Only matters for
  // containers with `wake: lazy` (see Executor); elsewhere a no-op.
  void wake_idle_threads();

  // A stage of this component's callbacks to profile (see ProfileStage); call in the constructor.
  ProfileStage profile_stage(const std::string& name);

 private:
  WriterPort* create_writer(const EndpointRequest& request);
  void create_reader(const EndpointRequest& request, SampleHandler handler);

  Backend& backend_;
  std::string name_;
  std::string ns_;
  std::string plugin_;
  Parameters& params_;
  std::string location_;  // of the component's bringup entry, for errors
  Logger logger_;
};

// --- registration --------------------------------------------------------------------------

// A constructed component, type-erased.
using ComponentPtr = std::unique_ptr<void, void (*)(void*)>;
using ComponentFactory = ComponentPtr (*)(Context&);

struct ComponentEntry {
  const char* class_name;
  ComponentFactory factory;
};

namespace detail {

// The components registered in this shared library (each library has its own copy).
std::vector<ComponentEntry>& library_components();

struct Registrar {
  Registrar(const char* class_name, ComponentFactory factory) {
    library_components().push_back({class_name, factory});
  }
};

template <class T>
ComponentPtr make_component(Context& ctx) {
  static_assert(std::is_constructible_v<T, Context&>,
                "a component needs a constructor taking iahrl::graph::Context&");
  return ComponentPtr(new T(ctx), [](void* p) { delete static_cast<T*>(p); });
}

}  // namespace detail
}  // namespace iahrl::graph

#define IAHRL_DETAIL_CONCAT2(a, b) a##b
#define IAHRL_DETAIL_CONCAT(a, b) IAHRL_DETAIL_CONCAT2(a, b)

// Registers a component class under its fully qualified name (without a leading "::"), e.g.
// IAHRL_REGISTER_COMPONENT(route::OmplRoutePlanner). Use once per class, at namespace scope on the
// last lines of its .cpp. The build indexes the class to this library (iahrl_add_component).
#define IAHRL_REGISTER_COMPONENT(Class)                                                    \
  namespace {                                                                              \
  const ::iahrl::graph::detail::Registrar IAHRL_DETAIL_CONCAT(iahrl_registrar_, __LINE__)( \
      #Class, &::iahrl::graph::detail::make_component<Class>);                             \
  }
