// The floor of a lockstep hand-off: one publish of a loaned plain sample to R in-process readers,
// through iahrl (a container's Publisher and R subscriptions, callbacks on the container's
// executor threads) against bare Fast DDS on the same participant (a DataWriter and R
// DataReaders with the same QoS, each reader's listener taking the sample with a loan), in one
// run, alternating in blocks of 50. Per publish: the publish call itself, and the time until
// every reader's code has seen the sample (iahrl: published from an executor thread, as in the
// graph, until every subscription's callback ran on a worker; bare: written from the main
// thread until every listener returned, inside or after write). The types are the lockstep's:
// EgoState (the bridge's most-read topic) and ObjectArray (its largest).
//
// usage: iahrl_bench_publish [--samples N] [--readers 1,2,4] [--threads T] [--wake eager|lazy]
// Loopback only, a domain of its own (IAHRL_BENCH_DOMAIN, default 91). Prints a Markdown table.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "iahrl/graph/component.hpp"
#include "iahrl/graph/container.hpp"
#include "iahrl/graph/loader.hpp"
#include "iahrl/graph/qos.hpp"
#include "iahrl_msgs/msg/ego_state.hpp"
#include "iahrl_msgs/msg/object_array.hpp"

namespace {

namespace dds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;
using iahrl::graph::Qos;

double us(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

double pct(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

struct Times {
  std::vector<double> call, all_seen;
};

void wait_for(const std::atomic<uint64_t>& counter, uint64_t target) {
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (counter.load(std::memory_order_acquire) < target) {
    if (Clock::now() > deadline) throw std::runtime_error("a reader did not receive a sample");
  }
}

// Bare Fast DDS: a writer and R readers on `participant`, the container's QoS mapping (data
// sharing off: the in-process path), each listener taking its sample with a loan.
template <class Msg>
class Bare {
 public:
  struct Listener : dds::DataReaderListener {
    std::atomic<uint64_t>* seen = nullptr;
    void on_data_available(dds::DataReader* reader) override {
      eprosima::fastdds::dds::LoanableSequence<Msg> data;
      dds::SampleInfoSeq infos;
      while (reader->take(data, infos) == ReturnCode_t::RETCODE_OK) {
        seen->fetch_add(static_cast<uint64_t>(data.length()), std::memory_order_release);
        reader->return_loan(data, infos);
      }
    }
  };

  Bare(dds::DomainParticipant* p, const std::string& name, std::size_t readers, const Qos& qos,
       const Qos& reader_qos)
      : participant_(p) {
    const auto& info = iahrl::idl::MsgTraits<Msg>::info();
    if (!participant_->find_type(info.dds_name).empty()) {
      // the container registered it already
    } else {
      dds::TypeSupport ts(info.make_type());
      if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("cannot register the type");
    }
    topic_ = participant_->create_topic(name, info.dds_name, dds::TOPIC_QOS_DEFAULT);
    pub_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    sub_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (!topic_ || !pub_ || !sub_) throw std::runtime_error("cannot create the bare entities");
    dds::DataWriterQos wq = pub_->get_default_datawriter_qos();
    iahrl::graph::apply(qos, iahrl::graph::DataSharing::kOff, /*loans=*/true, wq);
    writer_ = pub_->create_datawriter(topic_, wq);
    listeners_.resize(readers);
    for (std::size_t i = 0; i < readers; ++i) {
      dds::DataReaderQos rq = sub_->get_default_datareader_qos();
      iahrl::graph::apply(reader_qos, iahrl::graph::DataSharing::kOff, rq);
      listeners_[i] = std::make_unique<Listener>();
      listeners_[i]->seen = &seen_;
      readers_.push_back(sub_->create_datareader(topic_, rq, listeners_[i].get()));
      if (!readers_.back()) throw std::runtime_error("cannot create a bare reader");
    }
    if (!writer_) throw std::runtime_error("cannot create the bare writer");
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    dds::PublicationMatchedStatus st;
    do {
      writer_->get_publication_matched_status(st);
      if (Clock::now() > deadline) throw std::runtime_error("bare readers did not match");
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    } while (st.current_count < static_cast<int32_t>(readers));
  }
  ~Bare() {
    for (dds::DataReader* r : readers_) sub_->delete_datareader(r);
    pub_->delete_datawriter(writer_);
    participant_->delete_subscriber(sub_);
    participant_->delete_publisher(pub_);
    participant_->delete_topic(topic_);
  }
  // One publish: the loan, the write; then until every listener has taken it.
  void once(Times& t, bool record) {
    const uint64_t target = seen_.load() + readers_.size();
    const auto t0 = Clock::now();
    void* sample = nullptr;
    if (writer_->loan_sample(sample) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("bare loan failed");
    if (!writer_->write(sample)) throw std::runtime_error("bare write failed");
    const auto t1 = Clock::now();
    wait_for(seen_, target);
    const auto t2 = Clock::now();
    if (!record) return;
    t.call.push_back(us(t1 - t0));
    t.all_seen.push_back(us(t2 - t0));
  }

 private:
  dds::DomainParticipant* participant_;
  dds::Topic* topic_ = nullptr;
  dds::Publisher* pub_ = nullptr;
  dds::Subscriber* sub_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
  std::vector<dds::DataReader*> readers_;
  std::vector<std::unique_ptr<Listener>> listeners_;
  std::atomic<uint64_t> seen_{0};
};

// Runs a job on the container's executor (a worker thread, as every publish of the graph runs):
// one timer, ticking every 200 us, calls the current job until it returns false. The timer holds
// the state it ticks, so a tick after the Driver has gone (it goes before the container that runs
// the timer) finds it alive, with no job.
class Driver {
 public:
  explicit Driver(iahrl::graph::Container& c) : s_(std::make_shared<State>()) {
    c.make_context("bench_driver").timer(std::chrono::microseconds(200), [s = s_] { s->tick(); });
  }
  void run(std::function<bool()> job) {
    std::unique_lock lock(s_->m);
    s_->job = std::move(job);
    if (!s_->cv.wait_for(lock, std::chrono::seconds(60), [this] { return !s_->job; }))
      throw std::runtime_error("the executor did not finish a job");
  }

 private:
  struct State {
    void tick() {
      std::lock_guard lock(m);
      if (job && !job()) {
        job = nullptr;
        cv.notify_all();
      }
    }
    std::mutex m;
    std::condition_variable cv;
    std::function<bool()> job;
  };
  std::shared_ptr<State> s_;
};

// iahrl: a Publisher and R subscriptions, each in a context of its own (as R components); the
// publish runs on an executor thread, the callbacks on whichever worker takes them.
template <class Msg>
class Ours {
 public:
  Ours(iahrl::graph::Container& c, const std::string& topic, std::size_t readers, const Qos& qos,
       const Qos& reader_qos, int index)
      : pub_(c.make_context("bench_pub_" + std::to_string(index)).publisher<Msg>(topic, qos)),
        readers_(readers) {
    for (std::size_t i = 0; i < readers; ++i) {
      iahrl::graph::Context& ctx =
          c.make_context("bench_sub_" + std::to_string(index) + "_" + std::to_string(i));
      iahrl::graph::SubscriptionOptions<Msg> o;
      o.qos = reader_qos;
      ctx.subscribe<Msg>(
          topic,
          [this](const Msg&) {
            if (seen_.fetch_add(1, std::memory_order_acq_rel) + 1 == target_.load())
              done_ns_.store(Clock::now().time_since_epoch().count());
          },
          o);
    }
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (pub_.matched_readers() < readers) {
      if (Clock::now() > deadline) throw std::runtime_error("iahrl readers did not match");
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  // `count` publishes from the driver's ticks, each after the previous one was read by all.
  void run(Driver& driver, int count, Times* t) {
    int sent = 0;
    driver.run([&] {
      if (sent > 0 && seen_.load() < target_.load()) return true;  // not all read yet
      if (sent > 0 && t) t->all_seen.push_back(1e-3 * static_cast<double>(done_ns_ - t0_ns_));
      if (sent == count) return false;
      target_.store(target_.load() + readers_);
      const auto t0 = Clock::now();
      t0_ns_ = t0.time_since_epoch().count();
      pub_.publish(pub_.loan());
      if (t) t->call.push_back(us(Clock::now() - t0));
      ++sent;
      return true;
    });
  }

 private:
  iahrl::graph::Publisher<Msg> pub_;
  std::size_t readers_;
  std::atomic<uint64_t> seen_{0}, target_{0};
  std::atomic<int64_t> done_ns_{0};
  int64_t t0_ns_ = 0;
};

std::vector<std::size_t> parse_list(const char* s) {
  std::vector<std::size_t> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(static_cast<std::size_t>(std::stoul(item)));
  return out;
}

// QoS of a row: both reliable, both best effort, or a reliable writer (what ROS 2 tools and
// other containers match) with best-effort readers (the in-process pair then skips the
// reliability protocol).
enum class Mode { kReliable, kBestEffort, kReliableWriterBestEffortReaders };
const char* name(Mode m) {
  return m == Mode::kReliable     ? "reliable"
         : m == Mode::kBestEffort ? "best effort"
                                  : "reliable writer, best-effort readers";
}

template <class Msg>
void measure(iahrl::graph::Container& c, Driver& driver, const char* type, std::size_t readers,
             Mode mode, int samples, int& index) {
  const Qos reliable = Qos::ros_default().keep_last(8), best = Qos::sensor_data().keep_last(8);
  const Qos writer_qos = mode == Mode::kBestEffort ? best : reliable;
  const Qos reader_qos = mode == Mode::kReliable ? reliable : best;
  const std::string suffix =
      std::string(type) + "_" + std::to_string(readers) + "_" + std::to_string(index);
  Ours<Msg> ours(c, "/bench/ours_" + suffix, readers, writer_qos, reader_qos, index);
  Bare<Msg> bare(c.participant(), "bare_" + suffix, readers, writer_qos, reader_qos);
  ++index;
  Times o, b;
  constexpr int kBlock = 50, kWarmup = 200;
  ours.run(driver, kWarmup, nullptr);
  for (int i = 0; i < kWarmup; ++i) bare.once(b, false);
  for (int done = 0; done < samples; done += kBlock) {
    ours.run(driver, kBlock, &o);
    for (int i = 0; i < kBlock; ++i) bare.once(b, true);
  }
  std::printf("| %s | %zu | %s | %.1f (%.1f) | %.1f (%.1f) | %.1f (%.1f) | %.1f (%.1f) | %.2f |\n",
              type, readers, name(mode), pct(b.call, 0.5), pct(b.call, 0.99), pct(b.all_seen, 0.5),
              pct(b.all_seen, 0.99), pct(o.call, 0.5), pct(o.call, 0.99), pct(o.all_seen, 0.5),
              pct(o.all_seen, 0.99), pct(o.all_seen, 0.5) / pct(b.all_seen, 0.5));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int samples = 2000, threads = 2;
  iahrl::graph::Wake wake = iahrl::graph::Wake::kEager;
  std::vector<std::size_t> readers = {1, 2, 4};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--samples") && i + 1 < argc) {
      samples = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--readers") && i + 1 < argc) {
      readers = parse_list(argv[++i]);
    } else if (!std::strcmp(argv[i], "--wake") && i + 1 < argc &&
               (!std::strcmp(argv[i + 1], "eager") || !std::strcmp(argv[i + 1], "lazy"))) {
      wake =
          !std::strcmp(argv[++i], "lazy") ? iahrl::graph::Wake::kLazy : iahrl::graph::Wake::kEager;
    } else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--samples N] [--readers 1,2,4] [--threads T] [--wake eager|lazy]\n",
                   argv[0]);
      return 2;
    }
  }
  if (samples <= 0 || threads <= 0 || readers.empty()) {
    std::fprintf(stderr, "error: --samples, --threads and --readers must be positive\n");
    return 2;
  }
  iahrl::graph::ContainerOptions o;
  o.name = "bench_publish";
  const char* domain = std::getenv("IAHRL_BENCH_DOMAIN");
  o.domain_id = domain ? static_cast<uint32_t>(std::atoi(domain)) : 91;
  o.localhost_only = true;
  o.threads = threads;
  o.wake = wake;
  try {
    iahrl::graph::Container c(o, iahrl::graph::PluginIndex::load_default());
    std::printf(
        "| type | readers | QoS | Fast DDS write (µs) | Fast DDS until all read | iahrl publish | "
        "iahrl until every callback ran | until all read, iahrl / Fast DDS |\n");
    std::printf("|---|---:|---|---:|---:|---:|---:|---:|\n");
    int index = 0;
    Driver driver(c);
    for (Mode m : {Mode::kReliable, Mode::kBestEffort, Mode::kReliableWriterBestEffortReaders}) {
      for (std::size_t r : readers) {
        measure<iahrl_msgs::msg::EgoState>(c, driver, "EgoState", r, m, samples, index);
        measure<iahrl_msgs::msg::ObjectArray>(c, driver, "ObjectArray", r, m, samples, index);
      }
    }
    std::printf(
        "\nmedian (p99) per publish, %d publishes per row, executor threads: %d, wake: %s\n",
        samples, threads, wake == iahrl::graph::Wake::kLazy ? "lazy" : "eager");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
