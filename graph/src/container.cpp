#include "iahrl/graph/container.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <future>
#include <map>
#include <mutex>
#include <new>
#include <optional>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "iahrl/graph/backend.hpp"
#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/executor.hpp"
#include "iahrl/graph/naming.hpp"
#include "iahrl/graph/param_server.hpp"
#include "iahrl/graph/raw_type.hpp"
#include "iahrl/graph/transport.hpp"
#include "rcl_interfaces/msg/log.hpp"
#include "rcl_interfaces/msg/parameter_event.hpp"
#include "rosgraph_msgs/msg/clock.hpp"

namespace iahrl::graph {

namespace dds = eprosima::fastdds::dds;

namespace {

int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int64_t to_ns(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<int64_t>(t.seconds()) * 1000000000LL + t.nanosec();
}

// A DDS sample's memory passes between a writer's loans and the readers that take it through
// Fast DDS's payload pool, whose reference counts are atomics inside libfastrtps. Debian ships
// that library uninstrumented, so ThreadSanitizer cannot see the hand-over and reports a reader's
// last read of a sample and the writer's next write into the recycled payload as a race. These
// mark the hand-over where iahrl holds the sample: released after the last access, acquired
// before the first. Elsewhere they compile to nothing.
#if defined(__SANITIZE_THREAD__)
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
void sample_acquired(const void* p) { __tsan_acquire(const_cast<void*>(p)); }
void sample_released(const void* p) { __tsan_release(const_cast<void*>(p)); }
#else
void sample_acquired(const void*) {}
void sample_released(const void*) {}
#endif

// One sample's worth of memory at a given alignment.
class AlignedBuffer {
 public:
  AlignedBuffer() = default;
  AlignedBuffer(std::size_t size, std::size_t align)
      : p_(::operator new(size, std::align_val_t(align))), align_(align) {}
  // Takes back memory that release() gave out.
  static AlignedBuffer adopt(void* p, std::size_t align) noexcept {
    AlignedBuffer b;
    b.p_ = p;
    b.align_ = align;
    return b;
  }
  AlignedBuffer(AlignedBuffer&& o) noexcept : p_(std::exchange(o.p_, nullptr)), align_(o.align_) {}
  AlignedBuffer& operator=(AlignedBuffer&& o) noexcept {
    std::swap(p_, o.p_);
    std::swap(align_, o.align_);
    return *this;
  }
  ~AlignedBuffer() {
    if (p_) ::operator delete(p_, std::align_val_t(align_));
  }
  void* get() const noexcept { return p_; }
  void* release() noexcept { return std::exchange(p_, nullptr); }
  explicit operator bool() const noexcept { return p_ != nullptr; }

 private:
  void* p_ = nullptr;
  std::size_t align_ = 1;
};

SampleMeta meta_of(const dds::SampleInfo& info) {
  SampleMeta m{to_ns(info.source_timestamp), to_ns(info.reception_timestamp), {}};
  const auto& guid = info.sample_identity.writer_guid();
  std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value),
            m.publisher_gid.begin());
  std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value),
            m.publisher_gid.begin() + 12);
  return m;
}

}  // namespace

struct Container::Impl : Backend, dds::DomainParticipantListener {
  // One loaded component (or a tool context) and everything it owns.
  struct Record {
    std::string plugin;
    std::string name;
    std::string ns;
    Remaps remaps;
    Parameters params;
    std::unique_ptr<Context> ctx;
    ComponentPtr object{nullptr, [](void*) {}};
    Executor::Group* group = nullptr;
    std::vector<Guid> readers;
    std::vector<Guid> writers;
    std::atomic<bool> failed{false};
    std::unique_ptr<ParameterServer> param_server;  // when options.parameter_services
    // IAHRL_PROFILE_DIR: time per callback ("topic", "timer", …) and per named stage
    // (Context::profile_stage); written by the container at exit.
    std::map<std::string, ProfileStat> profile;
  };

