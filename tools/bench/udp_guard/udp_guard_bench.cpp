// What iahrl's UDP transport (graph/src/transport.cpp: the send guard, non-blocking sends) costs:
// round trips of a Ping over UDPv4 on 127.0.0.1 between two participants with that transport,
// against two with Fast DDS's plain UDPv4 (its default, blocking sends) and two with plain UDPv4
// and non-blocking sends, interleaved in blocks in one run (intra-process delivery and shared
// memory off, so every sample crosses the UDP transport). Reliable QoS.
//
// usage: iahrl_bench_udp_guard [--round-trips N] [--block B]
// Prints a Markdown table: median and p99 round trip (µs) per transport, and each median over
// the plain default's.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "iahrl/graph/transport.hpp"
#include "iahrl_msgs/msg/PingPubSubTypes.h"

namespace {

namespace dds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;
using iahrl_msgs::msg::Ping;

constexpr const char* kType = "iahrl_msgs::msg::dds_::Ping_";

enum class Udp { kIahrl, kPlain, kPlainNonBlocking };

// One participant on `domain`, loopback only, UDP only, with participant id `id`, discovering its
// partner `partner` by unicast to its well-known port (participant ids are unique per process,
// beyond the ids 0-3 that localhost-only discovery probes).
dds::DomainParticipant* make_participant(uint32_t domain, Udp udp_kind, int32_t id,
                                         int32_t partner) {
  dds::DomainParticipantQos q;
  iahrl::graph::make_localhost_only(q, /*shared_memory=*/false);  // iahrl's UDP on 127.0.0.1
  if (udp_kind != Udp::kIahrl) {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList = {"127.0.0.1"};
    udp->non_blocking_send = udp_kind == Udp::kPlainNonBlocking;
    q.transport().user_transports = {udp};
  }
  q.wire_protocol().participant_id = id;
  eprosima::fastrtps::rtps::Locator_t peer;
  peer.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
  peer.port = 7400 + 250 * domain + 10 + 2 * static_cast<uint32_t>(partner);
  q.wire_protocol().builtin.initialPeersList.push_back(peer);
  auto* p = dds::DomainParticipantFactory::get_instance()->create_participant(domain, q);
  if (!p)
    throw std::runtime_error("cannot create a participant on domain " + std::to_string(domain));
  return p;
}

// Signals each Ping taken from a reader; the echo side writes it back at once.
class Relay : public dds::DataReaderListener {
 public:
  explicit Relay(dds::DataWriter* echo_to = nullptr) : echo_to_(echo_to) {}
  void on_data_available(dds::DataReader* reader) override {
    Ping ping;
    dds::SampleInfo info;
    while (reader->take_next_sample(&ping, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (echo_to_) {
        echo_to_->write(&ping);
        continue;
      }
      std::lock_guard lock(mutex_);
      last_seq_ = ping.seq();
      cv_.notify_one();
    }
  }
  bool wait_for(uint64_t seq, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return last_seq_ == seq; });
  }

 private:
  dds::DataWriter* echo_to_;
  std::mutex mutex_;
  std::condition_variable cv_;
  uint64_t last_seq_ = ~uint64_t{0};
};

