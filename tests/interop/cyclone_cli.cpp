// A Cyclone DDS peer for scripted tests: reads or writes iahrl_msgs/Ping on one topic, configured
// as rmw_cyclonedds_cpp configures Cyclone for ROS 2 Jazzy's default discovery range (the
// default: multicast on, the interface Cyclone picks, participant index auto), with Cyclone's
// bare defaults, or pinned to loopback. It stands for a ROS 2 user on rmw_cyclonedds_cpp in tests
// that put it on another host (a network namespace) than our container.
//
// usage: iahrl_cyclone_peer read|write --domain D --topic rt/ping [--best-effort]
//                           [--network ros2|default|loopback] [--count N] [--rate-hz R]
//                           [--timeout-s T] [--hold-s S] [--ros-graph]
//   read   takes Ping samples until N arrived (exit 0) or T seconds passed (exit 1); checks that
//          each carries a send time and that sequence numbers never go backwards.
//   write  waits up to T seconds for a matched reader, then writes N pings at R Hz (exit 0),
//          and stays S seconds more so a reliable writer can repair losses.
//   --ros-graph  also announce a node on ros_discovery_info and read it, as every ROS 2
//                participant does.
// Prints one line per outcome: "cyclone peer: received N pings (seq a..b)".

#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cyclone_peer.hpp"
#include "iahrl_msgs/msg/Ping.h"  // Cyclone's idlc output (tests/interop/CMakeLists.txt)

namespace {

using iahrl::testing::CycloneNetwork;
using iahrl::testing::CyclonePeer;
using iahrl::testing::CycloneReliability;
using Clock = std::chrono::steady_clock;

constexpr const char* kRosType = "iahrl_msgs/msg/Ping";
constexpr const char* kDdsType = "iahrl_msgs::msg::dds_::Ping_";

struct Options {
  std::string mode;
  uint32_t domain = 0;
  std::string topic = "rt/ping";
  CycloneReliability reliability = CycloneReliability::kReliable;
  CycloneNetwork network = CycloneNetwork::kRos2;
  long count = 20;
  double rate_hz = 20.0;
  double timeout_s = 30.0;
  double hold_s = 2.0;
  bool ros_graph = false;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "iahrl_cyclone_peer: %s\nusage: iahrl_cyclone_peer read|write --domain D --topic T "
               "[--best-effort] [--network ros2|default|loopback] [--count N] [--rate-hz R] "
               "[--timeout-s T] [--hold-s S] [--ros-graph]\n",
               why.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  if (argc < 2) usage("no mode");
  Options o;
  o.mode = argv[1];
  if (o.mode != "read" && o.mode != "write") usage("unknown mode '" + o.mode + "'");
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--domain") {
      o.domain = static_cast<uint32_t>(std::stoul(value()));
    } else if (a == "--topic") {
      o.topic = value();
    } else if (a == "--ros-graph") {
      o.ros_graph = true;
    } else if (a == "--best-effort") {
      o.reliability = CycloneReliability::kBestEffort;
    } else if (a == "--network") {
      const std::string n = value();
      if (n == "ros2") {
        o.network = CycloneNetwork::kRos2;
      } else if (n == "default") {
        o.network = CycloneNetwork::kDefault;
      } else if (n == "loopback") {
        o.network = CycloneNetwork::kLoopback;
      } else {
        usage("--network is ros2, default or loopback, got '" + n + "'");
      }
    } else if (a == "--count") {
      o.count = std::stol(value());
    } else if (a == "--rate-hz") {
      o.rate_hz = std::stod(value());
    } else if (a == "--timeout-s") {
      o.timeout_s = std::stod(value());
    } else if (a == "--hold-s") {
      o.hold_s = std::stod(value());
    } else {
      usage("unknown option '" + a + "'");
    }
  }
  if (o.count <= 0 || o.rate_hz <= 0.0 || o.timeout_s <= 0.0) usage("bad count, rate or timeout");
  return o;
}

int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

int read_pings(CyclonePeer& peer, const Options& o) {
  const int32_t reader = peer.create_reader(kRosType, kDdsType, o.topic, o.reliability);
  const auto deadline = Clock::now() + std::chrono::duration<double>(o.timeout_s);
  std::vector<uint64_t> raw;
  long received = 0;
  uint64_t first = 0, last = 0;
  while (received < o.count && Clock::now() < deadline) {
    if (!peer.take(reader, raw, std::chrono::milliseconds(200))) continue;
    iahrl_msgs_msg_Ping ping;
    std::memcpy(&ping, raw.data(), sizeof(ping));
    if (ping.sent_steady_ns <= 0) {
      std::printf("cyclone peer: ping %llu has no send time\n",
                  static_cast<unsigned long long>(ping.seq));
      return 1;
    }
    if (received > 0 && ping.seq < last) {
      std::printf("cyclone peer: ping %llu after %llu\n", static_cast<unsigned long long>(ping.seq),
                  static_cast<unsigned long long>(last));
      return 1;
    }
    if (received == 0) first = ping.seq;
    last = ping.seq;
    ++received;
  }
  std::printf("cyclone peer: received %ld pings (seq %llu..%llu)\n", received,
              static_cast<unsigned long long>(first), static_cast<unsigned long long>(last));
  std::fflush(stdout);
  return received >= o.count ? 0 : 1;
}

int write_pings(CyclonePeer& peer, const Options& o) {
  const int32_t writer = peer.create_writer(kRosType, kDdsType, o.topic, o.reliability);
  const auto deadline = Clock::now() + std::chrono::duration<double>(o.timeout_s);
  while (peer.matched_readers(writer) == 0) {
    if (Clock::now() > deadline) {
      std::printf("cyclone peer: no reader matched %s within %.0f s\n", o.topic.c_str(),
                  o.timeout_s);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto period = std::chrono::duration<double>(1.0 / o.rate_hz);
  for (long k = 0; k < o.count; ++k) {
    iahrl_msgs_msg_Ping ping;
    std::memset(&ping, 0, sizeof(ping));
    ping.stamp.step = static_cast<uint64_t>(k);
    ping.seq = static_cast<uint64_t>(k);
    ping.sent_steady_ns = steady_ns();
    peer.write(writer, &ping);
    std::this_thread::sleep_for(period);
  }
  std::printf("cyclone peer: wrote %ld pings on %s\n", o.count, o.topic.c_str());
  std::fflush(stdout);
  std::this_thread::sleep_for(std::chrono::duration<double>(o.hold_s));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    CyclonePeer peer(o.domain, o.network);
    if (o.ros_graph) peer.join_ros_graph("cyclone_" + o.mode + "er");
    return o.mode == "read" ? read_pings(peer, o) : write_pings(peer, o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "iahrl_cyclone_peer: %s\n", e.what());
    return 1;
  }
}