  // A typed writer. Its loans are DDS's own samples, except where DDS places them off the
  // type's alignment: Fast DDS 2.9's data-sharing pool (topics that cross containers) puts a
  // sample 4 bytes past an 8-byte boundary (the encapsulation header before it), and reading or
  // writing a double there is undefined behaviour (UBSan reports it; a vectorised loop that
  // assumes the alignment may fault). There a loan is an aligned buffer of this writer's, and
  // publishing it writes a copy (one memcpy-sized serialization) into the pool.
  class Writer final : public WriterPort {
   public:
    Writer(dds::DataWriter* w, const idl::TypeInfo& type, std::string topic)
        : writer_(w), type_(type), topic_(std::move(topic)) {}
    void* loan(bool zeroed) override {
      if (!staged_.load(std::memory_order_relaxed)) {
        void* sample = dds_loan(zeroed);
        if (type_.cpp_align <= 1 || reinterpret_cast<std::uintptr_t>(sample) % type_.cpp_align == 0)
          return sample;
        writer_->discard_loan(sample);
        staged_.store(true, std::memory_order_relaxed);  // the pool's placement never changes
      }
      AlignedBuffer buffer;
      {
        std::lock_guard<std::mutex> lock(free_mutex_);
        if (!free_.empty()) {
          buffer = std::move(free_.back());
          free_.pop_back();
        }
      }
      if (!buffer) buffer = AlignedBuffer(type_.cpp_size, type_.cpp_align);
      if (zeroed) std::memset(buffer.get(), 0, type_.cpp_size);
      return buffer.release();  // back through publish_loan or discard_loan
    }
    void publish_loan(void* sample) override {
      if (staged_.load(std::memory_order_relaxed)) {
        const bool ok = writer_->write(sample);
        recycle(sample);
        if (!ok) throw GraphError("publishing on " + topic_ + " failed");
        return;
      }
      sample_released(sample);
      if (!writer_->write(sample)) {
        writer_->discard_loan(sample);
        throw GraphError("publishing on " + topic_ + " failed");
      }
    }
    void discard_loan(void* sample) noexcept override {
      if (staged_.load(std::memory_order_relaxed)) {
        recycle(sample);
      } else {
        writer_->discard_loan(sample);
      }
    }
    void publish_copy(const void* sample) override {
      if (!writer_->write(const_cast<void*>(sample))) {
        throw GraphError("publishing on " + topic_ + " failed");
      }
    }
    std::size_t matched_readers() const override {
      dds::PublicationMatchedStatus s;
      writer_->get_publication_matched_status(s);
      return static_cast<std::size_t>(s.current_count);
    }
    const std::string& topic() const override { return topic_; }
    bool wait_for_all_acked(std::chrono::nanoseconds timeout) override {
      const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
      return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
                 static_cast<int32_t>(s.count()), static_cast<uint32_t>((timeout - s).count()))) ==
             ReturnCode_t::RETCODE_OK;
    }

   private:
    void* dds_loan(bool zeroed) {
      void* sample = nullptr;
      // Zeroed here rather than by DDS, so that the zeroing comes after the hand-over mark.
      const ReturnCode_t rc = writer_->loan_sample(
          sample, dds::DataWriter::LoanInitializationKind::NO_LOAN_INITIALIZATION);
      if (rc != ReturnCode_t::RETCODE_OK) {
        throw GraphError("cannot loan a sample on " + topic_ + " (" + type_.ros_name +
                         "): pool exhausted or type not plain (code " + std::to_string(rc()) + ")");
      }
      sample_acquired(sample);
      if (zeroed) std::memset(sample, 0, type_.cpp_size);
      return sample;
    }
    void recycle(void* buffer) noexcept {
      AlignedBuffer b = AlignedBuffer::adopt(buffer, type_.cpp_align);
      std::lock_guard<std::mutex> lock(free_mutex_);
      try {
        free_.push_back(std::move(b));
      } catch (...) {  // no room in the free list: b frees the buffer
      }
    }

    dds::DataWriter* writer_;
    const idl::TypeInfo& type_;
    std::string topic_;
    std::atomic<bool> staged_{false};  // loans are this writer's aligned buffers
    std::mutex free_mutex_;
    std::vector<AlignedBuffer> free_;  // buffers of published or discarded staged loans
  };

  // The DDS listener of a subscription schedules one drain task per burst on the owner's
  // executor group; Derived::drain() takes what arrived.
  template <class Derived>
  struct ScheduledReader : dds::DataReaderListener {
    Impl* impl = nullptr;
    Record* owner = nullptr;
    dds::DataReader* reader = nullptr;
    std::string topic;
    std::atomic<bool> scheduled{false};

    void on_data_available(dds::DataReader*) override {
      if (!scheduled.exchange(true)) {
        impl->executor.post(owner->group, [this] {
          impl->guarded(*owner, topic, [this] { static_cast<Derived*>(this)->drain(); });
        });
      }
    }
  };

  // A typed subscription.
  struct Reader final : ScheduledReader<Reader> {
    const idl::TypeInfo* type = nullptr;
    SampleHandler handler;
    bool copy = false;
    void* copy_buffer = nullptr;  // copy mode: a private sample
    std::unique_ptr<dds::TopicDataType> copy_type;

    void drain() {
      scheduled.store(false);
      dds::SampleInfo info;
      if (copy) {
        while (reader->take_next_sample(copy_buffer, &info) == ReturnCode_t::RETCODE_OK) {
          if (info.valid_data) deliver(copy_buffer, info);
        }
        return;
      }
      dds::LoanableSequence<uint8_t> samples;
      dds::SampleInfoSeq infos;
      while (reader->take(samples, infos, 16) == ReturnCode_t::RETCODE_OK) {
        struct ReturnLoan {
          dds::DataReader* r;
          dds::LoanableSequence<uint8_t>& s;
          dds::SampleInfoSeq& i;
          ~ReturnLoan() {
            for (dds::LoanableCollection::size_type k = 0; k < i.length(); ++k)
              if (i[k].valid_data) sample_released(s.buffer()[k]);
            r->return_loan(s, i);
          }
        } guard{reader, samples, infos};
        for (dds::LoanableCollection::size_type k = 0; k < infos.length(); ++k) {
          if (!infos[k].valid_data) continue;
          sample_acquired(samples.buffer()[k]);
          deliver(samples.buffer()[k], infos[k]);
        }
      }
    }

    void deliver(const void* sample, const dds::SampleInfo& info) {
      if (owner->failed.load() || impl->executor.stopping()) return;
      // A sample read in place from Fast DDS's data-sharing pool sits off its type's alignment
      // (see Writer): the callback gets an aligned copy instead.
      const std::size_t align = type->cpp_align;
      if (align > 1 && reinterpret_cast<std::uintptr_t>(sample) % align != 0) {
        if (!aligned_copy) aligned_copy = AlignedBuffer(type->cpp_size, align);
        std::memcpy(aligned_copy.get(), sample, type->cpp_size);
        sample = aligned_copy.get();
      }
      handler(sample, meta_of(info));
    }

    AlignedBuffer aligned_copy;  // for samples DDS placed off alignment
  };

  // A subscription delivering serialized payloads. Types this container also uses typed are
  // taken typed and serialized again (a participant has one type support per name); all others
  // arrive as the bytes the writer sent.
  struct SerialReader final : ScheduledReader<SerialReader> {
    SerializedHandler handler;
    std::unique_ptr<dds::TopicDataType> typed;  // set when the type is registered typed
    void* typed_sample = nullptr;
    // `final`: the last drain at shutdown, after the executor stopped.
    void drain(bool final = false) {
      scheduled.store(false);
      dds::SampleInfo info;
      RawSample raw;
      void* into = typed ? typed_sample : &raw;
      // At a stop, leave what has not been taken for the final drain.
      while ((final || !impl->executor.stopping()) &&
             reader->take_next_sample(into, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data || owner->failed.load()) continue;
        if (typed) {
          eprosima::fastrtps::rtps::SerializedPayload_t payload(
              typed->getSerializedSizeProvider(typed_sample)());
          if (!typed->serialize(typed_sample, &payload)) {
            throw GraphError("cannot serialize a sample of " + topic);
          }
          raw.data.assign(payload.data, payload.data + payload.length);
        }
        handler(raw.data, meta_of(info));
      }
    }
  };

  class SerialWriter final : public SerializedWriterPort {
   public:
    SerialWriter(dds::DataWriter* w, std::string topic, std::unique_ptr<dds::TopicDataType> typed)
        : writer_(w), topic_(std::move(topic)), typed_(std::move(typed)) {
      if (typed_) typed_sample_ = typed_->createData();
    }
    ~SerialWriter() override {
      if (typed_) typed_->deleteData(typed_sample_);
    }
    void publish(const std::vector<uint8_t>& payload) override {
      bool ok;
      if (typed_) {
        eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<uint32_t>(payload.size()));
        std::memcpy(p.data, payload.data(), payload.size());
        p.length = static_cast<uint32_t>(payload.size());
        if (!typed_->deserialize(&p, typed_sample_)) {
          throw GraphError("a payload for " + topic_ + " does not decode as its type");
        }
        ok = writer_->write(typed_sample_);
      } else {
        sample_.data = payload;
        ok = writer_->write(&sample_);
      }
      if (!ok) throw GraphError("publishing on " + topic_ + " failed");
    }
    std::size_t matched_readers() const override {
      dds::PublicationMatchedStatus s;
      writer_->get_publication_matched_status(s);
      return static_cast<std::size_t>(s.current_count);
    }

   private:
    dds::DataWriter* writer_;
    std::string topic_;
    std::unique_ptr<dds::TopicDataType> typed_;
    void* typed_sample_ = nullptr;
    RawSample sample_;
  };

  struct Watcher {
    Record* owner;
    std::function<void(const TopicInfo&)> callback;
  };

  struct SimTimer {
    Record* owner;
    int64_t period_ns;
    int64_t due_ns;
    std::function<void()> callback;
  };

  Impl(ContainerOptions o, PluginIndex index)
      : loader(std::move(index)), options(std::move(o)), executor(options.threads, options.wake) {
    if (const char* dir = std::getenv("IAHRL_PROFILE_DIR")) profile_dir = dir;
  }

  // --- Backend ---------------------------------------------------------------------------

  bool describing() const override { return false; }

  Record& record_of(Context& ctx) {
    std::lock_guard lock(mutex);
    return *by_context.at(&ctx);
  }

  WriterPort* create_writer(Context& ctx, const EndpointRequest& r) override {
    Record& rec = record_of(ctx);
    const std::string ros = resolve_topic(r.topic, rec.ns, rec.name, rec.remaps);
    dds::Topic* t = topic_for(ros, *r.type);
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    apply(r.qos, sharing(ros), r.type->plain, q);
    q.user_data().data_vec(endpoint_user_data(r.type->type_hash, options.distro));
    dds::DataWriter* w = publisher->create_datawriter(t, q);
    if (!w) refused("cannot create a writer on " + ros + " (" + r.type->ros_name + ")");
    Writer* port = nullptr;
    {
      std::lock_guard lock(mutex);
      rec.writers.push_back(w->guid());
      writers.push_back(std::make_unique<Writer>(w, *r.type, ros));
      graph_dirty = true;
      port = writers.back().get();
    }
    // Writers of this participant are not reported by discovery; watchers hear of them here.
    topic_seen({ros, r.type->ros_name, r.qos.reliability == Qos::Reliability::kReliable,
                r.qos.durability == Qos::Durability::kTransientLocal, r.type->type_hash});
    return port;
  }

  void create_reader(Context& ctx, const EndpointRequest& r, SampleHandler handler) override {
    Record& rec = record_of(ctx);
    const std::string ros = resolve_topic(r.topic, rec.ns, rec.name, rec.remaps);
    dds::Topic* t = topic_for(ros, *r.type);
    auto entry = std::make_unique<Reader>();
    entry->impl = this;
    entry->owner = &rec;
    entry->type = r.type;
    entry->topic = ros;
    entry->handler = std::move(handler);
    entry->copy = r.copy_on_take;
    if (entry->copy) {
      entry->copy_type.reset(r.type->make_type());
      entry->copy_buffer = entry->copy_type->createData();
    }
    dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
    apply(r.qos, sharing(ros), q);
    q.user_data().data_vec(endpoint_user_data(r.type->type_hash, options.distro));
    // The listener is attached only once `reader` is set: a transient-local sample can arrive
    // during create_datareader(), and a drain scheduled then would take from a null reader. What
    // arrived before the listener is drained by the on_data_available() call below.
    entry->reader = subscriber->create_datareader(t, q, nullptr);
    if (!entry->reader) {
      refused("cannot create a reader on " + ros + " (" + r.type->ros_name + ")");
    }
    entry->reader->set_listener(entry.get());
    entry->on_data_available(entry->reader);
    std::lock_guard lock(mutex);
    rec.readers.push_back(entry->reader->guid());
    readers.push_back(std::move(entry));
    graph_dirty = true;
  }

  // The RIHS01 hash of a type this build knows by its ROS or DDS name, else "".
  static std::string known_type_hash(const std::string& type) {
    const idl::TypeInfo* info = idl::find_type(dds_type(type));
    return info ? info->type_hash : "";
  }

  // The topic of a serialized endpoint and, when the type is registered typed here, a type
  // support to convert with.
  std::pair<dds::Topic*, std::unique_ptr<dds::TopicDataType>> serialized_topic(
      const std::string& ros, const std::string& type) {
    const std::string name = dds_type(type);
    std::unique_ptr<dds::TopicDataType> typed;
    {
      std::lock_guard lock(mutex);
      auto reg = registered_types.find(name);
      if (reg == registered_types.end()) {
        dds::TypeSupport ts(new RawType(name));
        if (ts.register_type(participant) != ReturnCode_t::RETCODE_OK) {
          throw GraphError("cannot register serialized type " + name);
        }
        registered_types[name] = nullptr;
      } else if (reg->second) {
        // A component of this container publishes or subscribes it typed (a plugin's type may
        // be unknown to the type table): read and write it through that type support.
        typed.reset(reg->second->make_type());
      }
    }
    return {topic_named(ros, name), std::move(typed)};
  }

  void create_serialized_reader(Context& ctx, const SerializedRequest& r,
                                SerializedHandler handler) override {
    Record& rec = record_of(ctx);
    const std::string ros = resolve_topic(r.topic, rec.ns, rec.name, rec.remaps);
    auto [topic, typed] = serialized_topic(ros, r.type);
    auto entry = std::make_unique<SerialReader>();
    entry->impl = this;
    entry->owner = &rec;
    entry->topic = ros;
    entry->handler = std::move(handler);
    entry->typed = std::move(typed);
    if (entry->typed) entry->typed_sample = entry->typed->createData();
    dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
    apply(r.qos, DataSharing::kOff, q);
    if (r.qos.history == Qos::History::kKeepAll) {
      // A keep-all serialized reader is a recorder's: it never refuses a sample for want of room
      // (it holds what its callbacks have not taken yet). With Fast DDS's default 5000, a reader
      // in the writer's process that fell behind refused samples that were then never repaired
      // (intraprocess delivery), and the writer's history stayed full for good.
      q.resource_limits().max_samples = dds::LENGTH_UNLIMITED;
      q.resource_limits().max_samples_per_instance = dds::LENGTH_UNLIMITED;
      q.resource_limits().max_instances = dds::LENGTH_UNLIMITED;
    }
    q.user_data().data_vec(endpoint_user_data(known_type_hash(r.type), options.distro));
    entry->reader = subscriber->create_datareader(topic, q, nullptr);  // listener after: see above
    if (!entry->reader) refused("cannot create a serialized reader on " + ros);
    entry->reader->set_listener(entry.get());
    entry->on_data_available(entry->reader);
    std::lock_guard lock(mutex);
    rec.readers.push_back(entry->reader->guid());
    serial_readers.push_back(std::move(entry));
    graph_dirty = true;
  }

  SerializedWriterPort& create_serialized_writer(Context& ctx,
                                                 const SerializedRequest& r) override {
    Record& rec = record_of(ctx);
    const std::string ros = resolve_topic(r.topic, rec.ns, rec.name, rec.remaps);
    auto [topic, typed] = serialized_topic(ros, r.type);
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    apply(r.qos, DataSharing::kOff, false, q);
    q.user_data().data_vec(endpoint_user_data(known_type_hash(r.type), options.distro));
    dds::DataWriter* w = publisher->create_datawriter(topic, q);
    if (!w) refused("cannot create a serialized writer on " + ros);
    std::lock_guard lock(mutex);
    rec.writers.push_back(w->guid());
    serial_writers.push_back(std::make_unique<SerialWriter>(w, ros, std::move(typed)));
    graph_dirty = true;
    return *serial_writers.back();
  }

  void watch_topics(Context& ctx, std::function<void(const TopicInfo&)> callback) override {
    Record& rec = record_of(ctx);
    std::lock_guard lock(watch_mutex);
    watchers.push_back({&rec, std::move(callback)});
    for (const auto& [key, info] : discovered) {
      executor.post(rec.group, [this, &rec, cb = watchers.back().callback, info = info] {
        if (!rec.failed.load()) guarded(rec, "topic watch", [&] { cb(info); });
      });
    }
  }

  // A writer on a ROS topic exists (discovered remotely or created here).
  void topic_seen(const TopicInfo& info) {
    std::lock_guard lock(watch_mutex);
    if (!discovered.emplace(info.topic + "|" + info.type, info).second) return;
    for (const Watcher& w : watchers) {
      executor.post(w.owner->group, [this, w, info] {
        if (!w.owner->failed.load()) guarded(*w.owner, "topic watch", [&] { w.callback(info); });
      });
    }
  }

  void on_publisher_discovery(dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::REMOVED_WRITER) return;
    const std::string ros = ros_topic(info.info.topicName().to_string());
    if (ros.empty()) return;
    topic_seen({ros, ros_type(info.info.typeName().to_string()),
                info.info.m_qos.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS,
                info.info.m_qos.m_durability.kind == dds::TRANSIENT_LOCAL_DURABILITY_QOS,
                type_hash_from_user_data(info.info.m_qos.m_userData.data_vec())});
  }

  void create_timer(Context& ctx, std::chrono::nanoseconds period, ClockKind clock,
                    std::function<void()> callback) override {
    Record& rec = record_of(ctx);
    auto guarded_cb = [this, &rec, cb = std::move(callback)] {
      if (!rec.failed.load() && !timers_held.load()) guarded(rec, "timer", cb);
    };
    if (clock == ClockKind::kWall) {
      executor.add_timer(rec.group, period, std::move(guarded_cb));
      return;
    }
    std::lock_guard lock(sim_mutex);
    sim_timers.push_back(
        {&rec, period.count(), sim_now_ns.load() + period.count(), std::move(guarded_cb)});
  }

  Time now(ClockKind clock) const override {
    return Time{clock == ClockKind::kWall ? wall_ns() : sim_now_ns.load()};
  }

  void request_shutdown(Context&, int exit_code) override { stop(exit_code); }
  void wake_idle_threads() override { executor.wake_idle(); }

  void parameter_problem(Context&, const std::string& message) override {
    throw ParameterError(message);
  }

  bool profiling() const noexcept { return !profile_dir.empty(); }

  std::shared_ptr<const LogSink> log_sink() override { return rosout_sink; }

  // One line on /rosout as rcl_interfaces/msg/Log; a line logged while publishing one is dropped.
  void publish_rosout(const std::string& tag, LogLevel level, const std::string& text,
                      const std::source_location& where) {
    thread_local bool busy = false;
    if (busy) return;
    busy = true;
    struct Reset {
      bool& flag;
      ~Reset() { flag = false; }
    } reset{busy};
    rcl_interfaces::msg::Log line;
    const int64_t t = wall_ns();
    line.stamp().sec(static_cast<int32_t>(t / 1000000000LL));
    line.stamp().nanosec(static_cast<uint32_t>(t % 1000000000LL));
    static const uint8_t kLevels[] = {10, 20, 30, 40};  // DEBUG, INFO, WARN, ERROR
    line.level(kLevels[static_cast<int>(level)]);
    std::string name = tag.size() > 1 && tag.front() == '/' ? tag.substr(1) : tag;
    std::replace(name.begin(), name.end(), '/', '.');
    line.name(name);
    line.msg(text);
    line.file(where.file_name());
    line.function(where.function_name());
    line.line(where.line());
    std::lock_guard lock(rosout_mutex);
    if (rosout) rosout->write(&line);
  }

  void start_rosout() {
    const idl::TypeInfo& type = idl::MsgTraits<rcl_interfaces::msg::Log>::info();
    dds::Topic* t = topic_for("/rosout", type);
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    apply(Qos::latched().keep_last(1000), DataSharing::kOff, false, q);
    q.lifespan().duration = eprosima::fastrtps::Duration_t(10, 0);
    q.user_data().data_vec(endpoint_user_data(type.type_hash, options.distro));
    rosout = publisher->create_datawriter(t, q);
    if (!rosout) throw GraphError("cannot create the /rosout writer");
    topic_seen({"/rosout", type.ros_name, true, true, type.type_hash});
    rosout_sink = std::make_shared<const LogSink>(
        [this](const std::string& tag, LogLevel level, const std::string& text,
               const std::source_location& where) { publish_rosout(tag, level, text, where); });
  }

  void stop_rosout() {
    std::lock_guard lock(rosout_mutex);
    if (rosout) publisher->delete_datawriter(rosout);
    rosout = nullptr;
  }

  ProfileStat* profile_stat(Context& ctx, const std::string& name) override {
    if (!profiling()) return nullptr;
    Record& rec = record_of(ctx);
    std::lock_guard lock(profile_mutex);
    return &rec.profile["stage " + name];  // std::map: the address stays valid
  }

  // <IAHRL_PROFILE_DIR>/<container>.profile.csv: component, what, calls, total and longest ns;
  // first the span from the first callback's start to the last one's end, and the time some
  // callback was running (with several executor threads, callbacks overlap).
  void write_profile() const {
    const std::string file = profile_dir + "/" + options.name + ".profile.csv";
    std::FILE* f = std::fopen(file.c_str(), "w");
    if (!f) {
      Logger(options.name).error("cannot write the profile ", file);
      return;
    }
    std::fprintf(f, "component,what,count,total_ns,max_ns\n");
    std::fprintf(f, "%s,span,1,%lld,%lld\n", options.name.c_str(),
                 static_cast<long long>(last_callback_ns - first_callback_ns),
                 static_cast<long long>(last_callback_ns - first_callback_ns));
    std::fprintf(f, "%s,busy,1,%lld,%lld\n", options.name.c_str(), static_cast<long long>(busy_ns),
                 static_cast<long long>(busy_ns));
    for (const auto& rec : records) {
      for (const auto& [what, st] : rec->profile) {
        std::fprintf(f, "%s,%s,%llu,%lld,%lld\n", node_fqn(rec->ns, rec->name).c_str(),
                     what.c_str(), static_cast<unsigned long long>(st.count),
                     static_cast<long long>(st.total_ns), static_cast<long long>(st.max_ns));
      }
    }
    std::fclose(f);
    Logger(options.name).info("profile written to ", file);
  }

  // --- internals -------------------------------------------------------------------------

  DataSharing sharing(const std::string& ros_topic) const {
    return !secure && options.shared_topics.count(ros_topic) ? DataSharing::kOn : DataSharing::kOff;
  }

  // The topic `ros` with DDS type `type_name`, created on first use; a topic has one type.
  dds::Topic* topic_named(const std::string& ros, const std::string& type_name) {
    return dds_topic_named(dds_topic(ros), type_name);
  }

  // The same by DDS topic name ("rt/x", or a service's "rq/...Request").
  dds::Topic* dds_topic_named(const std::string& name, const std::string& type_name) {
    std::lock_guard lock(mutex);
    if (auto it = topics.find(name); it != topics.end()) {
      if (it->second.second != type_name) {
        throw GraphError("topic " + name + " has type " + ros_type(it->second.second) +
                         " in this container, not " + ros_type(type_name));
      }
      return it->second.first;
    }
    dds::Topic* t = participant->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (!t) throw GraphError("cannot create topic " + name);
    topics[name] = {t, type_name};
    return t;
  }

  dds::Topic* topic_for(const std::string& ros, const idl::TypeInfo& type) {
    register_typed(type);
    return topic_named(ros, type.dds_name);
  }

  // Registers `type` with its generated type support (once per participant).
  void register_typed(const idl::TypeInfo& type) {
    {
      std::lock_guard lock(mutex);
      auto reg = registered_types.find(type.dds_name);
      if (reg == registered_types.end()) {
        if (type.plain) idl::check_plain_layout(type);
        dds::TypeSupport ts(type.make_type());
        if (ts.register_type(participant) != ReturnCode_t::RETCODE_OK) {
          throw GraphError(std::string("cannot register type ") + type.ros_name);
        }
        registered_types[type.dds_name] = &type;
      } else if (!reg->second) {
        throw GraphError(std::string("type ") + type.ros_name +
                         " is registered for serialized access in this container (a recorder?);"
                         " run that component in a container of its own");
      }
    }
  }

  // /parameter_events (rmw_qos_profile_parameter_events: reliable, volatile, keep last 1000).
  void start_parameter_events() {
    const idl::TypeInfo& type = idl::MsgTraits<rcl_interfaces::msg::ParameterEvent>::info();
    dds::Topic* t = topic_for("/parameter_events", type);
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    apply(Qos::ros_default().keep_last(1000), DataSharing::kOff, false, q);
    q.user_data().data_vec(endpoint_user_data(type.type_hash, options.distro));
    parameter_events = publisher->create_datawriter(t, q);
    if (!parameter_events) throw GraphError("cannot create the /parameter_events writer");
    topic_seen({"/parameter_events", type.ros_name, true, false, type.type_hash});
  }

  // The parameter services of a constructed component.
  void start_parameter_server(Record& rec) {
    ParameterServer::Hooks hooks;
    hooks.topic = [this](const std::string& name, const idl::TypeInfo& type) {
      register_typed(type);
      return dds_topic_named(name, type.dds_name);
    };
    hooks.post = [this, &rec](std::function<void()> task) {
      executor.post(rec.group, [this, &rec, task = std::move(task)] {
        if (!rec.failed.load()) guarded(rec, "parameter service", task);
      });
    };
    hooks.publish_event = [this](const rcl_interfaces::msg::ParameterEvent& e) {
      std::lock_guard lock(parameter_events_mutex);
      if (parameter_events)
        parameter_events->write(const_cast<rcl_interfaces::msg::ParameterEvent*>(&e));
    };
    auto server =
        std::make_unique<ParameterServer>(publisher, subscriber, node_fqn(rec.ns, rec.name),
                                          rec.params, options.distro, std::move(hooks));
    {
      std::lock_guard lock(mutex);
      for (const Guid& g : server->readers()) rec.readers.push_back(g);
      for (const Guid& g : server->writers()) rec.writers.push_back(g);
      graph_dirty = true;
    }
    server->announce();
    rec.param_server = std::move(server);
  }

  // Runs `fn` for component `rec`, turning an exception into a reported failure (and timing it
  // when profiling).
  void guarded(Record& rec, const std::string& what, const std::function<void()>& fn) {
    if (profiling()) {
      const int64_t t0 = steady_ns();
      {
        std::lock_guard lock(profile_mutex);
        if (first_callback_ns == 0) first_callback_ns = t0;
        if (active_callbacks++ == 0) busy_since_ns = t0;
      }
      guarded_untimed(rec, what, fn);
      const int64_t t1 = steady_ns();
      std::lock_guard lock(profile_mutex);
      rec.profile["callback " + what].add(t1 - t0);
      last_callback_ns = t1;
      if (--active_callbacks == 0) busy_ns += t1 - busy_since_ns;
      return;
    }
    guarded_untimed(rec, what, fn);
  }

  static int64_t steady_ns() { return std::chrono::steady_clock::now().time_since_epoch().count(); }

  void guarded_untimed(Record& rec, const std::string& what, const std::function<void()>& fn) {
    try {
      fn();
    } catch (const std::exception& e) {
      fail(rec, what + ": " + e.what());
    } catch (...) {
      fail(rec, what + ": unknown exception");
    }
  }

  void fail(Record& rec, const std::string& why) {
    rec.failed.store(true);
    const std::string line = "component '" + rec.name + "' (" + rec.plugin + "): " + why;
    Logger(options.name, rosout_sink).error(line);
    {
      std::lock_guard lock(mutex);
      failures.push_back(line);
    }
    if (options.on_error == OnError::kShutdown) stop(1);
  }

  void on_clock(const rosgraph_msgs::msg::Clock& c) {
    const int64_t t = static_cast<int64_t>(c.clock().sec()) * 1000000000LL + c.clock().nanosec();
    sim_now_ns.store(t);
    std::lock_guard lock(sim_mutex);
    for (SimTimer& timer : sim_timers) {
      if (timer.due_ns > t) continue;
      executor.post(timer.owner->group, timer.callback);
      while (timer.due_ns <= t) timer.due_ns += timer.period_ns;
    }
  }

  void publish_graph() {
    std::vector<NodeEntities> nodes;
    {
      std::lock_guard lock(mutex);
      if (!graph_dirty) return;
      graph_dirty = false;
      for (const auto& rec : records) {
        nodes.push_back({rec->ns, rec->name, rec->readers, rec->writers});
      }
    }
    discovery->publish(nodes);
  }

  Record& new_record(const std::string& plugin, const std::string& name, const std::string& ns,
                     Remaps remaps, Parameters params) {
    auto rec = std::make_unique<Record>();
    rec->plugin = plugin;
    rec->name = name;
    rec->ns = ns;
    rec->remaps = std::move(remaps);
    rec->params = std::move(params);
    rec->group = executor.create_group();
    std::lock_guard lock(mutex);
    records.push_back(std::move(rec));
    return *records.back();
  }

  void stop(int code) {
    {
      std::lock_guard lock(stop_mutex);
      if (stop_requested) return;
      stop_requested = true;
      exit_code = code;
    }
    stop_cv.notify_all();
  }

  // First member, destroyed last: every callback below may hold code of a plugin library.
  PluginLoader loader;
  ContainerOptions options;
  Executor executor;
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::unique_ptr<DiscoveryInfoWriter> discovery;

  mutable std::mutex mutex;  // records, topics, endpoints, failures
  std::vector<std::unique_ptr<Record>> records;
  std::map<const Context*, Record*> by_context;
  std::map<std::string, std::pair<dds::Topic*, std::string>> topics;  // dds name -> topic, type
  // DDS type name -> the type registered with its generated support, or nullptr: registered raw.
  std::map<std::string, const idl::TypeInfo*> registered_types;
  std::vector<std::unique_ptr<Writer>> writers;
  std::vector<std::unique_ptr<Reader>> readers;
  std::vector<std::unique_ptr<SerialReader>> serial_readers;
  std::vector<std::unique_ptr<SerialWriter>> serial_writers;
  std::vector<std::string> failures;

  std::mutex watch_mutex;
  std::vector<Watcher> watchers;
  std::map<std::string, TopicInfo> discovered;  // "topic|type" -> info
  bool graph_dirty = true;

  std::atomic<bool> timers_held{false};  // Container::hold_timers
  std::atomic<int64_t> sim_now_ns{0};
  std::mutex sim_mutex;
  std::vector<SimTimer> sim_timers;

  std::mutex stop_mutex;
  std::condition_variable stop_cv;
  bool stop_requested = false;
  int exit_code = 0;

  // /rosout: one writer per container (reliable, transient local, keep last 1000, lifespan 10 s,
  // as rclcpp's), fed by every component's logger through rosout_sink.
  std::mutex rosout_mutex;
  dds::DataWriter* rosout = nullptr;
  std::shared_ptr<const LogSink> rosout_sink;

  std::mutex parameter_events_mutex;
  dds::DataWriter* parameter_events = nullptr;

  bool secure = false;  // DDS Security on (ContainerOptions::security)
  // An endpoint that could not be created: AccessDenied in a secure container (the enclave's
  // permissions may not grant it), GraphError otherwise.
  [[noreturn]] void refused(const std::string& what) const {
    if (secure)
      throw AccessDenied(what + " (DDS Security: the enclave's permissions may not grant it)");
    throw GraphError(what);
  }
  std::string profile_dir;   // IAHRL_PROFILE_DIR; empty: no profiling
  std::mutex profile_mutex;  // guards every Record::profile map and the five below
  int64_t first_callback_ns = 0, last_callback_ns = 0, busy_since_ns = 0, busy_ns = 0;
  int active_callbacks = 0;
};