// A ping participant and an echo participant on one domain.
class Pair {
 public:
  Pair(uint32_t domain, Udp udp, int32_t first_id)
      : ping_side_(make_participant(domain, udp, first_id, first_id + 1)),
        echo_side_(make_participant(domain, udp, first_id + 1, first_id)) {
    dds::DataWriterQos wq = dds::DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    wq.history().depth = 4;
    wq.data_sharing().off();
    dds::DataReaderQos rq = dds::DATAREADER_QOS_DEFAULT;
    rq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    rq.history().depth = 4;
    rq.data_sharing().off();
    // ping side: writes rt/bench_ping, reads rt/bench_pong
    dds::Topic* ping_t = topic(ping_side_, "rt/bench_ping");
    dds::Topic* pong_t = topic(ping_side_, "rt/bench_pong");
    writer_ =
        ping_side_->create_publisher(dds::PUBLISHER_QOS_DEFAULT)->create_datawriter(ping_t, wq);
    ping_side_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT)
        ->create_datareader(pong_t, rq, &pongs_);
    // echo side: reads rt/bench_ping, writes rt/bench_pong
    dds::Topic* e_ping = topic(echo_side_, "rt/bench_ping");
    dds::Topic* e_pong = topic(echo_side_, "rt/bench_pong");
    echo_writer_ =
        echo_side_->create_publisher(dds::PUBLISHER_QOS_DEFAULT)->create_datawriter(e_pong, wq);
    echo_ = std::make_unique<Relay>(echo_writer_);
    echo_side_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT)
        ->create_datareader(e_ping, rq, echo_.get());
    if (!writer_ || !echo_writer_)
      throw std::runtime_error("cannot create the benchmark endpoints");
  }
  ~Pair() {
    for (auto* p : {ping_side_, echo_side_}) {
      p->delete_contained_entities();
      dds::DomainParticipantFactory::get_instance()->delete_participant(p);
    }
  }

  // Waits until both writers have matched their readers; throws after 20 s.
  void wait_matched() {
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    for (;;) {
      dds::PublicationMatchedStatus a, b;
      writer_->get_publication_matched_status(a);
      echo_writer_->get_publication_matched_status(b);
      if (a.current_count > 0 && b.current_count > 0) return;
      if (Clock::now() > deadline)
        throw std::runtime_error("the benchmark endpoints never matched");
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  // One round trip in µs; throws when the pong does not come back within a second.
  double round_trip(uint64_t seq) {
    Ping ping;
    ping.seq(seq);
    ping.sent_steady_ns(1);
    const auto t0 = Clock::now();
    writer_->write(&ping);
    if (!pongs_.wait_for(seq, std::chrono::milliseconds(1000))) {
      throw std::runtime_error("no pong for ping " + std::to_string(seq));
    }
    return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  }

 private:
  static dds::Topic* topic(dds::DomainParticipant* p, const std::string& name) {
    dds::TypeSupport type(new iahrl_msgs::msg::PingPubSubType());
    type->setName(kType);
    type.register_type(p);
    return p->create_topic(name, kType, dds::TOPIC_QOS_DEFAULT);
  }

  dds::DomainParticipant* ping_side_;
  dds::DomainParticipant* echo_side_;
  dds::DataWriter* writer_ = nullptr;
  dds::DataWriter* echo_writer_ = nullptr;
  Relay pongs_;
  std::unique_ptr<Relay> echo_;
};

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  long round_trips = 4000, block = 100;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--round-trips" && i + 1 < argc) {
      round_trips = std::stol(argv[++i]);
    } else if (a == "--block" && i + 1 < argc) {
      block = std::stol(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: iahrl_bench_udp_guard [--round-trips N] [--block B]\n");
      return 2;
    }
  }
  if (round_trips <= 0 || block <= 0) {
    std::fprintf(stderr, "iahrl_bench_udp_guard: --round-trips and --block must be positive\n");
    return 2;
  }
  try {
    // Every sample must cross the transport: no intra-process shortcut between participants.
    eprosima::fastrtps::LibrarySettingsAttributes settings;
    settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
    eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);

    const uint32_t domain = 170 + static_cast<uint32_t>(getpid()) % 50;  // .. domain + 2
    const char* const names[] = {"iahrl (guard, non-blocking)", "plain Fast DDS UDPv4 (default)",
                                 "plain Fast DDS UDPv4, non-blocking"};
    std::vector<std::unique_ptr<Pair>> pairs;
    for (Udp u : {Udp::kIahrl, Udp::kPlain, Udp::kPlainNonBlocking}) {
      const auto k = static_cast<int32_t>(pairs.size());
      pairs.push_back(std::make_unique<Pair>(domain + static_cast<uint32_t>(k), u, 2 * k));
    }
    for (auto& pair : pairs) pair->wait_matched();
    uint64_t seq = 0;
    for (int k = 0; k < 200; ++k) {  // warm-up
      for (auto& pair : pairs) pair->round_trip(seq++);
    }
    std::vector<std::vector<double>> rtt(pairs.size());
    for (long done = 0; done < round_trips; done += block) {
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        for (long k = 0; k < block; ++k) rtt[i].push_back(pairs[i]->round_trip(seq++));
      }
    }
    std::printf(
        "UDPv4 round trip on 127.0.0.1, reliable Ping (40 B), %zu per transport, "
        "interleaved in blocks of %ld\n\n",
        rtt[0].size(), block);
    std::printf("| UDP transport | median µs | p99 µs | median / default's |\n|---|---|---|---|\n");
    const double plain_median = percentile(rtt[1], 0.5);
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const double m = percentile(rtt[i], 0.5);
      std::printf("| %s | %.1f | %.1f | %.3f |\n", names[i], m, percentile(rtt[i], 0.99),
                  m / plain_median);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "iahrl_bench_udp_guard: %s\n", e.what());
    return 1;
  }
}
