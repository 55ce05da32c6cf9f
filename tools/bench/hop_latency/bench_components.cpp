// Components of the hop-latency benchmark: a source that stamps plain samples of a fixed size,
// a relay, and a sink that records one-way latency (same host, CLOCK_MONOTONIC).

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>
#include <thread>
#include <vector>

#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl_bench_msgs/msg/payload16_k.hpp"
#include "iahrl_bench_msgs/msg/payload1_k.hpp"
#include "iahrl_bench_msgs/msg/payload1_m.hpp"
#include "iahrl_bench_msgs/msg/payload256_k.hpp"
#include "iahrl_bench_msgs/msg/payload4_k.hpp"
#include "iahrl_bench_msgs/msg/payload4_m.hpp"
#include "iahrl_bench_msgs/msg/payload64_k.hpp"
#include "iahrl_msgs/msg/ping.hpp"

namespace bench {

using iahrl::graph::Context;
using iahrl::graph::Qos;

int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

Qos bench_qos(Context& ctx) {
  Qos q = ctx.param<bool>("reliable") ? Qos::ros_default() : Qos::sensor_data();
  return q.keep_last(4);
}

// Publishes `warmup + count` samples, one every period_us, once a reader has matched. With
// `loan` the sample is loaned and only its header is written (zero-copy); without, a
// preallocated sample is published by copy (serialized).
template <class T>
class Source {
 public:
  explicit Source(Context& ctx)
      : period_us_(ctx.param<int64_t>("period_us")),
        total_(ctx.param<int64_t>("count") + ctx.param<int64_t>("warmup", 20)),
        loan_(ctx.param<bool>("loan")),
        pub_(ctx.publisher<T>("~/out", bench_qos(ctx))) {
    if (ctx.describing()) return;
    if (!loan_) sample_ = std::make_unique<T>();
    ctx.timer(std::chrono::microseconds(period_us_), [this] { tick(); });
  }

 private:
  void tick() {
    if (pub_.matched_readers() == 0) return;
    if (settle_ < 100) {  // let every endpoint finish matching first
      ++settle_;
      return;
    }
    if (sent_ >= static_cast<uint64_t>(total_)) return;
    if (loan_) {
      auto s = pub_.loan();
      s->seq(sent_++);
      s->sent_steady_ns(steady_ns());
      pub_.publish(std::move(s));
    } else {
      sample_->seq(sent_++);
      sample_->sent_steady_ns(steady_ns());
      pub_.publish(*sample_);
    }
  }

  int64_t period_us_;
  int64_t total_;
  bool loan_;
  iahrl::graph::Publisher<T> pub_;
  std::unique_ptr<T> sample_;
  int settle_ = 0;
  uint64_t sent_ = 0;
};

// Republishes the header of each sample in a new loaned sample (a hop of a chain).
template <class T>
class Relay {
 public:
  explicit Relay(Context& ctx) : pub_(ctx.publisher<T>("~/out", bench_qos(ctx))) {
    iahrl::graph::SubscriptionOptions<T> o;
    o.qos = bench_qos(ctx);
    ctx.subscribe<T>(
        "~/in",
        [this](const T& in) {
          auto s = pub_.loan();
          s->seq(in.seq());
          s->sent_steady_ns(in.sent_steady_ns());
          pub_.publish(std::move(s));
        },
        o);
  }

 private:
  iahrl::graph::Publisher<T> pub_;
};

// Records the one-way latency of `count` samples after `warmup`, writes
// "median p90 p99 min max received" (µs) to result_file and stops the container.
template <class T>
class Sink {
 public:
  explicit Sink(Context& ctx)
      : ctx_(ctx),
        count_(ctx.param<int64_t>("count")),
        warmup_(ctx.param<int64_t>("warmup", 20)),
        idle_s_(ctx.param<double>("idle_s", 3.0)),
        result_file_(ctx.param<std::string>("result_file")) {
    iahrl::graph::SubscriptionOptions<T> o;
    o.qos = bench_qos(ctx);
    o.copy = ctx.param<bool>("copy");
    ctx.subscribe<T>(
        "~/in", [this](const T& s) { on_sample(s); }, o);
    latencies_.reserve(static_cast<std::size_t>(count_));
    if (ctx.describing()) return;
    // Samples that never come (lost by a best-effort link, or a reliable one's writer overwrote
    // them before the reader had them): after idle_s without one, report what arrived.
    ctx.timer(std::chrono::milliseconds(100), [this] {
      if (!latencies_.empty() && steady_ns() - last_ns_ > static_cast<int64_t>(idle_s_ * 1e9))
        finish();
    });
  }

 private:
  void on_sample(const T& s) {
    const int64_t now = steady_ns();
    last_ns_ = now;
    if (static_cast<int64_t>(s.seq()) < warmup_) return;
    latencies_.push_back(static_cast<double>(now - s.sent_steady_ns()) * 1e-3);
    if (static_cast<int64_t>(latencies_.size()) >= count_) finish();
  }

  // Writes median, p90, p99, min, max and how many arrived, then stops the container.
  void finish() {
    if (done_ || latencies_.empty()) return;
    done_ = true;
    std::vector<double> v = latencies_;
    std::sort(v.begin(), v.end());
    auto q = [&](double p) {
      return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
    };
    std::ofstream(result_file_) << q(0.5) << " " << q(0.9) << " " << q(0.99) << " " << v.front()
                                << " " << v.back() << " " << v.size() << "\n";
    ctx_.request_shutdown(0);
  }