Container::Container(ContainerOptions options, PluginIndex index)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(index))) {
  Impl& m = *impl_;
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  m.secure = set_ros_participant(
      q, m.options.security ? *m.options.security : security_from_env(m.options.enclave));
  make_transports(q, discovery_for(m.options.localhost_only), m.options.domain_id,
                  m.options.shared_memory);
  m.participant = dds::DomainParticipantFactory::get_instance()->create_participant(
      m.options.domain_id, q, &m, dds::StatusMask::none());
  if (!m.participant) {
    throw GraphError("container '" + m.options.name + "': cannot create a participant on domain " +
                     std::to_string(m.options.domain_id));
  }
  try {
    m.publisher = m.participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    m.subscriber = m.participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    m.discovery = std::make_unique<DiscoveryInfoWriter>(m.participant, m.options.distro);
    m.start_rosout();
    if (m.options.parameter_services) m.start_parameter_events();
    m.executor.start();

    // The container is a node of its own; it holds the /clock subscription.
    if (m.options.use_sim_time) {
      Context& self = make_context(m.options.name);
      SubscriptionOptions<rosgraph_msgs::msg::Clock> clock_options;
      clock_options.qos = Qos::ros_default().keep_last(1);
      self.subscribe<rosgraph_msgs::msg::Clock>(
          "/clock", [&m](const rosgraph_msgs::msg::Clock& c) { m.on_clock(c); }, clock_options);
    }
    m.publish_graph();
  } catch (...) {
    // e.g. an enclave whose permissions deny /rosout or /clock: no DDS callback may outlive Impl
    shut_down();
    throw;
  }
}

