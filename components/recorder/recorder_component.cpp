// recorder::McapRecorder: records topics of the domain (every one, a list, or a regex), of any
// type and from any participant, into a rosbag2-compatible MCAP bag.

#include <chrono>
#include <map>
#include <memory>
#include <set>

#include "iahrl/graph/component.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/idl/type_info.hpp"
#include "recorder_core.hpp"

namespace recorder {

using iahrl::graph::Context;
using iahrl::graph::Qos;
using iahrl::graph::TopicInfo;

class McapRecorder {
 public:
  explicit McapRecorder(Context& ctx)
      : ctx_(ctx),
        output_(ctx.param<std::string>("output")),
        filter_(ctx.param<std::vector<std::string>>("topics", {}),
                ctx.param<std::string>("regex", "")),
        compression_(
            iahrl::graph::mcap::parse_compression(ctx.param<std::string>("compression", "zstd"))),
        chunk_size_(ctx.param<int64_t>("chunk_size_bytes", 1 << 20)),
        duration_s_(ctx.param<double>("duration_s", 0.0)) {
    if (chunk_size_ < 1) throw std::invalid_argument("chunk_size_bytes must be positive");
    if (ctx.describing()) return;
    recording_ =
        std::make_unique<Recording>(output_, compression_, static_cast<std::size_t>(chunk_size_));
    ctx.log().info("recording to ", recording_->mcap_path());
    ctx.watch_topics([this](const TopicInfo& t) { on_topic(t); });
    if (duration_s_ > 0) {
      ctx.timer(std::chrono::nanoseconds(static_cast<int64_t>(duration_s_ * 1e9)),
                [this] { ctx_.request_shutdown(0); });
    }
  }

  ~McapRecorder() {
    if (!recording_) return;
    try {
      recording_->close();
      ctx_.log().info("closed ", recording_->mcap_path(), " with ", recording_->messages(),
                      " messages");
    } catch (const std::exception& e) {
      ctx_.log().error("closing the bag failed: ", e.what());
    }
  }

 private:
  void on_topic(const TopicInfo& t) {
    if (!filter_.accepts(t.topic) || channels_.count(t.topic) || refused_.count(t.topic)) return;
    const iahrl::idl::TypeInfo* info = iahrl::idl::find_type(t.type);
    // Keep everything a reliable writer sends; match the writer's durability (latched maps).
    Qos qos = t.reliable ? Qos::ros_default() : Qos::sensor_data();
    qos.history = Qos::History::kKeepAll;
    if (t.transient_local) qos.durability = Qos::Durability::kTransientLocal;
    // Subscribed before its channel is added, so a topic the recorder may not read (DDS
    // Security: the enclave's permissions do not grant it) leaves no empty channel in the bag.
    // Its first samples wait for this callback to return: both run in this component's group.
    auto channel = std::make_shared<uint16_t>(0);
    try {
      ctx_.subscribe_serialized(
          t.topic, t.type, qos,
          [this, channel](const std::vector<uint8_t>& payload, const iahrl::graph::SampleMeta& m) {
            try {
              recording_->write(*channel, static_cast<uint64_t>(m.reception_timestamp_ns),
                                static_cast<uint64_t>(m.source_timestamp_ns), payload);
            } catch (const iahrl::graph::mcap::McapError& e) {
              // The file keeps every completed chunk; close it and stop (reported by name).
              try {
                recording_->close();
              } catch (...) {
              }
              throw iahrl::graph::GraphError(std::string("recording failed: ") + e.what());
            }
          });
    } catch (const iahrl::graph::AccessDenied& e) {  // any other failure stops the recorder
      refused_.insert(t.topic);
      ctx_.log().warn(t.topic, ": not recorded: ", e.what());
      return;
    }
    if (!info) ctx_.log().warn(t.topic, ": type ", t.type, " is unknown here; schema left empty");
    // The writers' hash as announced (rosbag2 takes the endpoints'), else our type table's.
    const std::string hash = !t.type_hash.empty() ? t.type_hash : info ? info->type_hash : "";
    *channel = recording_->add_topic(t.topic, t.type, info ? info->definition : "", t.reliable,
                                     t.transient_local, hash);
    channels_[t.topic] = *channel;
    ctx_.log().info("recording ", t.topic, " [", t.type, "]");
  }

  Context& ctx_;
  std::string output_;
  TopicFilter filter_;
  iahrl::graph::mcap::Compression compression_;
  int64_t chunk_size_;
  double duration_s_;
  std::unique_ptr<Recording> recording_;
  std::map<std::string, uint16_t> channels_;
  std::set<std::string> refused_;  // topics its permissions do not grant (said once)
};

}  // namespace recorder

IAHRL_REGISTER_COMPONENT(recorder::McapRecorder)
