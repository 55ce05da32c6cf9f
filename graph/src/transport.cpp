// Participant transports: shared memory, and UDPv4 behind a guard that keeps Debian's Fast DDS
// 2.9.1 from aborting on a destination it never registered.
//
// Why the guard (the cause, found with gdb against a Cyclone DDS peer configured as ROS 2 Jazzy's
// rmw_cyclonedds_cpp configures it): Debian builds Fast DDS with FASTDDS_STATISTICS and with
// assertions on. Every UDP send looks its destination up in the transport's statistics table
// (OutputTrafficManager::set_statistics_message_data, asserting it is there); a destination gets
// into the table only through TransportInterface::OpenOutputChannel, which the participant calls
// (createSenderResources) for the locators a writer's LocatorSelector *selects* when a reader
// matches. When two remote readers announce the same multicast data locator (every Cyclone
// participant announces 239.255.0.1:7401 + 250 d), the selector picks that multicast locator for
// both and never hands over their unicast data locators. StatefulWriter::matched_reader_add then
// sends the new reader its first heartbeat (or a GAP) through ReaderLocator::send, which always
// uses the reader's unicast locators: the lookup fails and the container aborts. A Cyclone
// participant with rmw_cyclonedds's ParticipantIndex auto has a unicast data port of its own
// (7411 + 2i), so nothing else registered it; with Cyclone's bare default (one unicast port for
// discovery and data) the builtin endpoints happened to register it. Fast DDS fixed this
// upstream in 2025 (eProsima/Fast-DDS#5704) by registering every remote locator at match time;
// the guard does the same at send time, through the public ChainingTransport API.
//
// UDP sends never block (UDPv4TransportDescriptor::non_blocking_send): a socket whose buffer
// fills (datagrams queued for addresses that never answer ARP, announced by a flood of bogus
// participants) would otherwise block every send for up to the writer's max blocking time, under
// the participant's send mutex, and stall the container's executor for seconds (measured: 12 s of
// a 100 Hz talker lost to 300 fake participants). A send that would block is dropped as a lost
// datagram instead: reliable writers repair it, best-effort readers lose it, as on any network.

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netdb.h>
#include <sys/socket.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <mutex>
#include <vector>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/common/LocatorsIterator.hpp>
#include <fastdds/rtps/network/SenderResource.h>
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "iahrl/graph/errors.hpp"
#include "iahrl/graph/transport.hpp"

namespace iahrl::graph {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::rtps::Locator_t;

namespace {

// A LocatorsIterator over a contiguous range of locators.
class RangeIterator final : public rtps::LocatorsIterator {
 public:
  explicit RangeIterator(const Locator_t* at) : at_(at) {}
  RangeIterator& operator++() override {
    ++at_;
    return *this;
  }
  bool operator==(const rtps::LocatorsIterator& other) const override {
    return at_ == static_cast<const RangeIterator&>(other).at_;
  }
  bool operator!=(const rtps::LocatorsIterator& other) const override { return !(*this == other); }
  const Locator_t& operator*() const override { return *at_; }

 private:
  const Locator_t* at_;
};

// UDPv4 that registers every destination with the low-level transport before its first send.
// The low-level transport is Fast DDS's own UDPv4Transport: sockets, interfaces, whitelists and
// multicast behave exactly as without the guard.
class RegisteringUdpTransport final : public rtps::ChainingTransport {
 public:
  explicit RegisteringUdpTransport(const rtps::ChainingTransportDescriptor& d)
      : rtps::ChainingTransport(d) {}

  bool send(eprosima::fastrtps::rtps::SenderResource* low_sender_resource,
            const eprosima::fastrtps::rtps::octet* send_buffer, uint32_t send_buffer_size,
            rtps::LocatorsIterator* destination_locators_begin,
            rtps::LocatorsIterator* destination_locators_end,
            const std::chrono::steady_clock::time_point& timeout) override {
    // Fast DDS calls send under the participant's send-resources mutex, as it calls
    // OpenOutputChannel; this lock only makes the guard's own state safe on its own terms.
    std::lock_guard lock(mutex_);
    destinations_.clear();
    for (rtps::LocatorsIterator& it = *destination_locators_begin; it != *destination_locators_end;
         ++it) {
      const Locator_t& locator = *it;
      if (!low_level_transport_->IsLocatorSupported(locator)) continue;  // not UDPv4
      if (std::find(registered_.begin(), registered_.end(), locator) != registered_.end()) {
        destinations_.push_back(locator);
        continue;
      }
      // The first call opens one idle output socket per interface into spare_ (the low-level
      // transport opens sockets for interfaces a list lacks); later calls only register. A
      // locator it could not register is left out of this send (it would hit the assertion)
      // and tried again at the next one.
      if (!low_level_transport_->OpenOutputChannel(spare_, locator)) continue;
      registered_.push_back(locator);
      destinations_.push_back(locator);
    }
    RangeIterator begin(destinations_.data());
    RangeIterator end(destinations_.data() + destinations_.size());
    return low_sender_resource->send(send_buffer, send_buffer_size, &begin, &end, timeout);
  }