Container::~Container() { shut_down(); }

void Container::shut_down() {
  Impl& m = *impl_;
  if (!m.participant) return;
  m.executor.stop();
  m.executor.join();
  if (m.profiling()) m.write_profile();
  // Serialized subscriptions (recorders) get what already arrived, so a stop loses nothing
  // received before it; no thread runs callbacks any more.
  for (auto& r : m.serial_readers) {
    if (!r->owner->failed.load()) m.guarded(*r->owner, r->topic, [&] { r->drain(true); });
  }
  // Components go first (their handles point at entities), then every entity, then the
  // participant; Fast DDS removes its /dev/shm files with it.
  for (auto it = m.records.rbegin(); it != m.records.rend(); ++it) (*it)->object.reset();
  for (auto& rec : m.records) rec->param_server.reset();
  {
    std::lock_guard lock(m.parameter_events_mutex);
    m.parameter_events = nullptr;  // deleted with the participant's entities below
  }
  m.participant->set_listener(nullptr);
  for (auto& r : m.readers) {
    if (r->reader) r->reader->set_listener(nullptr);
    if (r->copy_buffer) r->copy_type->deleteData(r->copy_buffer);
  }
  for (auto& r : m.serial_readers) {
    if (r->reader) r->reader->set_listener(nullptr);
    if (r->typed_sample) r->typed->deleteData(r->typed_sample);
  }
  m.serial_writers.clear();
  m.stop_rosout();
  m.discovery.reset();
  m.participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(m.participant);
  m.participant = nullptr;
}

