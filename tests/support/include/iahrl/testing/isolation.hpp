#pragma once
// Keeps test DDS traffic on this machine and tests apart from each other.
// Every participant a test, benchmark or CI job creates goes through these helpers.

#include <cstdint>
#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace iahrl::testing {

// This test's DDS domain id: IAHRL_TEST_DOMAIN (unique per ctest test, set by
// iahrl_add_isolated_test) or, when run by hand, 180 + pid % 40 (README, "DDS domains"). Always
// in [0, 230].
uint32_t test_domain();

// Fast DDS participant QoS that never leaves the host: no builtin transports; shared memory plus
// UDPv4 whitelisted to 127.0.0.1; discovery by unicast to localhost peers, no multicast locators.
eprosima::fastdds::dds::DomainParticipantQos loopback_participant_qos(const std::string& name);

// Cyclone DDS configuration (XML for dds_create_domain) pinned to `lo`, multicast off, unicast
// discovery of 127.0.0.1 peers. Cyclone announces itself to those peers when it starts, answers
// each new participant's announcement once, and then only every SPDPInterval (30 s by default):
// when that one answer is lost (it was, 1 run in 4 of tests/sim/malformed_peer_test.cpp under
// load: Cyclone saw the Fast DDS participant, which never saw Cyclone), a peer that lives for a
// second was never found. Here the interval is 1 s.
std::string cyclone_loopback_config(uint32_t domain);

}  // namespace iahrl::testing