  Context& ctx_;
  int64_t count_;
  int64_t warmup_;
  double idle_s_;
  std::string result_file_;
  std::vector<double> latencies_;
  int64_t last_ns_ = 0;
  bool done_ = false;
};

// Publishes `count` samples as fast as the reliable keep-all writer accepts them (a write that
// times out on a full history is retried), waits until the readers acknowledged them all (at
// most drain_s seconds), and stops the container. For recording throughput.
template <class T>
class Flood {
 public:
  explicit Flood(Context& ctx)
      : ctx_(ctx),
        count_(ctx.param<int64_t>("count")),
        drain_s_(ctx.param<double>("drain_s", 2.0)),
        pub_(ctx.publisher<T>("~/out", Qos{Qos::Reliability::kReliable, Qos::Durability::kVolatile,
                                           Qos::History::kKeepAll, 1})) {
    if (ctx.describing()) return;
    ctx.timer(std::chrono::milliseconds(10), [this] { tick(); });
  }

 private:
  void tick() {
    if (done_ || pub_.matched_readers() == 0) return;
    if (++settle_ < 50) return;  // let the reader's side finish matching
    const auto t0 = std::chrono::steady_clock::now();
    const auto patience = std::chrono::duration<double>(drain_s_);
    for (int64_t i = 0; i < count_; ++i) {
      const auto since = std::chrono::steady_clock::now();
      while (true) {
        try {
          auto s = pub_.loan();
          s->seq(static_cast<uint64_t>(i));
          s->sent_steady_ns(steady_ns());
          pub_.publish(std::move(s));
          break;
        } catch (const iahrl::graph::GraphError&) {
          // history full: the readers are behind; give up (and stop) when they stay stuck
          if (std::chrono::steady_clock::now() - since > patience) {
            ctx_.log().error("sample ", i, " found the history full for ", drain_s_,
                             " s: the readers stopped taking samples");
            done_ = true;
            ctx_.request_shutdown(1);
            return;
          }
          std::this_thread::sleep_for(std::chrono::microseconds(100));
        }
      }
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ctx_.log().info("published ", count_, " samples in ", s, " s");
    done_ = true;
    // Stop once the readers have everything (or after drain_s): nothing is lost to the stop.
    if (!pub_.wait_for_all_acked(std::chrono::nanoseconds(static_cast<int64_t>(drain_s_ * 1e9)))) {
      ctx_.log().warn("readers did not acknowledge everything within ", drain_s_, " s");
    }
    ctx_.request_shutdown(0);
  }

  Context& ctx_;
  int64_t count_;
  double drain_s_;
  iahrl::graph::Publisher<T> pub_;
  int settle_ = 0;
  bool done_ = false;
};

// A small sample: iahrl_msgs/Ping (40 bytes); its fields match the payloads' (seq, sent time).
using FloodPing = Flood<iahrl_msgs::msg::Ping>;

#define IAHRL_BENCH_SIZE(N)                                    \
  using Source##N = Source<iahrl_bench_msgs::msg::Payload##N>; \
  using Relay##N = Relay<iahrl_bench_msgs::msg::Payload##N>;   \
  using Sink##N = Sink<iahrl_bench_msgs::msg::Payload##N>;     \
  using Flood##N = Flood<iahrl_bench_msgs::msg::Payload##N>;
IAHRL_BENCH_SIZE(1K)
IAHRL_BENCH_SIZE(4K)
IAHRL_BENCH_SIZE(16K)
IAHRL_BENCH_SIZE(64K)
IAHRL_BENCH_SIZE(256K)
IAHRL_BENCH_SIZE(1M)
IAHRL_BENCH_SIZE(4M)
#undef IAHRL_BENCH_SIZE

}  // namespace bench

IAHRL_REGISTER_COMPONENT(bench::Source1K)
IAHRL_REGISTER_COMPONENT(bench::Source4K)
IAHRL_REGISTER_COMPONENT(bench::Source16K)
IAHRL_REGISTER_COMPONENT(bench::Source64K)
IAHRL_REGISTER_COMPONENT(bench::Source256K)
IAHRL_REGISTER_COMPONENT(bench::Source1M)
IAHRL_REGISTER_COMPONENT(bench::Source4M)
IAHRL_REGISTER_COMPONENT(bench::Relay1K)
IAHRL_REGISTER_COMPONENT(bench::Relay4K)
IAHRL_REGISTER_COMPONENT(bench::Relay16K)
IAHRL_REGISTER_COMPONENT(bench::Relay64K)
IAHRL_REGISTER_COMPONENT(bench::Relay256K)
IAHRL_REGISTER_COMPONENT(bench::Relay1M)
IAHRL_REGISTER_COMPONENT(bench::Relay4M)
IAHRL_REGISTER_COMPONENT(bench::FloodPing)
IAHRL_REGISTER_COMPONENT(bench::Flood1K)
IAHRL_REGISTER_COMPONENT(bench::Flood64K)
IAHRL_REGISTER_COMPONENT(bench::Flood1M)
IAHRL_REGISTER_COMPONENT(bench::Sink1K)
IAHRL_REGISTER_COMPONENT(bench::Sink4K)
IAHRL_REGISTER_COMPONENT(bench::Sink16K)
IAHRL_REGISTER_COMPONENT(bench::Sink64K)
IAHRL_REGISTER_COMPONENT(bench::Sink256K)
IAHRL_REGISTER_COMPONENT(bench::Sink1M)
IAHRL_REGISTER_COMPONENT(bench::Sink4M)