Context& Container::make_context(const std::string& name, const std::string& ns) {
  Impl& m = *impl_;
  if (std::string p = node_name_problem(name); !p.empty()) throw GraphError(p);
  Impl::Record& rec = m.new_record("", name, ns, {}, {});
  rec.ctx = std::make_unique<Context>(m, name, ns, "(tool)", rec.params, "");
  std::lock_guard lock(m.mutex);
  m.by_context[rec.ctx.get()] = &rec;
  m.graph_dirty = true;
  return *rec.ctx;
}

void Container::add(const ComponentSpec& spec) {
  Impl& m = *impl_;
  const ComponentFactory factory = m.loader.factory(spec.plugin);
  Impl::Record& rec = m.new_record(spec.plugin, spec.name, spec.ns, spec.remaps, spec.params);
  rec.ctx =
      std::make_unique<Context>(m, spec.name, spec.ns, spec.plugin, rec.params, spec.location);
  {
    std::lock_guard lock(m.mutex);
    m.by_context[rec.ctx.get()] = &rec;
  }
  // Construct on the component's own group so its constructor never races its callbacks. A
  // failure comes back as its message, not as the exception: an exception object shared between
  // two threads is freed by whichever drops it last, through reference counts that
  // ThreadSanitizer cannot see (libstdc++ is uninstrumented), so it reported that free as a race.
  struct Failure {
    bool parameter = false;  // a ParameterError: rethrown as one
    std::string what;
  };
  // Shared with the task: after a timeout it may still run when this call has returned.
  auto done = std::make_shared<std::promise<std::optional<Failure>>>();
  auto fut = done->get_future();
  m.executor.post(rec.group, [&rec, factory, done] {
    std::optional<Failure> failure;
    try {
      rec.object = factory(*rec.ctx);
    } catch (const ParameterError& e) {
      failure = Failure{true, e.what()};
    } catch (const std::exception& e) {
      failure = Failure{false, e.what()};
    } catch (...) {
      failure = Failure{false, "an exception that is not a std::exception"};
    }
    // Before anything else of the group runs: a drain or timer the constructor's subscriptions
    // queued must not call into the component that has gone.
    if (failure) rec.failed.store(true);
    done->set_value(std::move(failure));
  });
  if (fut.wait_for(std::chrono::minutes(5)) != std::future_status::ready) {
    rec.failed.store(true);
    throw GraphError("component '" + spec.name + "' (" + spec.plugin +
                     "): constructor did not return within 5 minutes");
  }
  if (const std::optional<Failure> failure = fut.get()) {
    rec.failed.store(true);
    if (failure->parameter) throw ParameterError(failure->what);
    throw GraphError("component '" + spec.name + "' (" + spec.plugin +
                     "): constructor threw: " + failure->what);
  }
  if (m.options.parameter_services) {
    try {
      m.start_parameter_server(rec);
    } catch (...) {  // nothing of the component runs any more (as for a constructor that threw)
      rec.failed.store(true);
      throw;
    }
  }
  m.publish_graph();
}