  // The UDPv4 descriptor itself, so whatever inspects a transport's configuration sees UDPv4.
  rtps::TransportDescriptorInterface* get_configuration() override {
    return low_level_transport_->get_configuration();
  }

  void receive(rtps::TransportReceiverInterface* next_receiver,
               const eprosima::fastrtps::rtps::octet* receive_buffer, uint32_t receive_buffer_size,
               const Locator_t& local_locator, const Locator_t& remote_locator) override {
    next_receiver->OnDataReceived(receive_buffer, receive_buffer_size, local_locator,
                                  remote_locator);
  }

 private:
  std::mutex mutex_;
  std::vector<Locator_t> destinations_;  // this send's, reused (no allocation once warm)
  std::vector<Locator_t> registered_;    // every destination ever registered (a few per peer)
  rtps::SendResourceList spare_;         // destroyed before the low-level transport (a base)
};

struct RegisteringUdpDescriptor final : public rtps::ChainingTransportDescriptor {
  explicit RegisteringUdpDescriptor(std::shared_ptr<rtps::UDPv4TransportDescriptor> udp)
      : rtps::ChainingTransportDescriptor(std::move(udp)) {}
  rtps::TransportInterface* create_transport() const override {
    return new RegisteringUdpTransport(*this);  // owned by Fast DDS's NetworkFactory
  }
};

// Fast DDS's default shared-memory segment is 512 KiB, and a larger sample silently falls back
// to UDP (ros2/rmw_fastrtps#576): 16 MiB carries 4 MiB samples with room for a queue.
std::shared_ptr<rtps::SharedMemTransportDescriptor> shared_memory_transport() {
  auto shm = std::make_shared<rtps::SharedMemTransportDescriptor>();
  shm->segment_size(16u << 20);
  // A port's queue holds one descriptor per datagram not yet read (about 22 bytes each). Fast DDS's
  // default of 512 overflows under a reliable writer flooding a reader in another process (a
  // recorder): the overflowing datagrams are dropped, and every gap makes the reader's
  // WriterProxy scan its out-of-order set on each later sample until the repair arrives (2.9's
  // unknown_missing_changes_up_to), so a 40-byte flood recorded at 16k msgs/s. 16384 holds more
  // than a keep-all writer may have unacknowledged (max_samples 5000 by default): 56k msgs/s
  // (tools/bench/record). Costs 360 KiB of shared memory per listening port (52 KiB before).
  shm->port_queue_capacity(16384);
  return shm;
}

// Every participant's transports: optionally shared memory, and `udp` (a default UDPv4 when
// null) with non-blocking sends behind the registering guard.
void set_transports(dds::DomainParticipantQos& qos, bool shared_memory,
                    std::shared_ptr<rtps::UDPv4TransportDescriptor> udp) {
  if (!udp) udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
  udp->non_blocking_send = true;  // see the top of this file
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.clear();
  if (shared_memory) qos.transport().user_transports.push_back(shared_memory_transport());
  qos.transport().user_transports.push_back(
      std::make_shared<RegisteringUdpDescriptor>(std::move(udp)));
}

}  // namespace

namespace {

// A static peer's address: an IPv4 address as given, a host name resolved (its first IPv4).
std::string peer_address(const std::string& peer) {
  in_addr a{};
  if (inet_pton(AF_INET, peer.c_str(), &a) == 1) return peer;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* found = nullptr;
  if (getaddrinfo(peer.c_str(), nullptr, &hints, &found) != 0 || !found) {
    throw GraphError("ROS_STATIC_PEERS: '" + peer + "' is not an IPv4 address or a host name " +
                     "that resolves to one");
  }
  char text[INET_ADDRSTRLEN] = {0};
  inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(found->ai_addr)->sin_addr, text, sizeof text);
  freeaddrinfo(found);
  return text;
}

// This host's IPv4 addresses, of the interfaces that are up when it is called, the loopback last
// (a receiver keeps only the first few locators of a participant).
std::vector<std::string> local_ipv4_addresses() {
  std::vector<std::string> out;
  bool loopback = false;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return {"127.0.0.1"};
  for (const ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET) continue;
    // up, not necessarily running: a link just brought up gets its carrier a moment later
    if (!(i->ifa_flags & IFF_UP)) continue;
    if (i->ifa_flags & IFF_LOOPBACK) {
      loopback = true;
      continue;
    }
    char text[INET_ADDRSTRLEN] = {};
    const auto* in = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    if (inet_ntop(AF_INET, &in->sin_addr, text, sizeof text)) out.emplace_back(text);
  }
  freeifaddrs(list);
  if (loopback || out.empty()) out.emplace_back("127.0.0.1");
  return out;
}

