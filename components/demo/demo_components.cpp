// Small components that exercise the framework: the quick-start demo (talker, listener) and
// the framework's own tests (echo, thrower). Each shows one convention of component.hpp.

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include "iahrl/graph/component.hpp"
#include "iahrl_msgs/msg/ping.hpp"
#include "std_msgs/msg/string.hpp"

namespace demo {

using iahrl::graph::Context;
using iahrl::graph::Qos;
using iahrl_msgs::msg::Ping;

// The QoS of ~/ping: `ping_reliability` is reliable (ROS 2's default profile, the default) or
// best_effort (the sensor-data profile, keep last 10).
Qos ping_qos(Context& ctx) {
  const std::string r = ctx.param<std::string>("ping_reliability", "reliable");
  if (r == "reliable") return Qos::ros_default();
  if (r == "best_effort") return Qos::sensor_data().keep_last(10);
  throw std::invalid_argument("ping_reliability must be reliable or best_effort, got '" + r + "'");
}

int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Publishes "<text>: N" on ~/chatter (std_msgs/String, a copy; `text` "hello world", a live
// parameter: `ros2 param set /talker text hi`) and a Ping on ~/ping (plain, loaned) every
// 1/rate_hz seconds, `count` times (0: forever).
class Talker {
 public:
  explicit Talker(Context& ctx)
      : ctx_(ctx),
        rate_hz_(ctx.param<double>("rate_hz")),
        count_(ctx.param<int64_t>("count", 0)),
        text_(
            ctx.param_live<std::string>("text", "hello world",
                                        [this](const std::string& t) -> std::optional<std::string> {
                                          if (t.empty()) return "must not be empty";
                                          text_ = t;
                                          return std::nullopt;
                                        })),
        chatter_(ctx.publisher<std_msgs::msg::String>("chatter")),
        ping_(ctx.publisher<Ping>("ping", ping_qos(ctx))) {
    if (rate_hz_ <= 0.0) throw std::invalid_argument("rate_hz must be positive");
    if (ctx.describing()) return;
    ctx.timer(std::chrono::nanoseconds(static_cast<int64_t>(1e9 / rate_hz_)), [this] { tick(); });
  }

 private:
  void tick() {
    if (count_ > 0 && sent_ >= static_cast<uint64_t>(count_)) return;
    std_msgs::msg::String text;
    text.data(text_ + ": " + std::to_string(sent_));
    chatter_.publish(text);
    auto ping = ping_.loan();
    ping->stamp().step(sent_);
    ping->stamp().episode(0);
    ping->stamp().sim_time().sec(0);
    ping->stamp().sim_time().nanosec(0);
    ping->seq(sent_);
    ping->sent_steady_ns(steady_ns());
    ping_.publish(std::move(ping));
    ctx_.log().info("published ", text.data());
    ++sent_;
  }

  Context& ctx_;
  double rate_hz_;
  int64_t count_;
  std::string text_;
  iahrl::graph::Publisher<std_msgs::msg::String> chatter_;
  iahrl::graph::Publisher<Ping> ping_;
  uint64_t sent_ = 0;
};

// Logs what arrives on ~/chatter and ~/ping; after `expect` pings (0: never) it asks the
// container to stop with exit code 0. Rejects pings without a send time (validation hook).
class Listener {
 public:
  explicit Listener(Context& ctx) : ctx_(ctx), expect_(ctx.param<int64_t>("expect", 0)) {
    ctx.subscribe<std_msgs::msg::String>(
        "chatter", [this](const std_msgs::msg::String& m) { ctx_.log().info("heard ", m.data()); });
    iahrl::graph::SubscriptionOptions<Ping> options;
    options.qos = ping_qos(ctx);
    options.validate = [](const Ping& p) -> std::optional<std::string> {
      if (p.sent_steady_ns() <= 0) return "sent_steady_ns is not set";
      return std::nullopt;
    };
    ctx.subscribe<Ping>(
        "ping", [this](const Ping& p) { on_ping(p); }, options);
  }

 private:
  void on_ping(const Ping& p) {
    ++received_;
    ctx_.log().info("ping ", p.seq(), " after ", (steady_ns() - p.sent_steady_ns()) / 1000, " us");
    if (expect_ > 0 && received_ == static_cast<uint64_t>(expect_)) {
      ctx_.log().info("received all ", expect_, " pings; done");
      ctx_.request_shutdown(0);
    }
  }

  Context& ctx_;
  int64_t expect_;
  uint64_t received_ = 0;
};

// Republishes every Ping from ~/input on ~/output through a loan (a zero-copy relay).
class Echo {
 public:
  explicit Echo(Context& ctx) : out_(ctx.publisher<Ping>("~/output")) {
    ctx.subscribe<Ping>("~/input", [this](const Ping& in) {
      auto s = out_.loan();
      *s = in;
      out_.publish(std::move(s));
    });
  }

 private:
  iahrl::graph::Publisher<Ping> out_;
};

// Throws where told ("constructor", "callback" on ~/input, or "timer"), to test the exception
// boundary.
class Thrower {
 public:
  explicit Thrower(Context& ctx) : where_(ctx.param<std::string>("where")) {
    if (where_ != "constructor" && where_ != "late_constructor" && where_ != "callback" &&
        where_ != "timer") {
      throw std::invalid_argument(
          "where must be constructor, late_constructor, callback or timer, got '" + where_ + "'");
    }
    // (the handler reads nothing of `this`: under late_constructor a sample that reached it
    // would find the object gone, and the log line says so instead of undefined behaviour)
    ctx.subscribe<Ping>("~/input", [&ctx, where = where_](const Ping&) {
      if (where == "callback") throw std::runtime_error("thrown in a callback, as asked");
      if (where == "late_constructor")
        ctx.log().error("a sample reached a component whose constructor threw");
    });
    if (ctx.describing()) return;
    if (where_ == "constructor") throw std::runtime_error("thrown in the constructor, as asked");
    if (where_ == "late_constructor") {  // samples arrive (and queue) while it still constructs
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      throw std::runtime_error("thrown late in the constructor, as asked");
    }
    if (where_ == "timer") {
      ctx.timer(std::chrono::milliseconds(20),
                [] { throw std::runtime_error("thrown in a timer, as asked"); });
    }
  }

 private:
  std::string where_;
};

}  // namespace demo

IAHRL_REGISTER_COMPONENT(demo::Talker)
IAHRL_REGISTER_COMPONENT(demo::Listener)
IAHRL_REGISTER_COMPONENT(demo::Echo)
IAHRL_REGISTER_COMPONENT(demo::Thrower)