void Container::hold_timers(bool held) { impl_->timers_held.store(held); }

int Container::spin() {
  Impl& m = *impl_;
  std::unique_lock lock(m.stop_mutex);
  while (!m.stop_requested) {
    m.stop_cv.wait_for(lock, std::chrono::milliseconds(200));
    lock.unlock();
    m.publish_graph();  // endpoints created after construction (rare) are announced too
    lock.lock();
  }
  return m.exit_code;
}

void Container::stop(int exit_code) { impl_->stop(exit_code); }

bool Container::stopped() const {
  std::lock_guard lock(impl_->stop_mutex);
  return impl_->stop_requested;
}

int Container::exit_code() const {
  std::lock_guard lock(impl_->stop_mutex);
  return impl_->exit_code;
}

std::vector<std::string> Container::failures() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->failures;
}

const ContainerOptions& Container::options() const { return impl_->options; }

dds::DomainParticipant* Container::participant() const { return impl_->participant; }

// --- running a bringup's container ---------------------------------------------------------

namespace {

// Blocks SIGINT/SIGTERM in every thread (DDS threads inherit the mask) and turns them into a
// clean stop from one watcher thread.
class SignalWatcher {
 public:
  SignalWatcher() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    sigaddset(&set_, SIGUSR1);  // used to wake the watcher at exit
    pthread_sigmask(SIG_BLOCK, &set_, nullptr);
  }
  void watch(Container& c) {
    thread_ = std::thread([this, &c] {
      int sig = 0;
      sigwait(&set_, &sig);
      if (sig != SIGUSR1) c.stop(0);
    });
  }
  ~SignalWatcher() {
    if (thread_.joinable()) {
      pthread_kill(thread_.native_handle(), SIGUSR1);
      thread_.join();
    }
  }

