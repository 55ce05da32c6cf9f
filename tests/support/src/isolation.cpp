#include "iahrl/testing/isolation.hpp"

#include <unistd.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "iahrl/graph/transport.hpp"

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
  // run by hand, outside ctest: 180-219 (README, "DDS domains": beside no suite, experiment or
  // benchmark)
  return 180 + static_cast<uint32_t>(getpid()) % 40;
}

eprosima::fastdds::dds::DomainParticipantQos loopback_participant_qos(const std::string& name) {
  eprosima::fastdds::dds::DomainParticipantQos qos;
  qos.name(name);
  graph::make_localhost_only(qos);
  return qos;
}

std::string cyclone_loopback_config(uint32_t domain) {
  return "<CycloneDDS><Domain id=\"" + std::to_string(domain) +
         "\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex><SPDPInterval>1s</SPDPInterval>"
         "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
}

}  // namespace iahrl::testing