// A unicast locator at `address` on the well-known discovery ports (port 0: Fast DDS announces
// to those of participant ids 0..maxInitialPeersRange-1).
Locator_t unicast_peer(const std::string& address) {
  Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(l, address);
  l.port = 0;
  return l;
}

}  // namespace

void make_default_transports(dds::DomainParticipantQos& qos, bool shared_memory) {
  set_transports(qos, shared_memory, nullptr);
}

void make_localhost_only(dds::DomainParticipantQos& qos, bool shared_memory) {
  auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = {"127.0.0.1"};
  // The initial peer below stands for the well-known ports of participant ids 0..range-1. Fast
  // DDS gives each new participant of a process the next id, so a process that has made more than
  // the default 4 (a test suite, a tool that reconnects) would no longer be found by, nor find,
  // peers with low ids; 32 keeps the loopback announcements cheap.
  udp->maxInitialPeersRange = 32;
  set_transports(qos, shared_memory, std::move(udp));

  const Locator_t local = unicast_peer("127.0.0.1");  // the well-known ports of its ids
  auto& builtin = qos.wire_protocol().builtin;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(local);
  builtin.initialPeersList.clear();
  builtin.initialPeersList.push_back(local);
}

void make_transports(dds::DomainParticipantQos& qos, const Discovery& d, uint32_t domain_id,
                     bool shared_memory) {
  auto& builtin = qos.wire_protocol().builtin;
  if (d.range == DiscoveryRange::kOff || d.range == DiscoveryRange::kLoopback) {
    if (!d.static_peers.empty()) {
      std::fprintf(stderr, "[discovery] ROS_STATIC_PEERS is ignored: %s\n",
                   d.range == DiscoveryRange::kOff
                       ? "ROS_AUTOMATIC_DISCOVERY_RANGE is OFF"
                       : "localhost only (ROS_LOCALHOST_ONLY=1 or the bringup's localhost_only) "
                         "keeps this participant on 127.0.0.1");
    }
    make_localhost_only(qos, shared_memory);
    if (d.range == DiscoveryRange::kLoopback) return;
    // OFF: besides, every participant of another process or host ignored (the participant's
    // own endpoints still match each other).
    builtin.discovery_config.ignoreParticipantFlags =
        static_cast<eprosima::fastrtps::rtps::ParticipantFilteringFlags_t>(
            eprosima::fastrtps::rtps::ParticipantFilteringFlags::FILTER_DIFFERENT_HOST |
            eprosima::fastrtps::rtps::ParticipantFilteringFlags::FILTER_DIFFERENT_PROCESS);
    return;
  }
  if (d.range == DiscoveryRange::kSubnet && d.static_peers.empty()) {
    make_default_transports(qos, shared_memory);
    return;
  }
  // UDP on every interface (static peers, and for LOCALHOST this host's SUBNET participants,
  // which announce their interfaces' addresses, must reach this participant), and the initial
  // announcements go to the static peers besides the range's own: this host's loopback for
  // LOCALHOST (no multicast: nothing else on the LAN hears of it), the multicast group for
  // SUBNET (Fast DDS's default initial peer, which a non-empty list replaces).
  auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
  udp->maxInitialPeersRange = 32;  // see make_localhost_only
  set_transports(qos, shared_memory, std::move(udp));
  builtin.initialPeersList.clear();
  if (d.range == DiscoveryRange::kLocalhost) {
    // No multicast locator: explicit unicast ones (each interface's address, on this
    // participant id's well-known ports) keep Fast DDS from adding its default multicast one.
    // Data too goes to each interface's address: with Fast DDS's own unicast locators here, a
    // participant that started after its static peer never sent it data
    // (tests/graph/discovery_netns_test.sh, static_peers_talker_later). Receivers keep up to 4
    // unicast locators of a participant by default; 8 here, for hosts with more interfaces.
    qos.allocation().locators.max_unicast_locators = 8;
    builtin.metatrafficMulticastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.clear();
    qos.wire_protocol().default_unicast_locator_list.clear();
    for (const std::string& address : local_ipv4_addresses()) {
      builtin.metatrafficUnicastLocatorList.push_back(unicast_peer(address));
      qos.wire_protocol().default_unicast_locator_list.push_back(unicast_peer(address));
    }
    builtin.initialPeersList.push_back(unicast_peer("127.0.0.1"));
  } else {
    Locator_t group;
    group.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(group, 239, 255, 0, 1);
    // RTPS's well-known multicast discovery port: PB + DG * domain + d0 (7400, 250, 0)
    group.port = 7400 + 250 * domain_id;
    builtin.initialPeersList.push_back(group);
  }
  for (const std::string& peer : d.static_peers)
    builtin.initialPeersList.push_back(unicast_peer(peer_address(peer)));
}

}  // namespace iahrl::graph
