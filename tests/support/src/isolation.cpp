#include "iahrl/testing/isolation.hpp"

#include <unistd.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

namespace iahrl::testing {

uint32_t test_domain() {
  if (const char* env = std::getenv("IAHRL_TEST_DOMAIN")) {
    char* end = nullptr;
    const long d = std::strtol(env, &end, 10);
    if (end == env || *end != '\0' || d < 0 || d > 230) {
      throw std::invalid_argument(std::string("IAHRL_TEST_DOMAIN='") + env +
                                  "' is not a domain id in [0, 230]");
    }
    return static_cast<uint32_t>(d);
  }
  return 150 + static_cast<uint32_t>(getpid()) % 80;
}

eprosima::fastdds::dds::DomainParticipantQos loopback_participant_qos(const std::string& name) {
  using eprosima::fastrtps::rtps::IPLocator;
  using eprosima::fastrtps::rtps::Locator_t;
  eprosima::fastdds::dds::DomainParticipantQos qos;
  qos.name(name);

  // 1. Transports: shared memory and UDPv4 on loopback only.
  qos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = {"127.0.0.1"};
  qos.transport().user_transports.push_back(
      std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  qos.transport().user_transports.push_back(udp);

  // 2. Discovery: an explicit unicast metatraffic locator (port 0 = the well-known port of this
  //    participant id) replaces the default multicast one; peers are found on localhost.
  Locator_t local;
  local.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(local, 127, 0, 0, 1);
  local.port = 0;
  auto& builtin = qos.wire_protocol().builtin;
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(local);
  builtin.initialPeersList.clear();
  builtin.initialPeersList.push_back(local);
  return qos;
}

std::string cyclone_loopback_config(uint32_t domain) {
  return "<CycloneDDS><Domain id=\"" + std::to_string(domain) +
         "\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>"
         "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
}

}  // namespace iahrl::testing
