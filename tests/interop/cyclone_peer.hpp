#pragma once
// A Cyclone DDS participant used as an independent peer: it knows our types only through the
// C code Cyclone's idlc generated from the same .idl files, and registers them under their
// ROS 2 type names. No iahrl or Fast DDS header is visible here (the generated C headers have
// the same paths as fastddsgen's).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace iahrl::testing {

// ros_discovery_info as Cyclone decodes it (16-byte GIDs for Jazzy, 24 for Humble).
struct CycloneNodeInfo {
  std::string ns;
  std::string name;
  std::vector<std::vector<uint8_t>> readers;
  std::vector<std::vector<uint8_t>> writers;
};
struct CycloneParticipantInfo {
  std::vector<uint8_t> gid;
  std::vector<CycloneNodeInfo> nodes;
};

// How a peer's participant reaches the network.
enum class CycloneNetwork {
  kLoopback,  // pinned to `lo`, multicast off, unicast discovery of 127.0.0.1 (every local test)
  kDefault,   // Cyclone's own defaults: interface chosen by Cyclone, multicast discovery and
              // multicast data locators, one unicast port for discovery and data; only inside a
              // network namespace made by the test
  kRos2,      // what rmw_cyclonedds_cpp (Jazzy) configures for the default discovery range
              // (SUBNET): Cyclone's defaults plus ParticipantIndex auto (max 32), so discovery
              // and data have unicast ports of their own (7410 + 2i, 7411 + 2i); only inside a
              // network namespace made by the test
};

// Reliability of the endpoints a peer creates.
enum class CycloneReliability { kReliable, kBestEffort };

class CyclonePeer {
 public:
  // Creates a participant on `domain`. Throws std::runtime_error.
  explicit CyclonePeer(uint32_t domain, CycloneNetwork network = CycloneNetwork::kLoopback);
  ~CyclonePeer();
  CyclonePeer(const CyclonePeer&) = delete;
  CyclonePeer& operator=(const CyclonePeer&) = delete;

  // Size of the C struct Cyclone uses for `ros_type` ("pkg/msg/T"); throws if unknown.
  std::size_t c_size(const std::string& ros_type) const;

  // Volatile keep-last-10 endpoints on DDS topic `topic` with type name `dds_type` (reliable
  // unless told otherwise). Return handles.
  int32_t create_reader(const std::string& ros_type, const std::string& dds_type,
                        const std::string& topic,
                        CycloneReliability reliability = CycloneReliability::kReliable);
  // `transient_local`: a writer that also matches transient-local (latched) readers.
  int32_t create_writer(const std::string& ros_type, const std::string& dds_type,
                        const std::string& topic,
                        CycloneReliability reliability = CycloneReliability::kReliable,
                        bool transient_local = false);

  // Takes one sample into `out` (resized to c_size); false when none arrived within `timeout`.
  bool take(int32_t reader, std::vector<uint64_t>& out, std::chrono::milliseconds timeout);
  // Number of readers matched by a writer.
  uint32_t matched_readers(int32_t writer) const;
  // Writes one sample laid out as the type's C struct.
  void write(int32_t writer, const void* sample);

  // Announces nodes on ros_discovery_info the way a ROS 2 participant does (Jazzy layout, the
  // participant GID taken from this Cyclone participant's GUID).
  void announce_nodes(const std::vector<std::pair<std::string, std::string>>& ns_and_names);

  // Joins the ROS 2 graph as every rmw participant does: announces `node` on ros_discovery_info
  // and keeps a reader of ros_discovery_info (transient local) for the peer's lifetime.
  void join_ros_graph(const std::string& node);

  // Reads ros_discovery_info (reliable, transient local, keep all, as ROS 2 does) for up to
  // `timeout` in Jazzy's or Humble's layout, returning the latest announcement of every
  // participant heard.
  // Returns early once a participant with GID `until_gid` (if given) has announced a node.
  std::vector<CycloneParticipantInfo> read_discovery_info(
      std::chrono::milliseconds timeout, bool humble = false,
      const std::vector<uint8_t>& until_gid = {});

  // The USER_DATA of every writer (or reader) Cyclone discovered on DDS topic `topic` within
  // `timeout` (its DCPSPublication / DCPSSubscription builtin topic), one entry per endpoint;
  // returns once `want` endpoints were seen.
  std::vector<std::string> endpoint_user_data(const std::string& topic, bool writers,
                                              std::size_t want, std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace iahrl::testing