 private:
  sigset_t set_;
  std::thread thread_;
};

}  // namespace

int run_container(const Bringup& bringup, const std::string& container_name,
                  const PluginIndex& index) {
  const ContainerSpec* spec = nullptr;
  for (const auto& c : bringup.containers) {
    if (c.name == container_name) spec = &c;
  }
  if (!spec)
    throw GraphError("bringup " + bringup.file + " has no container '" + container_name + "'");

  ContainerOptions o;
  o.name = spec->name;
  o.domain_id = bringup.domain_id;
  o.distro = bringup.distro;
  o.localhost_only = bringup.localhost_only;
  o.threads = spec->threads;
  o.wake = spec->wake;
  o.on_error = spec->on_error;
  o.use_sim_time = spec->use_sim_time;
  o.parameter_services = spec->parameter_services;
  o.shared_topics = spec->shared_topics;
  o.shared_memory = spec->shared_memory;
  o.enclave = spec->enclave;
  return run_components(o, spec->components, index);
}

int run_components(const ContainerOptions& o, const std::vector<ComponentSpec>& components,
                   const PluginIndex& index) {
  SignalWatcher signals;
  Container container(o, index);
  signals.watch(container);
  Logger log(o.name);
  container.hold_timers(true);
  for (const ComponentSpec& c : components) {
    try {
      container.add(c);
      log.info("loaded ", c.plugin, " as ", node_fqn(c.ns, c.name));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "iahrl-container-failed: %s\n", e.what());
      if (o.on_error == OnError::kShutdown) return 1;
    }
  }
  container.hold_timers(false);
  const int code = container.spin();
  for (const std::string& f : container.failures()) {
    std::fprintf(stderr, "iahrl-container-failed: %s\n", f.c_str());
  }
  return code;
}

}  // namespace iahrl::graph
